# Used automatically by `snakemake` run from the repository root (Snakemake's workflow profile):
# one machine, the two cores the paper-scale run is budgeted for. `snakemake --cores 2` is the same.
cores: 2
show-failed-logs: true
# Besides planning when a job ends, Snakemake re-plans once per rate-limit timespan while jobs wait for
# a core (default 100/1s), and each plan stats every input of every waiting job (the shard readers list
# thousands of frames; they run first, see their `priority`). Ten seconds cuts those re-plans tenfold.
# Jobs still start the moment one ends; Snakemake's exit after the last job waits up to the timespan
# (benchmarks/results/scheduler_overhead.json).
max-jobs-per-timespan: "100/10s"
