# Ablation tables and the generated paper/ folder.


rule collect_ablations:
    input:
        code=code("collect_ablations"),
        overall=lambda w: expand(f"{RESULTS}/{{experiment}}/evaluation/overall.csv", experiment=ABLATIONS[w.axis]),
    output:
        table=f"{RESULTS}/ablations/{{axis}}.csv",
        markdown=f"{RESULTS}/ablations/{{axis}}.md",
        plot=report(f"{RESULTS}/ablations/{{axis}}.png", caption="../report/ablations.rst", category="Ablations"),
    wildcard_constraints:
        axis="|".join(ABLATIONS) or "no_axis",
    params:
        axis=lambda w: w.axis,
        experiments=lambda w: ABLATIONS[w.axis],
        settings=lambda w: {name: EXPERIMENTS[name] for name in ABLATIONS[w.axis]},
    log:
        f"{LOGS}/collect_ablations/{{axis}}.log",
    conda:
        ENV
    script:
        "../scripts/collect_ablations.py"


rule ablations:
    input:
        expand(f"{RESULTS}/ablations/{{axis}}.md", axis=ABLATIONS),


rule collect_data_efficiency:
    input:
        code=code("collect_data_efficiency"),
        per_seed=expand(f"{RESULTS}/{{experiment}}/evaluation/per_seed.csv", experiment=DATA_EFFICIENCY),
        errors=expand(f"{RESULTS}/{{experiment}}/evaluation/errors.parquet", experiment=DATA_EFFICIENCY),
    output:
        claims=f"{RESULTS}/data_efficiency/claims.md",
        table=f"{RESULTS}/data_efficiency/by_size.csv",
        figure=report(
            f"{RESULTS}/data_efficiency/data_efficiency.png",
            caption="../report/data_efficiency.rst",
            category="Data efficiency",
        ),
    params:
        sizes=[EXPERIMENTS[name]["phase2"]["train_sequences"] for name in DATA_EFFICIENCY],
        claims=config["claims"],
        out_dir=lambda w, output: str(Path(output.claims).parent),
    log:
        f"{LOGS}/collect_data_efficiency.log",
    conda:
        ENV
    script:
        "../scripts/collect_data_efficiency.py"


rule data_efficiency:
    input:
        rules.collect_data_efficiency.output,


rule write_paper:
    input:
        code=code("write_paper"),
        evaluation=f"{RESULTS}/{REPRODUCTION}/evaluation/summary.json",
        claims=f"{RESULTS}/{REPRODUCTION}/evaluation/claims.md",
        figures=expand(f"{RESULTS}/{REPRODUCTION}/figures/{{name}}.png", name=FIGURES),
        audit_png=f"{RESULTS}/label_audit/label_audit.png",
        audit=f"{RESULTS}/label_audit/summary.json",
        informativeness=f"{RESULTS}/data_checks/informativeness.json",
        physics=f"{RESULTS}/data_checks/twin_physics.json",
        twin_digests=TWIN_DIGESTS,
        methods="docs/methods.md",
        online=f"{RESULTS}/{REPRODUCTION}/online/errors.md",
        online_figures=expand(f"{RESULTS}/{REPRODUCTION}/figures/{{name}}.png", name=ONLINE_FIGURES),
        ablations=expand(f"{RESULTS}/ablations/{{axis}}.md", axis=PAPER_ABLATIONS),
        ablation_plots=expand(f"{RESULTS}/ablations/{{axis}}.png", axis=PAPER_ABLATIONS),
        efficiency=[f"{RESULTS}/data_efficiency/{name}" for name in ("claims.md", "by_size.csv", "data_efficiency.png")]
        if config["include_data_efficiency_in_paper"]
        else [],
        robustness=[f"{RESULTS}/robustness/{name}" for name in ("claims.md", "models.csv")]
        if ROBUSTNESS_TWINS and config.get("include_robustness_in_paper")
        else [],
    output:
        document=f"{PAPER}/reproduction.md",
        methods=f"{PAPER}/methods.md",
        figures=expand(f"{PAPER}/figures/{{name}}.png", name=FIGURES + ONLINE_FIGURES + ["label_audit"]),
        ablation_plots=expand(f"{PAPER}/figures/ablation_{{axis}}.png", axis=PAPER_ABLATIONS),
        efficiency_plot=[f"{PAPER}/figures/data_efficiency.png"] if config["include_data_efficiency_in_paper"] else [],
    params:
        evaluation_dir=lambda w, input: str(Path(input.evaluation).parent),
        figure_dir=lambda w, input: str(Path(input.figures[0]).parent),
        out_dir=lambda w, output: str(Path(output.document).parent),
        settings=EXPERIMENTS[REPRODUCTION],
        ablation_axes=PAPER_ABLATIONS,
        command=PAPER_COMMAND,
        online_run={"model": MODEL_NAMES[ONLINE_STRATEGY], "seed": EXPERIMENTS[REPRODUCTION]["seeds"][0]},
    log:
        f"{LOGS}/write_paper.log",
    conda:
        ENV
    script:
        "../scripts/write_paper.py"
