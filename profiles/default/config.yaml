# Used automatically by `snakemake` run from the repository root (Snakemake's workflow profile):
# one machine, the two cores the paper-scale run is budgeted for. `snakemake --cores 2` is the same.
cores: 2
show-failed-logs: true
# After a killed run (and `snakemake --unlock`, or `make recover`), redo the jobs it left incomplete
# instead of stopping to ask for the flag. The lock still keeps a second live run out, checkpoints
# rerun as a whole, staged table jobs replace their files, and training resumes from resume.pt.
rerun-incomplete: true
