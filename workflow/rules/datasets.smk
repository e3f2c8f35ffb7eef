# Training-ready datasets: sequence windows and the snapshot image set; a learnability check.


rule make_windows:
    input:
        code=code("make_windows"),
        signals=lambda w: expand(f"{INTERIM}/signals/{w.split}/{{object}}.parquet", object=objects_of(w.split)),
        labels=lambda w: expand(f"{INTERIM}/labels/{w.split}/{{object}}.parquet", object=objects_of(w.split)),
        scalers=f"{PROCESSED}/scalers.json",
        metadata=f"{RAW}/dataset.yaml",  # the camera rate the labels were taken at
    output:
        f"{PROCESSED}/windows/L{{length}}_S{{stride}}/{{split}}.npz",
    params:
        length=lambda w: int(w.length),
        stride=lambda w: int(w.stride),
    log:
        f"{LOGS}/make_windows/L{{length}}_S{{stride}}/{{split}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/make_windows/L{{length}}_S{{stride}}/{{split}}.tsv"
    conda:
        ENV
    script:
        "../scripts/make_windows.py"


rule build_snapshot_set:
    input:
        code=code("build_snapshot_set"),
        shards=lambda w: pulled_snapshots(w, TRAIN_OBJECTS),
        labels=expand(f"{INTERIM}/snapshot_labels/{{{{split}}}}/{{object}}.parquet", object=TRAIN_OBJECTS),
    output:
        f"{PROCESSED}/snapshots/{{split}}.npz",
    log:
        f"{LOGS}/build_snapshot_set/{{split}}.log",
    priority: PHASE1_PRIORITY
    conda:
        ENV
    script:
        "../scripts/build_snapshot_set.py"


rule check_informativeness:
    input:
        code=code("check_informativeness"),
        train=f"{PROCESSED}/windows/{WINDOWS}/train.npz",
        test=f"{PROCESSED}/windows/{WINDOWS}/test.npz",
    output:
        f"{RESULTS}/data_checks/informativeness.json",
    params:
        shape_values=list(OBJECT_SET.shape_classes.values()),
        seed=config["informativeness"]["seed"],
        n_estimators=config["informativeness"]["n_estimators"],
    log:
        f"{LOGS}/check_informativeness.log",
    benchmark:
        f"{RESULTS}/benchmarks/check_informativeness.tsv"
    conda:
        ENV
    script:
        "../scripts/check_informativeness.py"
