# The physics-simulated twin writes raw recordings, one job per (split, object) shard.


rule describe_dataset:
    input:
        code=code("describe_dataset"),
        objects=config["data"]["objects_file"],
    output:
        f"{RAW}/dataset.yaml",
    params:
        name=DS,
        sim=SIM_DESCRIPTION,
        objects=[r for r in OBJECT_SET.to_records() if r["id"] in TRAIN_OBJECTS + UNTRAINED_OBJECTS],
        shape_classes=OBJECT_SET.shape_classes,
    log:
        f"{LOGS}/describe_dataset.log",
    conda:
        ENV
    script:
        "../scripts/describe_dataset.py"


# checkpoints: the jobs that read a shard list its files once it exists (common.smk, shard_files)
checkpoint simulate_sequences:
    input:
        code=code("simulate_sequences"),
        objects=config["data"]["objects_file"],
    output:
        directory(f"{RAW}/sequences/{{split}}/{{object}}"),
    params:
        sim=SIM_RECORDING,
        # the pool holds training sequences beyond the train split's, numbered on from them
        split=lambda w: "train" if w.split == "pool" else w.split,
        recordings=lambda w: sequences_in(w.split),
        first=lambda w: SIM["sequences_per_object"]["train"] if w.split == "pool" else 0,
    log:
        f"{LOGS}/simulate_sequences/{{split}}/{{object}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/simulate_sequences/{{split}}/{{object}}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
    conda:
        ENV
    script:
        "../scripts/simulate_sequences.py"


checkpoint simulate_snapshots:
    input:
        code=code("simulate_snapshots"),
        objects=config["data"]["objects_file"],
    output:
        directory(f"{RAW}/snapshots/{{split}}/{{object}}"),
    params:
        sim=SIM_RECORDING,
        recordings=lambda w: SIM["snapshots_per_object"][w.split],
    log:
        f"{LOGS}/simulate_snapshots/{{split}}/{{object}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/simulate_snapshots/{{split}}/{{object}}.tsv"
    threads: 1
    conda:
        ENV
    script:
        "../scripts/simulate_snapshots.py"


rule digest_twin:
    input:
        code=code("digest_twin"),
        shards=sequence_folders(),
        snapshots=SNAPSHOT_FOLDERS,
        # the digests of the twin behind the committed numbers (make twin-reference writes them)
        reference=[TWIN_REFERENCE] if Path(TWIN_REFERENCE).is_file() else [],
    output:
        TWIN_DIGESTS,
    params:
        root=lambda w, input: str(Path(input.shards[0]).parents[2]),  # <root>/sequences/<split>/<object>
    log:
        f"{LOGS}/digest_twin.log",
    benchmark:
        f"{RESULTS}/benchmarks/digest_twin.tsv"
    conda:
        ENV
    script:
        "../scripts/digest_twin.py"


rule check_twin_physics:
    input:
        code=code("check_twin_physics"),
        shards=sequence_folders(),
        metadata=f"{RAW}/dataset.yaml",
    output:
        table=f"{RESULTS}/data_checks/twin_physics.csv",
        summary=f"{RESULTS}/data_checks/twin_physics.json",
    log:
        f"{LOGS}/check_twin_physics.log",
    conda:
        ENV
    script:
        "../scripts/check_twin_physics.py"
