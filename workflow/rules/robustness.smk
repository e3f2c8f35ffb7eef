# The robustness target: the reproduction's claims decided again with the variation between
# independently simulated twins (the default twin and ROBUSTNESS_TWINS, each its own module).


if ROBUSTNESS_TWINS:

    rule decide_robustness:
        input:
            code=code("decide_robustness"),
            per_seed=[f"{RESULTS}/{REPRODUCTION}/evaluation/per_seed.csv"]
            + [f"results/{twin}/{REPRODUCTION}/evaluation/per_seed.csv" for twin in ROBUSTNESS_TWINS],
        output:
            table=f"{RESULTS}/robustness/claims.csv",
            markdown=f"{RESULTS}/robustness/claims.md",
            per_dataset=f"{RESULTS}/robustness/per_dataset.csv",
            models=f"{RESULTS}/robustness/models.csv",
        params:
            datasets=[DS] + list(ROBUSTNESS_TWINS),
            seeds=config["robustness"]["seeds"],
            strategies=config["robustness"]["strategies"],
            claims=config["claims"],
        log:
            f"{LOGS}/decide_robustness.log",
        conda:
            ENV
        script:
            "../scripts/decide_robustness.py"

    rule robustness:
        input:
            rules.decide_robustness.output,
