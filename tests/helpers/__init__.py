"""Helpers shared by the tests: private workflow copies, Snakemake runs, digests, a local SLURM."""
