# The paper's epoch counts (5000 for phase 1, 20000 for phase 2), without early stopping.
# For a GPU or a cluster: snakemake --configfile config/paper-budget.yaml ... (merged over config.yaml)
learning:
  phase1: {epochs: 5000, patience: null}
  phase2: {epochs: 20000, patience: null}
