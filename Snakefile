# xmodal: visual-to-haptic-audio cross-modal transfer learning of hidden object characteristics.
# `snakemake --cores 2` runs the whole pipeline with config/config.yaml;
# `snakemake --cores 2 --configfile config/quick.yaml` runs the small CI configuration.

import sys

from snakemake.utils import min_version

from xmodal.core.logs import resume_hint
from xmodal.core.replan_timers import install_single_replan_timer

min_version("9.0")
# Snakemake 9.27 starts one more re-plan timer per finished job while jobs wait; keep one (see module)
install_single_replan_timer()


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"


wildcard_constraints:
    split="train|test|untrained|pool",
    object="[A-Za-z0-9_]+",
    length="[0-9]+",
    stride="[0-9]+",
    seed="[0-9]+",
    strategy="none|head|distill|init_state|gru_none|gru_head|gru_distill|trees",
    windows="L[0-9]+_S[0-9]+",
    experiment="[A-Za-z0-9_-]+",
    phase1="a[^/]+",


if SOURCE == "simulate":

    include: "workflow/rules/simulate.smk"


include: "workflow/rules/ingest.smk"
include: "workflow/rules/label.smk"
include: "workflow/rules/datasets.smk"
include: "workflow/rules/learn.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/paper.smk"
include: "workflow/rules/dvc.smk"


# The robustness target's further twins: this workflow again, as a module per twin with its own
# configuration (xmodal.config.robustness_configs); its rules are named <twin>_<rule>.
for ROBUST_TWIN, ROBUST_CONFIG in ROBUSTNESS_TWINS.items():

    module:
        name:
            ROBUST_TWIN
        snakefile:
            "Snakefile"
        config:
            ROBUST_CONFIG

    ROBUST_PREFIX = f"{ROBUST_TWIN}_"

    use rule * from ROBUST_TWIN exclude all as ROBUST_PREFIX*


include: "workflow/rules/robustness.smk"


onsuccess:
    report_twin_difference()


# a job failed (a killed Snakemake runs no handler: the hint names the recovery for that case too)
onerror:
    print(resume_hint(LOGS, workflow.overwrite_configfiles), file=sys.stderr)


rule all:
    input:
        data_products(),
        learning_products(),
    default_target: True
