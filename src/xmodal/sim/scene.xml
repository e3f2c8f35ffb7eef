<!--
  MJCF of the twin, filled by xmodal.sim.scene.build_scene_xml with str.format: every field in braces
  is a value computed from the config, with its number format given here (as in {{half_w:.5f}}).
  Lengths in metres, masses in kilograms, angles in degrees. Literal braces must be doubled.
-->
<mujoco model="xmodal_twin_{object_id}">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="{timestep}" solver="Newton" iterations="50" cone="elliptic" impratio="1"
          integrator="implicitfast"/>
  <visual>
    <global offwidth="{camera_width}" offheight="{camera_height}"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>
  <asset>
    <material name="wood" rgba="0.78 0.62 0.44 1" specular="0" shininess="0" reflectance="0"/>
    <material name="matte" specular="0" shininess="0" reflectance="0"/>
    <material name="metal" rgba="0.35 0.35 0.38 1" specular="0.2"/>
  </asset>
  <worldbody>
    <!-- The end effector: three slides and three hinges on a chain of bodies, position-controlled below. -->
    <body name="base" pos="{home_x} {home_y} {home_z}">
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
      <joint name="ee_x" type="slide" axis="1 0 0" armature="{armature}" damping="0"/>
      <body name="link_y">
        <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
        <joint name="ee_y" type="slide" axis="0 1 0" armature="{armature}" damping="0"/>
        <body name="link_z">
          <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
          <joint name="ee_z" type="slide" axis="0 0 1" armature="{armature}" damping="0"/>
          <body name="link_yaw">
            <inertial pos="0 0 0" mass="0.5" diaginertia="0.005 0.005 0.005"/>
            <joint name="ee_yaw" type="hinge" axis="0 0 1" armature="{armature}" damping="0"/>
            <body name="link_pitch">
              <inertial pos="0 0 0" mass="0.5" diaginertia="0.005 0.005 0.005"/>
              <joint name="ee_pitch" type="hinge" axis="0 1 0" armature="{armature}" damping="0"/>
              <body name="hand" pos="0 0 0">
                <joint name="ee_roll" type="hinge" axis="1 0 0" armature="{armature}" damping="0"/>
                <site name="ee" pos="0 0 0"/>
                <site name="wrist_ft" pos="0 0 0.09"/>
                <geom name="palm" group="{hidden_group}" type="box" size="0.07 0.02 0.01" pos="0 0 0.075"
                      material="metal" mass="{palm_mass:.4f}" contype="0" conaffinity="0"/>
                <geom name="finger_pos" group="{hidden_group}" type="box" size="0.004 0.025 0.04"
                      pos="{finger_x:.4f} 0 0.03"
                      material="metal" mass="{finger_mass:.4f}" contype="0" conaffinity="0"/>
                <geom name="finger_neg" group="{hidden_group}" type="box" size="0.004 0.025 0.04"
                      pos="{finger_neg_x:.4f} 0 0.03"
                      material="metal" mass="{finger_mass:.4f}" contype="0" conaffinity="0"/>
                <site name="mic_pos" pos="{mic_x:.4f} 0 0"/>
                <site name="mic_neg" pos="{mic_neg_x:.4f} 0 0"/>
                <!--
                  The box hangs in the grasp on six spring joints about the grasp centre: the lumped
                  tactile pads. Frame origin on the inner floor.
                -->
                <body name="box" pos="0 0 {box_z:.5f}">
{grasp_joints}
                  <inertial pos="0 0 {inner_half_h:.4f}" mass="{box_mass}"
                            diaginertia="{box_ixx:.6f} {box_iyy:.6f} {box_izz:.6f}"/>
                  <!--
                    MuJoCo takes the larger friction of two geoms in contact: low on the box,
                    so the object's own value rules.
                  -->
                  <geom name="floor" type="box" size="{half_w:.5f} {half_l:.5f} {half_t:.5f}"
                        pos="0 0 {floor_z:.5f}" mass="0"
                        material="wood" solref="0.004 1" friction="0.01 0.001 0.00001" contype="1" conaffinity="2"/>
                  <geom name="wall_xp" type="box" size="{half_t:.5f} {half_l:.5f} {inner_half_h:.5f}"
                        pos="{wall_xp_x:.5f} 0 {inner_half_h:.5f}" mass="0"
                        material="wood" solref="0.004 1" friction="0.01 0.001 0.00001" contype="1" conaffinity="2"/>
                  <geom name="wall_xn" type="box" size="{half_t:.5f} {half_l:.5f} {inner_half_h:.5f}"
                        pos="{wall_xn_x:.5f} 0 {inner_half_h:.5f}" mass="0"
                        material="wood" solref="0.004 1" friction="0.01 0.001 0.00001" contype="1" conaffinity="2"/>
                  <geom name="wall_yp" type="box" size="{inner_half_w:.5f} {half_t:.5f} {inner_half_h:.5f}"
                        pos="0 {wall_yp_y:.5f} {inner_half_h:.5f}" mass="0"
                        material="wood" solref="0.004 1" friction="0.01 0.001 0.00001" contype="1" conaffinity="2"/>
                  <geom name="wall_yn" type="box" size="{inner_half_w:.5f} {half_t:.5f} {inner_half_h:.5f}"
                        pos="0 {wall_yn_y:.5f} {inner_half_h:.5f}" mass="0"
                        material="wood" solref="0.004 1" friction="0.01 0.001 0.00001" contype="1" conaffinity="2"/>
                  <geom name="lid" type="box" size="{half_w:.5f} {half_l:.5f} {half_t:.5f}"
                        pos="0 0 {lid_z:.5f}" mass="0" group="{hidden_group}"
                        material="wood" solref="0.004 1" friction="0.01 0.001 0.00001" contype="1" conaffinity="2"/>
                  <camera name="top" pos="0 0 {camera_z:.4f}" fovy="{camera_fovy}"/>
                  <light name="box_light" pos="0 0 {camera_z:.4f}" dir="0 0 -1" directional="true"
                         castshadow="false" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <!-- The object, free in the box, resting on the floor at home. -->
    <body name="object" pos="0 0 {object_z:.5f}">
      <freejoint name="object_free"/>
{object_geom}
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
  <sensor>
    <force name="ft_force" site="wrist_ft"/>
    <torque name="ft_torque" site="wrist_ft"/>
    <contact name="object_box" geom1="object" body2="box" data="found force pos" reduce="netforce" num="1"/>
  </sensor>
</mujoco>
