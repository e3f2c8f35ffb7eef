# xmodal configuration: the paper's values. Validated against workflow/schemas/config.schema.yaml
# when the workflow starts; unknown keys and out-of-range values fail before any job runs.

dataset: twin            # data/raw/<dataset>, data/processed/<dataset>, results/<dataset>

data:
  source: simulate       # simulate: the MuJoCo twin writes data/raw/<dataset>;
                         # dvc: a rule runs `dvc pull data/raw/<dataset>.dvc`;
                         # path: an existing folder in the raw format (docs/raw-format.md), e.g. from `xmodal import-rosbag`
  path: null             # the folder read when source is path
  objects_file: config/objects.yaml
  objects: all           # "all", or a list of object ids to use

simulation:
  seed: 0
  physics_timestep_s: 0.002
  rate_hz: 50            # sensor rate
  frame_rate_hz: 10      # camera frames for labelling
  settle_s: 0.6          # the object settles before recording starts (not recorded)
  sequence_steps: 1000   # 20 s at 50 Hz
  sequences_per_object: {train: 8, test: 15, untrained: 5}
  snapshots_per_object: {train: 30, test: 4}
  rolling_friction: 0.0002
  box:
    outer_mm: [100, 120, 70]   # width (x), length (y), height (z)
    wall_mm: 6.3
    mass_kg: 0.21              # 6.3 mm plywood
  pads:
    sensor_y_mm: [-15, 15]     # two tactile sensors per finger, 2 x 2 units each: 16 units in all
    unit_pitch_mm: 8
    grasp_height_mm: 30        # above the inner floor
    k_normal_n_per_m: 4000     # per unit
    k_shear_n_per_m: 1000      # per unit, in both shear directions
    damping_ratio: 0.25
    grip_force_n: 12           # squeeze per finger
    shear_coupling: 0.5        # a unit reads normal + coupling * shear towards its corner
  arm:
    home_m: [0.0, 0.0, 0.8]
    armature: 2.0
    kp_slide: 20000
    kp_hinge: 20000
    hand_mass_kg: 0.6
  motion:
    tilt_deg: 35               # roll and pitch targets in [-tilt, tilt]
    yaw_deg: 25
    translation_mm: 60         # xyz targets in [-t, t] around home
    move_s: [0.8, 2.0]         # duration of each minimum-jerk move
    pause_s: [0.0, 0.3]
  camera:
    width_px: 96
    height_px: 96
    height_mm: 250             # above the inner floor, looking down
    fovy_deg: 30
  noise:                       # standard deviations of white sensor noise
    pose_mm: 0.1
    pose_deg: 0.05
    force_n: 0.05
    torque_nm: 0.003
    tactile_n: 0.02
    mic_v: 0.002
    bias_scale: 1.0            # per-recording offsets, in units of the noise above
  mic:
    decay_mm: 50               # attenuation length from contact to microphone
    impact_gain: 0.05          # volts per newton of change per physics step
    friction_gain: 0.02        # volts per (newton * metre/second)

labelling:
  hsv_lower: [100, 120, 40]    # OpenCV HSV bounds of the blue object
  hsv_upper: [130, 255, 255]
  min_area_px: 12              # smaller blobs mean "no object in this frame"

windows:
  length: 250                  # steps (5 s at 50 Hz)
  stride: 50

normalise:
  low: 0.2                     # sensorimotor channels are min-max scaled to [low, high]
  high: 0.8

informativeness:
  seed: 0
  n_estimators: 200

learning:
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]   # the reproduction's seeds. Phase 1: a job per seed; phase 2: a job
                                          # per (experiment, strategy) trains its seeds as one batched computation
  ablation_seeds: [0, 1, 2, 3, 4]         # every other experiment's, unless it sets its own
  strategies: [head, none, gru_none, gru_head, trees]
                               # the paper's model: none = baseline; head | distill | init_state = transfer;
                               # references: gru_none | gru_head | gru_distill (GRU, class loss), trees (ExtraTrees)
  threads: 1                   # torch threads per training job (two jobs share the 2 cores)
  phase1:                      # vision VAE on the snapshots
    alpha: 0.25                # weight of the KL term
    beta: 0.5                  # weight of the reconstruction term
    latent_dim: 15
    epochs: 100                # the paper trains 5000; see config/paper-budget.yaml
    patience: 25               # early stop on the validation loss
    batch_size: 32
    lr: 0.001
    val_fraction: 0.1          # of the training snapshots, stratified by object
  phase2:                      # haptic-audio encoder + LSTM on the windows
    hidden: 15                 # LSTM units: the visual latent's size, for transfer
    encoder_hidden: 128
    epochs: 100                # the paper trains 20000; see config/paper-budget.yaml
    min_epochs: 0              # patience may stop a model only after this many epochs (0: from the first)
    patience: 25
    batch_size: 64
    lr: 0.003
    loss_balance: none         # the paper's unweighted sum; chance: each target's loss over its constant
                               # predictor's; uncertainty: learned weights (Kendall et al. 2018); docs/methods.md
    val_sequences_per_object: 1  # whole training sequences held out for model selection
    distill_weight: 1.0        # only for the distill strategy
    curve_every: 4             # the per-epoch test curve (history test_prediction) reads every 4th test window of
                               # each sequence (1 = all); final metrics and predictions always use all windows
    shape_loss: regression     # the paper's: shape as one regressed label; class: cross-entropy over the classes
    channels: all              # the inputs of phase 2 and the references: all, or channel and group names
                               # (pose, force_torque, tactile, mic; or a dataset's own, docs/raw-format.md)
  references:                  # beside the paper's model, on the same windows, validation splits and seeds;
                               # sizes chosen on the validation split (docs/methods.md)
    gru:                       # step encoder -> patches -> GRU -> sigmoid layer of the latent's size -> head; class loss
      units: 32                # sized on validation with the balanced loss and the LSTM's budget, run in
      patch_steps: 10          # full as sized (no early stop): benchmarks/results/choose_reference_*.json;
      step_encoder: 128        # patch_steps: consecutive steps read as one input (10 = 200 ms at 50 Hz);
      summary_readout: true    # step_encoder: hidden width of a per-step encoder in front (the paper's form), or null;
      dropout: 0.0             # summary_readout: the readout also reads each channel's mean, std, max and min over
                               # the window; dropout: fraction of the GRU's and the readout's inputs zeroed in training
      epochs: 100
      min_epochs: 0
      patience: null
      batch_size: 64
      lr: 0.003
      loss_balance: chance     # every target on one scale, so that selection and stopping weigh them alike
    trees:                     # ExtraTrees on window summary features
      n_estimators: 200

claims:                        # how evaluation decides the paper's claims, declared before any run (docs/methods.md)
  alpha: 0.05
  comparisons:                 # [transfer run, the same model from scratch]: each pair is its own family for
    - [head, none]             # Holm's correction and the adjusted intervals (on the data-efficiency axis,
    - [distill, none]          # each pair at each size), so that adding a run never moves another's verdict
    - [init_state, none]
    - [gru_head, gru_none]
    - [gru_distill, gru_none]
  equivalence_margins:         # a paired difference inside +/- margin counts as none (paired TOST)
    position_error_mm: 2.0
    orientation_error_deg: 3.0
    shape_accuracy: 0.03       # 3 points
    first_epoch_test_error: null   # in model units, with no agreed size: not tested for equivalence
  bootstrap:                   # intervals that also resample the test sequences, within each object
    resamples: 2000
    seed: 0

experiments:                   # name -> overrides; results/<dataset>/<name>/
  reproduction: {}             # the paper's settings
  alpha_0: {alpha: 0, strategies: [head]}
  alpha_1: {alpha: 1, strategies: [head]}
  beta_0: {beta: 0, strategies: [head]}
  beta_1: {beta: 1, strategies: [head]}
  window_100: {window_length: 100}
  window_400: {window_length: 400}
  # each transfer run beside its from-scratch partner, so that its claims are decided (claims.md)
  strategies: {strategies: [none, distill, init_state, gru_none, gru_distill], seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
  class_loss: {shape_loss: class, strategies: [head, none], seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
  # which sensor carries shape, position and orientation: each group alone, beside all (the reproduction)
  modality_pose: {channels: [pose], strategies: [none, trees]}
  modality_force_torque: {channels: [force_torque], strategies: [none, trees]}
  modality_tactile: {channels: [tactile], strategies: [none, trees]}
  modality_mic: {channels: [mic], strategies: [none, trees]}

data_efficiency:               # `snakemake --cores 2 data_efficiency`: recognition against training-set size
  sizes: [2, 4, 8, 16, 32]     # training sequences per object, one of them held out for validation; beyond the
                               # train split's 8 the twin simulates more on demand (test and untrained unchanged)
  strategies: [head, none, gru_none, gru_head, trees]
  seeds: [0, 1, 2, 3, 4]

robustness:                    # `snakemake --cores 2 robustness`: the reproduction's claims on further twins, each
  dataset_seeds: [1, 2]        # simulated with its own simulation.seed (the default twin is the first dataset);
  seeds: [0, 1, 2, 3, 4]       # the training seeds on each (the default twin's are the first of its own)
  strategies: [head, none, trees, gru_none, gru_head]   # the paper's pair and the references

reproduce: reproduction        # the experiment that `snakemake` (rule all) runs and paper/ reports
paper_dir: paper
ablations:                     # axis -> experiments; `snakemake --cores 2 ablations` runs them
  alpha: [alpha_0, reproduction, alpha_1]
  beta: [beta_0, reproduction, beta_1]
  window: [window_100, reproduction, window_400]
  strategy: [reproduction, strategies]
  shape_loss: [reproduction, class_loss]
  modality: [modality_pose, modality_force_torque, modality_tactile, modality_mic, reproduction]
include_ablations_in_paper: false   # true: every axis above; or a list of axes, e.g. [modality]
include_data_efficiency_in_paper: false   # true: paper/ shows the data-efficiency axis (its runs join `snakemake`)
include_robustness_in_paper: false   # true: paper/ shows the claims over the robustness twins (their runs join `snakemake`)
