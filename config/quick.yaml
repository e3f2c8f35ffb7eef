# Small configuration for CI and smoke tests: the whole DAG in a few minutes.
# Use with: snakemake --cores 2 --configfile config/quick.yaml  (merged over config/config.yaml)
# It runs: the reproduction (every run: 4 strategies and the references, seed 0) and the ablation axes
# alpha [alpha_0, reproduction], window [window_short, reproduction], strategy, shape_loss and modality;
# the β axis of config.yaml is switched off ([]).
dataset: twin-quick
data:
  objects: [prism_wood, cylinder_heavy, sphere_large, sphere_small, u_sphere_medium]
simulation:
  sequence_steps: 300
  sequences_per_object: {train: 2, test: 1, untrained: 1}
  snapshots_per_object: {train: 4, test: 2}
windows:
  length: 100
  stride: 50
informativeness:
  n_estimators: 20
learning:
  seeds: [0]
  ablation_seeds: [0]
  strategies: [head, none, distill, init_state, gru_none, gru_head, gru_distill, trees]
  phase1: {epochs: 3, batch_size: 8}
  phase2: {epochs: 3, batch_size: 16}
  references:
    gru: {units: 8, patch_steps: 5, step_encoder: 16, epochs: 3, batch_size: 16}
    trees: {n_estimators: 10}
experiments:
  window_short: {window_length: 50}
  class_loss: {shape_loss: class, strategies: [head, none], seeds: [0]}
data_efficiency:
  sizes: [2, 3]                # 3 > the 2 simulated train sequences: one more per object from the pool
  strategies: [head, none, trees]
  seeds: [0, 1]
robustness:                    # `snakemake --cores 2 robustness --configfile config/quick.yaml`: one more twin
  dataset_seeds: [1]
  seeds: [0]                   # the reproduction's seed
  strategies: [head, none, trees]
paper_dir: results/twin-quick/paper
ablations:
  alpha: [alpha_0, reproduction]
  window: [window_short, reproduction]
  strategy: [reproduction]
  beta: []                     # config files merge: without this, config.yaml's β axis would run too
include_ablations_in_paper: true
