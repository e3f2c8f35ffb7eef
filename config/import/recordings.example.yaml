# The recordings of one dataset: which bag (or CSV log) holds which object, in which split.
# Relative paths resolve against this file's folder. Input files are only read, never changed.
# Use with: xmodal import-rosbag --mapping config/import/rosbag-mapping.yaml \
#             --recordings config/import/recordings.example.yaml --out data/raw/lab
# (the bags below are placeholders: list your own).

name: lab                          # dataset name, written into dataset.yaml
objects_file: ../objects.yaml      # the object set (ids, shapes, sizes): gives dataset.yaml its objects

# One entry per recording: split (train, test or untrained), object id, and the bag:
# a ROS 1 .bag file, or a ROS 2 bag folder (or its .db3 / .mcap file).
# Untrained objects (set: untrained in the objects file) go into the untrained split, and only there.
# The recording folder is named <split>-<object>-<index> unless the entry gives `name`.
# Optional per entry: trial: k (the k-th stretch of a longer log between pauses longer than pause_s)
# or span_s: [start, end] (one trial of a longer log, seconds from its start);
# labels: table.csv or pose: {x_mm, y_mm, theta_deg} (labels without a camera, docs/import.md).
# For import-csv, `path` is the CSV log; its frames sit in a folder of the same name without
# .csv (logs/run1.csv -> logs/run1/frames.csv), or in the folder given by `frames`.
sequences:
  - {split: train, object: prism_wood, path: bags/prism_wood_1.bag}
  - {split: train, object: prism_wood, path: bags/prism_wood_2.bag}
  - {split: test, object: prism_wood, path: bags/prism_wood_3.bag}
  - {split: train, object: sphere_small, path: bags/sphere_small_1}        # a ROS 2 bag folder
  - {split: train, object: sphere_small, path: bags/sphere_small_2}
  - {split: test, object: sphere_small, path: bags/sphere_small_3, name: test-sphere_small-extra}
  - {split: untrained, object: u_sphere_medium, path: bags/u_sphere_medium_1.bag}

# Still images of the open box with the robot at rest (phase 1), train and test splits only.
# `images` is a glob; each match is checked against the camera block and written as
# snapshots/<split>/<object>/<file name>.png.
snapshots:
  - {split: train, object: prism_wood, images: "stills/train/prism_wood/*.png"}
  - {split: test, object: prism_wood, images: "stills/test/prism_wood/*.png"}
  - {split: train, object: sphere_small, images: "stills/train/sphere_small/*.png"}
  - {split: test, object: sphere_small, images: "stills/test/sphere_small/*.png"}
