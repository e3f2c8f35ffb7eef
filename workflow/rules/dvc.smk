# DVC versions data and models; Snakemake owns the DAG. `publish` records what this run made in
# pointer files (commit them, then `dvc push`); with data.source dvc the raw dataset is pulled.

# DVC talks to the remote and hashes the repository: from the machine Snakemake runs on, not a cluster node
localrules:
    publish_artifacts,
    publish,
    published,


if SOURCE == "dvc":

    localrules:
        pull_dataset,


    rule pull_dataset:
        input:
            pointer=f"{RAW}.dvc",
        output:
            metadata=f"{RAW}/dataset.yaml",
            shards=[directory(p) for p in RAW_SHARDS],
        log:
            f"{LOGS}/pull_dataset.log",
        conda:
            ENV
        shell:
            # --force: Snakemake removed the outputs before the job, so DVC restores them without asking
            f"{DVC} pull --force {{input.pointer}} > {{log}} 2>&1"


rule publish_artifacts:
    input:
        data=data_products(),
        models=published_models(),
    output:
        [f"{path}.dvc" for path in PUBLISHED],
    params:
        folders=PUBLISHED,
    log:
        f"{LOGS}/publish_artifacts.log",
    conda:
        ENV
    shell:
        f"{DVC} add {{params.folders}} > {{log}} 2>&1"


rule publish:
    input:
        rules.publish_artifacts.output,


# After `dvc pull`, `snakemake --touch published` marks the pulled jobs done (pulled files get new
# timestamps in no particular order) and records their params, so later changes rerun just what they affect.
rule published:
    input:
        published_models(),
