# Ingestion: validate every raw recording, resample to the model rate, fit scalers on train only.


rule ingest_sequences:
    input:
        code=code("ingest_sequences"),
        shard=f"{RAW}/sequences/{{split}}/{{object}}",
        files=shard_files("sequences"),
        metadata=f"{RAW}/dataset.yaml",
    output:
        f"{INTERIM}/signals/{{split}}/{{object}}.parquet",
    params:
        rate_hz=SIM["rate_hz"],
        # the twin records a known number per shard; a lab's folder is read as it is
        expected=lambda w: sequences_in(w.split) if SOURCE == "simulate" else None,
    priority: SHARD_READER_PRIORITY
    log:
        f"{LOGS}/ingest_sequences/{{split}}/{{object}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/ingest_sequences/{{split}}/{{object}}.tsv"
    conda:
        ENV
    script:
        "../scripts/ingest_sequences.py"


rule fit_scalers:
    input:
        code=code("fit_scalers"),
        signals=expand(f"{INTERIM}/signals/train/{{object}}.parquet", object=TRAIN_OBJECTS),
    output:
        f"{PROCESSED}/scalers.json",
    params:
        low=config["normalise"]["low"],
        high=config["normalise"]["high"],
    log:
        f"{LOGS}/fit_scalers.log",
    conda:
        ENV
    script:
        "../scripts/fit_scalers.py"
