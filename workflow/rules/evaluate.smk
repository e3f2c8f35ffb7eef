# Evaluation: the paper's figures and tables per experiment, the ablation tables, and paper/.


rule evaluate_experiment:
    input:
        code=code("evaluate_experiment"),
        latents=lambda w: expand(f"{RESULTS}/phase1/{EXPERIMENTS[w.experiment]['phase1_key']}/seed{{seed}}/latents.npz", seed=EXPERIMENTS[w.experiment]["seeds"] if HAS_VISION else []),
        haptic=phase2_folders,
        metadata=f"{RAW}/dataset.yaml",
    output:
        reproduction=f"{RESULTS}/{{experiment}}/evaluation/reproduction.csv",
        overall=f"{RESULTS}/{{experiment}}/evaluation/overall.csv",
        summary=f"{RESULTS}/{{experiment}}/evaluation/summary.json",
        claims=f"{RESULTS}/{{experiment}}/evaluation/claims.md",
        per_seed=f"{RESULTS}/{{experiment}}/evaluation/per_seed.csv",
        errors=f"{RESULTS}/{{experiment}}/evaluation/errors.parquet",
        **{
            name: report(
                f"{RESULTS}/{{experiment}}/figures/{name}.png",
                caption=f"../report/{name}.rst",
                category="{experiment}",
                subcategory="Figures",
            )
            for name in EXPERIMENT_FIGURES
        },
    params:
        seeds=lambda w: EXPERIMENTS[w.experiment]["seeds"],
        claims=config["claims"],
        runs=experiment_runs,
        predictions=lambda w: phase2_files(w, "predictions.parquet"),
        histories=lambda w: phase2_files(w, "history.csv"),
        metrics=lambda w: phase2_files(w, "metrics.json"),
        budgets=epoch_budgets,
        out_dir=lambda w, output: str(Path(output.summary).parent),
        figure_dir=lambda w, output: str(Path(output.training_curves).parent),
    log:
        f"{LOGS}/evaluate_experiment/{{experiment}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/evaluate_experiment/{{experiment}}.tsv"
    conda:
        ENV
    script:
        "../scripts/evaluate_experiment.py"


ONLINE_SPLITS = [s for s in SEQUENCE_SPLITS if s != "train"]


rule evaluate_online:
    input:
        code=code("evaluate_online"),
        haptic=lambda w: f"{RESULTS}/{w.experiment}/phase2/{ONLINE_STRATEGY}",
        scalers=f"{PROCESSED}/scalers.json",
        metadata=f"{RAW}/dataset.yaml",
        shards=sequence_folders(ONLINE_SPLITS),
        labels=[f"{INTERIM}/labels/{s}/{o}.parquet" for s in ONLINE_SPLITS for o in objects_of(s)],
    output:
        tracks=f"{RESULTS}/{{experiment}}/online/tracks.parquet",
        table=f"{RESULTS}/{{experiment}}/online/errors.csv",
        markdown=f"{RESULTS}/{{experiment}}/online/errors.md",
        trained=report(f"{RESULTS}/{{experiment}}/figures/tracking_trained.png", caption="../report/tracking_trained.rst",
                       category="{experiment}", subcategory="Online recognition"),
        untrained=report(f"{RESULTS}/{{experiment}}/figures/tracking_untrained.png", caption="../report/tracking_untrained.rst",
                         category="{experiment}", subcategory="Online recognition"),
        snapshots=report(f"{RESULTS}/{{experiment}}/figures/online_snapshots.png", caption="../report/online_snapshots.rst",
                         category="{experiment}", subcategory="Online recognition"),
    params:
        model=lambda w, input: f"{input.haptic}/seed{EXPERIMENTS[w.experiment]['seeds'][0]}/model.pt",
        sequences=lambda w, input: str(Path(input.shards[0]).parents[1]),
        stems=lambda w, output: {k: str(Path(output[k]).with_suffix("")) for k in ("trained", "untrained", "snapshots")},
    log:
        f"{LOGS}/evaluate_online/{{experiment}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/evaluate_online/{{experiment}}.tsv"
    conda:
        ENV
    script:
        "../scripts/evaluate_online.py"
