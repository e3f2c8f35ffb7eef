# Learning: phase 1 (vision VAE), the latent transfer artifact, phase 2 and its baseline.


rule train_vision:
    input:
        code=code("train_vision"),
        train=f"{PROCESSED}/snapshots/train.npz",
        test=f"{PROCESSED}/snapshots/test.npz",
        metadata=f"{RAW}/dataset.yaml",
    output:
        model=f"{RESULTS}/phase1/{{phase1}}/seed{{seed}}/model.pt",
        history=f"{RESULTS}/phase1/{{phase1}}/seed{{seed}}/history.csv",
        metrics=f"{RESULTS}/phase1/{{phase1}}/seed{{seed}}/metrics.json",
        latents=f"{RESULTS}/phase1/{{phase1}}/seed{{seed}}/latents.npz",
    params:
        settings=lambda w: {**PHASE1[w.phase1], "seed": int(w.seed), "threads": config["learning"]["threads"]},
        checkpoint=lambda w: f"{RESULTS}/phase1/{w.phase1}/seed{w.seed}/resume.pt",
    log:
        f"{LOGS}/train_vision/{{phase1}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/train_vision/{{phase1}}/seed{{seed}}.tsv"
    threads: config["learning"]["threads"]
    resources:
        mem_mb=4000,
    priority: PHASE1_PRIORITY
    conda:
        ENV
    script:
        "../scripts/train_vision.py"


rule transfer_latent:
    input:
        code=code("transfer_latent"),
        model=f"{RESULTS}/phase1/{{phase1}}/seed{{seed}}/model.pt",
        windows=lambda w: expand(f"{PROCESSED}/windows/{w.windows}/{{split}}.npz", split=SEQUENCE_SPLITS),
        shards=sequence_folders(),
        metadata=f"{RAW}/dataset.yaml",
    output:
        f"{RESULTS}/transfer/{{phase1}}/{{windows}}/seed{{seed}}/transfer.pt",
    params:
        splits=SEQUENCE_SPLITS,
        window_length=lambda w: WINDOW_SETTINGS[w.windows]["length"],
        sequences=lambda w, input: str(Path(input.shards[0]).parents[1]),
    log:
        f"{LOGS}/transfer_latent/{{phase1}}/{{windows}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/transfer_latent/{{phase1}}/{{windows}}/seed{{seed}}.tsv"
    priority: PHASE1_PRIORITY
    conda:
        ENV
    script:
        "../scripts/transfer_latent.py"


rule train_haptic:
    # one job per (experiment, strategy): its seeds train as one batched computation (xmodal.learn.haptic)
    # and each seed gets its own files in the folder, seed<N>/{model.pt, history.csv, metrics.json, predictions.parquet};
    # the trees reference (xmodal.learn.trees) writes only metrics.json and predictions.parquet
    input:
        code=code("train_haptic"),
        windows=lambda w: expand(
            f"{PROCESSED}/windows/{EXPERIMENTS[w.experiment]['windows_key']}/{{split}}.npz",
            split=experiment_splits(w.experiment),
        ),
        transfers=transfer_inputs,
        metadata=f"{RAW}/dataset.yaml",
        scalers=f"{PROCESSED}/scalers.json",
    output:
        directory(f"{RESULTS}/{{experiment}}/phase2/{{strategy}}"),
    params:
        settings=lambda w: {**EXPERIMENTS[w.experiment]["runs"][w.strategy], "threads": config["learning"]["threads"]},
        seeds=lambda w: EXPERIMENTS[w.experiment]["seeds"],
        splits=lambda w: experiment_splits(w.experiment),
        window=lambda w: {**EXPERIMENTS[w.experiment]["windows"], "rate_hz": SIM["rate_hz"]},
        checkpoint=lambda w: f"{RESULTS}/{w.experiment}/resume/phase2-{w.strategy}.pt",
    log:
        f"{LOGS}/train_haptic/{{experiment}}/{{strategy}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/train_haptic/{{experiment}}/{{strategy}}.tsv"
    threads: config["learning"]["threads"]
    resources:
        mem_mb=4000,
    conda:
        ENV
    script:
        "../scripts/train_haptic.py"


rule summarise_experiment:
    input:
        code=code("summarise_experiment"),
        vision=lambda w: expand(f"{RESULTS}/phase1/{EXPERIMENTS[w.experiment]['phase1_key']}/seed{{seed}}/metrics.json", seed=EXPERIMENTS[w.experiment]["seeds"] if HAS_VISION else []),
        haptic=phase2_folders,
        evaluation=f"{RESULTS}/{{experiment}}/evaluation/summary.json",
    output:
        table=f"{RESULTS}/{{experiment}}/summary.csv",
        markdown=f"{RESULTS}/{{experiment}}/summary.md",
    params:
        haptic=lambda w: phase2_files(w, "metrics.json"),
    log:
        f"{LOGS}/summarise_experiment/{{experiment}}.log",
    conda:
        ENV
    script:
        "../scripts/summarise_experiment.py"
