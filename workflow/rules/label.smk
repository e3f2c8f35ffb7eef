# OpenCV labelling of the camera frames and snapshots, and its audit against simulator truth.


rule label_frames:
    input:
        code=code("label_frames"),
        shard=f"{RAW}/sequences/{{split}}/{{object}}",
        files=shard_files("sequences"),
        metadata=f"{RAW}/dataset.yaml",
    output:
        f"{INTERIM}/labels/{{split}}/{{object}}.parquet",
    params:
        labelling=config["labelling"],
    priority: SHARD_READER_PRIORITY
    log:
        f"{LOGS}/label_frames/{{split}}/{{object}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/label_frames/{{split}}/{{object}}.tsv"
    conda:
        ENV
    script:
        "../scripts/label_frames.py"


rule label_snapshots:
    input:
        code=code("label_snapshots"),
        shard=lambda w: pulled_snapshots(w, [w.object])[0],
        files=shard_files("snapshots"),
        metadata=f"{RAW}/dataset.yaml",
    output:
        f"{INTERIM}/snapshot_labels/{{split}}/{{object}}.parquet",
    params:
        labelling=config["labelling"],
    priority: SHARD_READER_PRIORITY
    log:
        f"{LOGS}/label_snapshots/{{split}}/{{object}}.log",
    conda:
        ENV
    script:
        "../scripts/label_snapshots.py"


rule audit_labels:
    input:
        code=code("audit_labels"),
        frame_labels=[f"{INTERIM}/labels/{s}/{o}.parquet" for s, o in SEQUENCE_SHARDS],
        frame_shards=sequence_folders(),
        snapshot_labels=[f"{INTERIM}/snapshot_labels/{s}/{o}.parquet" for s, o in SNAPSHOT_SHARDS],
        snapshot_shards=SNAPSHOT_FOLDERS,
    output:
        table=f"{RESULTS}/label_audit/audit.csv",
        markdown=f"{RESULTS}/label_audit/audit.md",
        summary=f"{RESULTS}/label_audit/summary.json",
        png=report(
            f"{RESULTS}/label_audit/label_audit.png",
            caption="../report/label_audit.rst",
            category="Data",
            subcategory="Label audit",
        ),
        svg=f"{RESULTS}/label_audit/label_audit.svg",
    log:
        f"{LOGS}/audit_labels.log",
    benchmark:
        f"{RESULTS}/benchmarks/audit_labels.tsv"
    conda:
        ENV
    script:
        "../scripts/audit_labels.py"
