# DVC versions data and models; Snakemake owns the DAG. `publish` records what this run made in
# pointer files (commit them, then `dvc push`); with data.source dvc the raw dataset is pulled.

# DVC talks to the remote and hashes the repository: from the machine Snakemake runs on, not a cluster node
localrules:
    publish_artifacts,
    write_manifest,
    publish,
    published,


if SOURCE == "dvc":

    localrules:
        pull_dataset,


    checkpoint pull_dataset:
        input:
            pointer=f"{RAW}.dvc",
        output:
            metadata=f"{RAW}/dataset.yaml",
            # the snapshots too, where the dataset has them (pulled_snapshots): not declared, as it may not
            shards=[directory(p) for p in sequence_folders()],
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


# what a clone must match before `--touch published` may mark the pulled jobs done (xmodal.sharing)
rule write_manifest:
    input:
        code=code("write_manifest"),
        pointers=rules.publish_artifacts.output,
        # what the manifest describes: editing any of it makes the published manifest stale
        described=sorted(code_digests(workflow.basedir)) + [config["data"]["objects_file"]],
    output:
        MANIFEST,
    params:
        config=config,
        dataset=DS,
        experiments=PUBLISHED_EXPERIMENTS,
        folders=PUBLISHED,
    log:
        f"{LOGS}/write_manifest.log",
    conda:
        ENV
    script:
        "../scripts/write_manifest.py"


rule publish:
    input:
        rules.publish_artifacts.output,
        MANIFEST,


# After `dvc pull`, `snakemake --touch published` marks the pulled jobs done (pulled files get new
# timestamps in no particular order) and records their params, so later changes rerun just what they affect.
onstart:
    # the touch records the clone's config and code as the provenance of the pulled files: check them first
    if "published" in workflow.dag_settings.targets:
        problems = manifest_problems(MANIFEST, config, workflow.basedir, DS)
        if problems:
            raise WorkflowError(f"not marking the pulled files done, this clone differs from {MANIFEST}: " + "; ".join(problems))


rule published:
    input:
        published_models(),
