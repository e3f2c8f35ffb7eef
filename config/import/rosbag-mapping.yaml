# How one rig's ROS 1 / ROS 2 bags map onto xmodal's channels (see docs/import.md).
# Use with: xmodal import-rosbag --mapping config/import/rosbag-mapping.yaml --recordings R.yaml --out data/raw/<dataset>
# Every key is checked: an unknown key, or a channel that is fed twice, stops the import. A sensor the rig
# lacks is left out: its channels are absent from the dataset (never fed with zeros), and the models read
# the channels there are. Channels beyond the 30 are declared under own_channels.

rate_hz: 50              # the signals are interpolated onto a uniform grid at this rate
frame_rate_hz: 10        # camera frames are kept about this far apart (a faster camera is thinned)
max_gap_s: 0.1           # optional (default 0.1): a signal topic silent for longer is an error, not interpolated
pause_s: 1.0             # optional (default 1.0): a longer silence separates two trials of one log (trial: k)

# The camera and the box, exactly as in dataset.yaml (docs/raw-format.md): a pinhole camera above the
# centre of the inner floor, looking straight down; image columns grow with box +x, rows with box -y.
# The frames must have this size (rectify or crop them beforehand otherwise).
camera: {model: pinhole, width_px: 96, height_px: 96, fovy_deg: 30, height_mm: 250}
box: {inner_mm: [87.4, 107.4, 57.4]}

# own_channels:           # optional: channels beyond the 30, each {unit, group}; feed them like any other
#   gripper_width: {unit: mm, group: gripper}
# message_definitions:    # optional: custom types a bag does not define, as .msg text or a .msg file path
#   my_pkg/msg/Skin: my_pkg/Skin.msg
# typestore: ros2_humble  # optional: message definitions for ROS 2 bags that carry none (recorded before Iron)

# Signal topics. For each: the message type the bag must carry (ROS 1 spelling pkg/Type is accepted),
# and what feeds which channel:
#   fields:     channel: field.path            or  channel: {field: field.path, scale: s, offset: o}
#               a path part may pick one element: data[3], position[elbow_joint] (JointState, by name),
#               transforms[world>tool0] (TFMessage, by parent > child frame)
#               value = raw * scale + offset (scale defaults to 1, offset to 0)
#   quaternion: {field: path to a geometry_msgs Quaternion, channels: [yaw, pitch, roll]}
#               converted to intrinsic ZYX angles in degrees, unwrapped so they stay continuous;
#               optional centre_deg: [yaw, pitch, roll]: every recording is shifted by whole turns
#               so its median lies within ±180° of it (default 0, 0, 0)
#   array:      {field: data, channels: [...], scale: s, offset: o}   element i feeds channel i
#   stamp:      auto (default: header.stamp when the message has a header, else the bag's receive
#               time), header, receive, or {field: path}: a time field of the message (Time or seconds)
topics:
  /ft_sensor/wrench:                      # hand load already tared
    type: geometry_msgs/msg/WrenchStamped
    fields:
      ft_fx: wrench.force.x               # N
      ft_fy: wrench.force.y
      ft_fz: wrench.force.z
      ft_tx: wrench.torque.x              # N m
      ft_ty: wrench.torque.y
      ft_tz: wrench.torque.z
  /ee_pose:                               # end effector in the box frame
    type: geometry_msgs/msg/PoseStamped
    fields:
      ee_x: {field: pose.position.x, scale: 1000}   # m -> mm
      ee_y: {field: pose.position.y, scale: 1000}
      ee_z: {field: pose.position.z, scale: 1000}
    quaternion:
      field: pose.orientation
      channels: [ee_yaw, ee_pitch, ee_roll]
      centre_deg: [0, 0, 180]             # this hand points down: roll lives around 180°
  /tactile/forces:                        # 16 units: sensors 1-2 on the +x finger, 3-4 on the -x finger
    type: std_msgs/msg/Float32MultiArray
    array:
      field: data
      channels: [tactile_s1_u1, tactile_s1_u2, tactile_s1_u3, tactile_s1_u4,
                 tactile_s2_u1, tactile_s2_u2, tactile_s2_u3, tactile_s2_u4,
                 tactile_s3_u1, tactile_s3_u2, tactile_s3_u3, tactile_s3_u4,
                 tactile_s4_u1, tactile_s4_u2, tactile_s4_u3, tactile_s4_u4]
  /mic/rms:                               # RMS per 20 ms frame, V: +x finger, then -x finger
    type: std_msgs/msg/Float32MultiArray
    array:
      field: data
      channels: [mic_1, mic_2]

# The top-down camera: sensor_msgs/msg/Image (rgb8, bgr8, rgba8, bgra8, mono8) or sensor_msgs/msg/CompressedImage.
image:
  topic: /camera/top/image_raw
  type: sensor_msgs/msg/Image
