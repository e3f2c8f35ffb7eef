# How one rig's CSV logs map onto xmodal's 30 channels (see docs/import.md).
# Use with: xmodal import-csv --mapping config/import/csv-mapping.yaml --recordings R.yaml --out data/raw/<dataset>
# One CSV file per recording, one row per sample, a header row with the column names. Rows may come
# at any rate (every channel is interpolated onto a uniform grid at rate_hz), but each row must fill
# every column: sensors logged at different rates need one row per sample of the fastest, filled in.

rate_hz: 50
frame_rate_hz: 10        # camera frames are kept about this far apart
max_gap_s: 0.1           # optional (default 0.1): a longer pause between rows is an error
pause_s: 1.0             # optional (default 1.0): a longer silence separates two trials of one log (trial: k)

# Camera and box, exactly as in dataset.yaml (docs/raw-format.md).
camera: {model: pinhole, width_px: 96, height_px: 96, fovy_deg: 30, height_mm: 250}
box: {inner_mm: [87.4, 107.4, 57.4]}

# The time column and its unit (scale converts it to seconds: 1e-9 for nanoseconds, 1e-3 for ms).
# The recording's frames.csv uses the same column name, unit and clock.
time: {column: t, scale: 1.0}

# channel: column    or    channel: {column: name, scale: s, offset: o}   (value = raw * scale + offset)
columns:
  ee_x: {column: x_m, scale: 1000}       # m -> mm
  ee_y: {column: y_m, scale: 1000}
  ee_z: {column: z_m, scale: 1000}
  ft_fx: fx
  ft_fy: fy
  ft_fz: fz
  ft_tx: tx
  ft_ty: ty
  ft_tz: tz
  tactile_s1_u1: tac_1
  tactile_s1_u2: tac_2
  tactile_s1_u3: tac_3
  tactile_s1_u4: tac_4
  tactile_s2_u1: tac_5
  tactile_s2_u2: tac_6
  tactile_s2_u3: tac_7
  tactile_s2_u4: tac_8
  tactile_s3_u1: tac_9
  tactile_s3_u2: tac_10
  tactile_s3_u3: tac_11
  tactile_s3_u4: tac_12
  tactile_s4_u1: tac_13
  tactile_s4_u2: tac_14
  tactile_s4_u3: tac_15
  tactile_s4_u4: tac_16
  mic_1: mic_1
  mic_2: mic_2

# Optional: orientation logged as a quaternion (x, y, z, w), converted to intrinsic ZYX yaw, pitch,
# roll in degrees. A log with the angles in degrees maps them under `columns` instead.
quaternion:
  columns: [qx, qy, qz, qw]
  channels: [ee_yaw, ee_pitch, ee_roll]
  centre_deg: [0, 0, 180]   # the hand points down: roll lives around 180° (see rosbag-mapping.yaml)
