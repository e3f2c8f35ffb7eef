# Evaluation: the paper's figures and tables per experiment, the ablation tables, and paper/.


rule evaluate_experiment:
    input:
        code=code(*CORE_CODE, "targets.py", "evaluation.py", "figures.py"),
        latents=lambda w: expand(f"{RESULTS}/phase1/{EXPERIMENTS[w.experiment]['phase1_key']}/seed{{seed}}/latents.npz", seed=EXPERIMENTS[w.experiment]["seeds"]),
        predictions=lambda w: phase2_files(w, "predictions.parquet"),
        histories=lambda w: phase2_files(w, "history.csv"),
        metadata=f"{RAW}/dataset.yaml",
    output:
        reproduction=f"{RESULTS}/{{experiment}}/evaluation/reproduction.csv",
        overall=f"{RESULTS}/{{experiment}}/evaluation/overall.csv",
        summary=f"{RESULTS}/{{experiment}}/evaluation/summary.json",
        **{
            name: report(
                f"{RESULTS}/{{experiment}}/figures/{name}.png",
                caption=f"../report/{name}.rst",
                category="{experiment}",
                subcategory="Figures",
            )
            for name in FIGURES
        },
    params:
        seeds=lambda w: EXPERIMENTS[w.experiment]["seeds"],
        runs=experiment_runs,
        out_dir=lambda w, output: str(Path(output.summary).parent),
        figure_dir=lambda w, output: str(Path(output.latent_pca).parent),
    log:
        f"{LOGS}/evaluate_experiment/{{experiment}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/evaluate_experiment/{{experiment}}.tsv"
    conda:
        ENV
    script:
        "../scripts/evaluate_experiment.py"
