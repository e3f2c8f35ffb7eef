# SLURM profile (snakemake-executor-plugin-slurm 2.8.0). Use from the repository root, on a login node
# whose filesystem the compute nodes share:
#
#   snakemake --profile profiles/slurm                      # the default DAG
#   XMODAL_SLURM_PARTITION=batch XMODAL_SLURM_ACCOUNT=lab snakemake --profile profiles/slurm
#
# See docs/cluster.md. profiles/default (cores: 2) is still read as the workflow profile and wins key by
# key; `cores` only caps each job's threads (learning.threads is 1, so nothing is lost).
#
# Resource numbers come from results/twin/benchmarks/ (the default configuration, 2-core machine,
# CPU torch): `s` = wall seconds, `max_rss` = MB, worst job of each rule. Memory is about 3x the worst
# RSS, rounded up to 1000 MB steps; wall time is the worst job times 30 or more, so a slower node or a
# bigger configuration still fits. Short limits backfill sooner: do not raise them without a reason.
__use_yte__: true
__definitions__:
  - import os

executor: slurm
# At most this many jobs queued or running at once. The widest level of the default DAG is 44
# simulation jobs (26 sequence + 18 snapshot shards); 60 leaves room for the training fan-out of the
# ablations and stays under common per-user submit limits.
jobs: 60
# Outputs are written on compute nodes and read here over the shared filesystem (NFS may lag).
latency-wait: 60
# One retry, with twice the wall time and memory (see `attempt` below). A training job killed at its
# time limit resumes from its checkpoint (docs/methods.md), so the retry continues instead of restarting.
retries: 1
show-failed-logs: true
# Jobs of this workflow last seconds to minutes: ask SLURM for their state after 20 s, not 40 s.
slurm-init-seconds-before-status-checks: 20

default-resources:
  # Light rules (describe_dataset, fit_scalers, label_snapshots, build_snapshot_set, audit_labels,
  # check_informativeness, check_twin_physics, summarise_experiment, write_paper): worst max_rss is
  # 278 MB (check_informativeness), worst wall time 11.4 s.
  mem_mb: 1000
  runtime: 15                 # minutes
  # Partition and account: from the environment when set; otherwise none is sent and SLURM's default
  # partition (the one `sinfo` marks with *) is used, and the plugin guesses the account via sacct.
  ?if os.environ.get("XMODAL_SLURM_PARTITION"):
    slurm_partition: ?os.environ["XMODAL_SLURM_PARTITION"]
  ?if os.environ.get("XMODAL_SLURM_ACCOUNT"):
    slurm_account: ?os.environ["XMODAL_SLURM_ACCOUNT"]

set-resources:
  # Simulation: one job per (split, object) shard, single-threaded MuJoCo + EGL rendering on the CPU.
  simulate_sequences:         # max_rss 304 MB, 4.5-17.9 s (grows with sequences_per_object x sequence_steps)
    mem_mb: 1000              # the rule's own 2000 MB is the local scheduling budget; RSS never gets near
    runtime: 15
  simulate_snapshots:         # max_rss 272 MB, 1.1-2.9 s
    mem_mb: 1000
    runtime: 15
  ingest_sequences:           # max_rss 175 MB, 0.7-1.9 s
    mem_mb: 1000
    runtime: 15
  label_frames:               # max_rss 149 MB, 1.1-3.6 s (OpenCV on 96 x 96 frames)
    mem_mb: 1000
    runtime: 15
  make_windows:               # max_rss 403 MB (L100_S50, the most windows), 1.4-4.6 s; RSS grows with
    mem_mb: 2000              # the number of windows, so shorter windows or strides need more
    runtime: 15
  # Learning. threads come from config learning.threads (1): the rules pass the same number to
  # torch.set_num_threads and the plugin turns it into --cpus-per-task, so raise it in the config
  # (`--config` or a config file), never with set-threads, or SLURM books cores torch does not use.
  # GPU: `gpu: 1` becomes `sbatch --gpus=1` (and `srun --gpus=1` inside the job). torch picks CUDA
  # when it sees it, which needs a CUDA build of torch 2.13.0 on the nodes (pyproject pins the CPU
  # wheel) and gives different numbers than the CPU. On a CPU-only cluster drop the `gpu` lines.
  train_vision:               # phase 1 VAE: max_rss 946 MB; 200-225 s for 100 epochs (~2.1 s/epoch, CPU)
    mem_mb: 4000 * attempt    # the rule's 4000 MB: worst RSS x 3, and room for a CUDA context on a GPU
    runtime: 60 * attempt     # 100 epochs: ~4 min. config/paper-budget.yaml (5000 epochs): ~3.3 h on
    gpu: 1                    # the CPU, so override runtime (docs/cluster.md) or rely on the GPU
  train_haptic:               # phase 2, all seeds of a strategy batched: max_rss 969 MB, 301-363 s for
    mem_mb: 4000 * attempt    # 10 seeds and <= 100 epochs (window_400 is the slowest window)
    runtime: 60 * attempt     # paper-budget (20000 epochs): up to ~18 h on the CPU
    gpu: 1
  transfer_latent:            # max_rss 703 MB, 10.7-20.1 s. No GPU on purpose: xmodal.learn.transfer runs the
    mem_mb: 2000              # phase-1 encoder on the CPU (one thread) and never moves to CUDA
    runtime: 15
  evaluate_experiment:        # max_rss 335 MB, 7.0-10.8 s (figures, bootstrap CIs)
    mem_mb: 1000
    runtime: 15
  evaluate_online:            # max_rss 438 MB, 39.8 s (replays every test/untrained recording at 10 Hz)
    mem_mb: 2000
    runtime: 30
