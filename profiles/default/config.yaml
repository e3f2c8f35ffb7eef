# Used automatically by `snakemake` run from the repository root (Snakemake's workflow profile):
# one machine, the two cores the paper-scale run is budgeted for. `snakemake --cores 2` is the same.
cores: 2
show-failed-logs: true
# Snakemake re-plans when a job ends and, besides, once per rate-limit timespan (default 100/1s). Each
# plan stats every input of every job that waits for a core (tens of thousands of raw files early in
# the run), so the once-a-second re-plan kept the Snakemake process at ~70 % of a core, taken from the
# jobs. Jobs still start the moment one ends; a longer timespan only delays Snakemake's exit after the
# last job by up to that long (benchmarks/results/scheduler_overhead.json).
max-jobs-per-timespan: "100/10s"
