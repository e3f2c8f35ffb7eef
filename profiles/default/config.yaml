# Used automatically by `snakemake` run from the repository root (Snakemake's workflow profile):
# one machine, the two cores the paper-scale run is budgeted for. `snakemake --cores 2` is the same.
cores: 2
show-failed-logs: true
