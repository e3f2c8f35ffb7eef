$schema: "https://json-schema.org/draft/2020-12/schema"
description: xmodal workflow configuration. Unknown keys are errors, so typos fail before any job runs.
type: object
additionalProperties: false
required: [dataset, data, simulation, labelling, windows, normalise, informativeness, learning, claims, experiments, reproduce, paper_dir, ablations, include_ablations_in_paper, include_data_efficiency_in_paper, data_efficiency]
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  nonneg: {type: number, minimum: 0}
  count: {type: integer, minimum: 1}
  strategy: {enum: [none, head, distill, init_state, gru_none, gru_head, gru_distill, trees]}
  strategies:
    type: array
    items: {$ref: "#/$defs/strategy"}
    minItems: 1
    uniqueItems: true
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
  channels:                # "all", or channel and group names of the dataset (core.channels.select_channels)
    oneOf:
      - {const: all}
      - {type: array, items: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*$"}, minItems: 1, uniqueItems: true}
  epochs: {type: integer, minimum: 1}
  patience: {type: [integer, "null"], minimum: 1}
  loss_balance: {enum: [none, chance, uncertainty]}
  range2:
    type: array
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
  hsv:
    type: array
    items: {type: integer, minimum: 0, maximum: 255}
    minItems: 3
    maxItems: 3
properties:
  dataset:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: name of the dataset folder under data/raw, data/processed and results
  data:
    type: object
    additionalProperties: false
    required: [source, objects_file, objects]
    properties:
      source:
        enum: [simulate, dvc, path]
        description: "simulate: the twin writes data/raw/<dataset>; dvc: `dvc pull` fetches it; path: an existing raw-format folder"
      path:
        type: [string, "null"]
        description: the raw-format folder read when source is path (never modified)
      objects_file: {type: string}
      objects:
        oneOf:
          - {const: all}
          - {type: array, items: {type: string}, minItems: 1, uniqueItems: true}
  simulation:
    type: object
    additionalProperties: false
    required: [seed, physics_timestep_s, rate_hz, frame_rate_hz, settle_s, sequence_steps,
               sequences_per_object, snapshots_per_object, rolling_friction, box, pads, arm, motion, camera, noise, mic]
    properties:
      seed: {type: integer, minimum: 0}
      physics_timestep_s: {type: number, exclusiveMinimum: 0, maximum: 0.01}
      rate_hz: {$ref: "#/$defs/positive"}
      frame_rate_hz: {$ref: "#/$defs/positive"}
      settle_s: {$ref: "#/$defs/nonneg"}
      sequence_steps: {$ref: "#/$defs/count"}
      sequences_per_object:
        type: object
        additionalProperties: false
        required: [train, test, untrained]
        properties:
          train: {type: integer, minimum: 2}   # one sequence per object is held out for validation
          test: {$ref: "#/$defs/count"}
          untrained: {type: integer, minimum: 0}
      snapshots_per_object:
        type: object
        additionalProperties: false
        required: [train, test]
        properties:
          train: {type: integer, minimum: 2}
          test: {$ref: "#/$defs/count"}
      rolling_friction: {$ref: "#/$defs/nonneg"}
      box:
        type: object
        additionalProperties: false
        required: [outer_mm, wall_mm, mass_kg]
        properties:
          outer_mm: {type: array, items: {$ref: "#/$defs/positive"}, minItems: 3, maxItems: 3}
          wall_mm: {$ref: "#/$defs/positive"}
          mass_kg: {$ref: "#/$defs/positive"}
      pads:
        type: object
        additionalProperties: false
        required: [sensor_y_mm, unit_pitch_mm, grasp_height_mm, k_normal_n_per_m, k_shear_n_per_m, damping_ratio, grip_force_n, shear_coupling]
        properties:
          sensor_y_mm: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
          unit_pitch_mm: {$ref: "#/$defs/positive"}
          grasp_height_mm: {$ref: "#/$defs/positive"}
          k_normal_n_per_m: {$ref: "#/$defs/positive"}
          k_shear_n_per_m: {$ref: "#/$defs/positive"}
          damping_ratio: {$ref: "#/$defs/positive"}
          grip_force_n: {$ref: "#/$defs/positive"}
          shear_coupling: {$ref: "#/$defs/nonneg"}
      arm:
        type: object
        additionalProperties: false
        required: [home_m, armature, kp_slide, kp_hinge, hand_mass_kg]
        properties:
          home_m: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
          armature: {$ref: "#/$defs/positive"}
          kp_slide: {$ref: "#/$defs/positive"}
          kp_hinge: {$ref: "#/$defs/positive"}
          hand_mass_kg: {$ref: "#/$defs/positive"}
      motion:
        type: object
        additionalProperties: false
        required: [tilt_deg, yaw_deg, translation_mm, move_s, pause_s]
        properties:
          tilt_deg: {type: number, minimum: 0, maximum: 80}
          yaw_deg: {type: number, minimum: 0, maximum: 180}
          translation_mm: {$ref: "#/$defs/nonneg"}
          move_s: {$ref: "#/$defs/range2"}
          pause_s: {$ref: "#/$defs/range2"}
      camera:
        type: object
        additionalProperties: false
        required: [width_px, height_px, height_mm, fovy_deg]
        properties:
          width_px: {$ref: "#/$defs/count"}
          height_px: {$ref: "#/$defs/count"}
          height_mm: {$ref: "#/$defs/positive"}
          fovy_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 180}
      noise:
        type: object
        additionalProperties: false
        required: [pose_mm, pose_deg, force_n, torque_nm, tactile_n, mic_v, bias_scale]
        properties:
          pose_mm: {$ref: "#/$defs/nonneg"}
          pose_deg: {$ref: "#/$defs/nonneg"}
          force_n: {$ref: "#/$defs/nonneg"}
          torque_nm: {$ref: "#/$defs/nonneg"}
          tactile_n: {$ref: "#/$defs/nonneg"}
          mic_v: {$ref: "#/$defs/nonneg"}
          bias_scale: {$ref: "#/$defs/nonneg"}
      mic:
        type: object
        additionalProperties: false
        required: [decay_mm, impact_gain, friction_gain]
        properties:
          decay_mm: {$ref: "#/$defs/positive"}
          impact_gain: {$ref: "#/$defs/nonneg"}
          friction_gain: {$ref: "#/$defs/nonneg"}
  labelling:
    type: object
    additionalProperties: false
    required: [hsv_lower, hsv_upper, min_area_px]
    properties:
      hsv_lower: {$ref: "#/$defs/hsv"}
      hsv_upper: {$ref: "#/$defs/hsv"}
      min_area_px: {$ref: "#/$defs/count"}
  windows:
    type: object
    additionalProperties: false
    required: [length, stride]
    properties:
      length: {type: integer, minimum: 2}
      stride: {type: integer, minimum: 1}
  normalise:
    type: object
    additionalProperties: false
    required: [low, high]
    properties:
      low: {type: number}
      high: {type: number}
  informativeness:
    type: object
    additionalProperties: false
    required: [seed, n_estimators]
    properties:
      seed: {type: integer, minimum: 0}
      n_estimators: {$ref: "#/$defs/count"}
  learning:
    type: object
    additionalProperties: false
    required: [seeds, ablation_seeds, strategies, threads, phase1, phase2, references]
    properties:
      seeds: {$ref: "#/$defs/seeds"}
      ablation_seeds: {$ref: "#/$defs/seeds"}
      strategies: {$ref: "#/$defs/strategies"}
      threads: {$ref: "#/$defs/count"}
      phase1:
        type: object
        additionalProperties: false
        required: [alpha, beta, latent_dim, epochs, patience, batch_size, lr, val_fraction]
        properties:
          alpha: {$ref: "#/$defs/nonneg"}
          beta: {$ref: "#/$defs/nonneg"}
          latent_dim: {$ref: "#/$defs/count"}
          epochs: {$ref: "#/$defs/epochs"}
          patience: {$ref: "#/$defs/patience"}
          batch_size: {$ref: "#/$defs/count"}
          lr: {$ref: "#/$defs/positive"}
          val_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
      phase2:
        type: object
        additionalProperties: false
        required: [hidden, encoder_hidden, epochs, min_epochs, patience, batch_size, lr, loss_balance, val_sequences_per_object, distill_weight, curve_every, shape_loss, channels]
        properties:
          shape_loss: {enum: [regression, class]}
          loss_balance: {$ref: "#/$defs/loss_balance"}
          min_epochs: {type: integer, minimum: 0}
          channels: {$ref: "#/$defs/channels"}
          hidden: {$ref: "#/$defs/count"}
          encoder_hidden: {$ref: "#/$defs/count"}
          epochs: {$ref: "#/$defs/epochs"}
          patience: {$ref: "#/$defs/patience"}
          batch_size: {$ref: "#/$defs/count"}
          lr: {$ref: "#/$defs/positive"}
          val_sequences_per_object: {$ref: "#/$defs/count"}
          distill_weight: {$ref: "#/$defs/nonneg"}
          curve_every: {$ref: "#/$defs/count"}
      references:
        type: object
        additionalProperties: false
        required: [gru, trees]
        properties:
          gru:
            type: object
            additionalProperties: false
            required:
              [units, patch_steps, step_encoder, summary_readout, dropout, epochs, min_epochs, patience, batch_size, lr, loss_balance]
            properties:
              units: {$ref: "#/$defs/count"}
              patch_steps: {$ref: "#/$defs/count"}
              step_encoder:
                description: hidden width of a per-step encoder in front of the GRU; null for none
                oneOf: [{$ref: "#/$defs/count"}, {type: "null"}]
              summary_readout:
                description: the readout also reads each channel's mean, std, max and min over the window
                type: boolean
              dropout:
                description: fraction of the values fed to the GRU and to the readout zeroed while training
                type: number
                minimum: 0
                exclusiveMaximum: 1
              epochs: {$ref: "#/$defs/epochs"}
              min_epochs: {type: integer, minimum: 0}
              loss_balance: {$ref: "#/$defs/loss_balance"}
              patience: {$ref: "#/$defs/patience"}
              batch_size: {$ref: "#/$defs/count"}
              lr: {$ref: "#/$defs/positive"}
          trees:
            type: object
            additionalProperties: false
            required: [n_estimators]
            properties:
              n_estimators: {$ref: "#/$defs/count"}
  claims:                        # how the claims are decided (xmodal.evaluate.claims.ClaimRules, docs/methods.md)
    type: object
    additionalProperties: false
    required: [alpha, comparisons, equivalence_margins, bootstrap]
    properties:
      alpha: {type: number, exclusiveMinimum: 0, maximum: 0.5}
      comparisons:               # [transfer run, the same model from scratch]; each pair is its own family
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: array
          minItems: 2
          maxItems: 2
          items: {$ref: "#/$defs/strategy"}
      equivalence_margins:       # a paired difference inside ± margin counts as none (TOST); null: no test
        type: object
        additionalProperties: false
        required: [position_error_mm, orientation_error_deg, shape_accuracy, first_epoch_test_error]
        properties:
          position_error_mm: {type: [number, "null"], exclusiveMinimum: 0}
          orientation_error_deg: {type: [number, "null"], exclusiveMinimum: 0}
          shape_accuracy: {type: [number, "null"], exclusiveMinimum: 0, maximum: 1}
          first_epoch_test_error: {type: [number, "null"], exclusiveMinimum: 0}
      bootstrap:                 # over seeds and test sequences (within each object)
        type: object
        additionalProperties: false
        required: [resamples, seed]
        properties:
          resamples: {type: integer, minimum: 100}
          seed: {type: integer, minimum: 0}
  experiments:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      description: overrides of the learning and window settings for one experiment
      properties:
        alpha: {$ref: "#/$defs/nonneg"}
        beta: {$ref: "#/$defs/nonneg"}
        latent_dim: {$ref: "#/$defs/count"}
        hidden: {$ref: "#/$defs/count"}
        window_length: {type: integer, minimum: 2}
        stride: {type: integer, minimum: 1}
        strategies: {$ref: "#/$defs/strategies"}
        seeds: {$ref: "#/$defs/seeds"}
        phase1_epochs: {$ref: "#/$defs/epochs"}
        phase2_epochs: {$ref: "#/$defs/epochs"}
        shape_loss: {enum: [regression, class]}
        loss_balance: {$ref: "#/$defs/loss_balance"}
        train_sequences: {type: integer, minimum: 2}
        channels: {$ref: "#/$defs/channels"}
  data_efficiency:
    type: object
    additionalProperties: false
    required: [sizes, strategies, seeds]
    properties:
      sizes:
        type: array
        items: {type: integer, minimum: 2}   # one sequence per object is held out for validation
        minItems: 1
        uniqueItems: true
      strategies: {$ref: "#/$defs/strategies"}
      seeds: {$ref: "#/$defs/seeds"}
  robustness:                    # further twins, each simulated with its own seed (rule robustness)
    type: [object, "null"]
    additionalProperties: false
    required: [dataset_seeds, seeds, strategies]
    properties:
      dataset_seeds: {$ref: "#/$defs/seeds"}
      seeds: {$ref: "#/$defs/seeds"}
      strategies: {$ref: "#/$defs/strategies"}
  reproduce: {type: string}
  paper_dir: {type: string}
  ablations:                     # an empty list leaves the axis out of this configuration
    type: object
    additionalProperties:
      type: array
      items: {type: string}
    propertyNames: {enum: [alpha, beta, window, strategy, shape_loss, modality]}
  include_data_efficiency_in_paper: {type: boolean}   # paper/ shows the data-efficiency axis
  include_robustness_in_paper: {type: boolean}   # paper/ shows the robustness target's claims
  include_ablations_in_paper:    # true: every axis; or a list of the axes paper/ shows
    oneOf:
      - {type: boolean}
      - {type: array, items: {enum: [alpha, beta, window, strategy, shape_loss, modality]}, uniqueItems: true}
