"""MJCF scene of the twin: 6-DoF end effector, two-finger gripper with compliant pads, box, one object.

The box hangs in the grasp on six spring joints whose stiffness is the sum of the tactile units'
normal and shear stiffness over the pad layout (a lumped model of compliant pads that do not slip).
That keeps the grasp stable (no creep, no solver-dependent slip) while the pads still deflect, in
normal and shear, under the loads the object puts on the box: the tactile signals come from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from xmodal.objects import ObjectSpec

MM = 1e-3
ARM_JOINTS = ("ee_x", "ee_y", "ee_z", "ee_yaw", "ee_pitch", "ee_roll")
GRASP_JOINTS = ("grasp_x", "grasp_y", "grasp_z", "grasp_rx", "grasp_ry", "grasp_rz")
HIDDEN_GROUP = 3  # geom group hidden from the camera: the lid and the hand above the box


@dataclass(frozen=True)
class BoxGeometry:
    outer_mm: tuple[float, float, float]  # width (x), length (y), height (z)
    wall_mm: float

    @property
    def inner_mm(self) -> np.ndarray:
        w, l, h = self.outer_mm
        return np.array([w - 2 * self.wall_mm, l - 2 * self.wall_mm, h - 2 * self.wall_mm])


def taxel_layout(pad: dict) -> np.ndarray:
    """Tactile unit positions (n, 3) in the box frame, metres; the pads press on the +-x walls.

    Each finger carries `sensors_per_pad` sensors along y; each sensor is a 2 x 2 cluster of units.
    Row order: pad (+x, then -x), sensor, unit.
    """
    half_w = pad["box_half_width_mm"]
    z0 = pad["grasp_height_mm"]
    pitch = pad["unit_pitch_mm"] / 2
    units = []
    for side in (1.0, -1.0):
        for centre_y in pad["sensor_y_mm"]:
            for dy in (-pitch, pitch):
                for dz in (-pitch, pitch):
                    units.append((side * half_w, centre_y + dy, z0 + dz))
    return np.array(units) * MM


def grasp_stiffness(units: np.ndarray, centre: np.ndarray, k_normal: float, k_shear: float) -> np.ndarray:
    """Diagonal 6-DoF stiffness (x, y, z, rx, ry, rz) of a rigid box on point springs at `units`.

    Normal is x (the pads press on the +-x walls); y and z are shear. Rotational terms are the
    lever-arm sums of the same springs about the grasp centre.
    """
    r = units - centre
    k = np.array([k_normal, k_shear, k_shear])
    trans = k * len(r)
    rx = np.sum(k[1] * r[:, 2] ** 2 + k[2] * r[:, 1] ** 2)
    ry = np.sum(k[0] * r[:, 2] ** 2 + k[2] * r[:, 0] ** 2)
    rz = np.sum(k[0] * r[:, 1] ** 2 + k[1] * r[:, 0] ** 2)
    return np.concatenate([trans, [rx, ry, rz]])


def _geom_xml(obj: ObjectSpec, rolling: float) -> str:
    s = np.array(obj.size_mm) * MM
    mass = obj.mass_g * 1e-3
    common = f'name="object" rgba="0.10 0.22 0.85 1" material="matte" mass="{mass:.6f}" contype="2" conaffinity="1" solref="0.004 1"'
    if obj.geometry == "box":
        return f'<geom type="box" size="{s[0] / 2:.5f} {s[1] / 2:.5f} {s[2] / 2:.5f}" condim="4" friction="{obj.friction} 0.005 0.0001" {common}/>'
    if obj.geometry == "cylinder":  # MuJoCo cylinders run along z: turn the axis onto the body's x
        return (
            f'<geom type="cylinder" size="{s[1] / 2:.5f} {s[0] / 2:.5f}" euler="0 90 0" condim="6" '
            f'friction="{obj.friction} 0.005 {rolling}" {common}/>'
        )
    return f'<geom type="sphere" size="{s[0] / 2:.5f}" condim="6" friction="{obj.friction} 0.005 {rolling}" {common}/>'


def object_rest_height_m(obj: ObjectSpec) -> float:
    return obj.height_mm * MM / 2


def build_scene_xml(obj: ObjectSpec, sim: dict) -> str:
    """MJCF for one object in the box. `sim` is the `simulation` section of the config."""
    box = BoxGeometry(tuple(sim["box"]["outer_mm"]), sim["box"]["wall_mm"])
    w, l, h = np.array(box.outer_mm) * MM / 2  # half extents
    t = box.wall_mm * MM
    iw, il, ih = box.inner_mm * MM / 2
    pad = sim["pads"]
    centre = np.array([0.0, 0.0, pad["grasp_height_mm"] * MM])
    units = taxel_layout({**pad, "box_half_width_mm": box.outer_mm[0] / 2})
    stiff = grasp_stiffness(units, centre, pad["k_normal_n_per_m"], pad["k_shear_n_per_m"])
    damp = 2 * pad["damping_ratio"] * np.sqrt(stiff * np.array([0.3, 0.3, 0.3, 4e-4, 4e-4, 4e-4]))
    cam = sim["camera"]
    # MuJoCo takes the larger friction of two geoms in contact: low on the box, so the object's own value rules
    wall = 'material="wood" solref="0.004 1" friction="0.01 0.001 0.00001" contype="1" conaffinity="2"'
    arm = sim["arm"]
    home = np.array(arm["home_m"])
    joints_xml = []
    for name, axis, kind in zip(ARM_JOINTS, ["1 0 0", "0 1 0", "0 0 1", "0 0 1", "0 1 0", "1 0 0"], ["slide"] * 3 + ["hinge"] * 3):
        joints_xml.append(f'<joint name="{name}" type="{kind}" axis="{axis}" armature="{arm["armature"]}" damping="0"/>')
    grasp_xml = []
    for i, (name, axis) in enumerate(zip(GRASP_JOINTS, ["1 0 0", "0 1 0", "0 0 1"] * 2)):
        kind = "slide" if i < 3 else "hinge"
        grasp_xml.append(
            f'<joint name="{name}" type="{kind}" axis="{axis}" pos="0 0 {centre[2]:.5f}" '
            f'stiffness="{stiff[i]:.4f}" damping="{damp[i]:.5f}"/>'
        )
    actuators = []
    for name, kind in zip(ARM_JOINTS, ["slide"] * 3 + ["hinge"] * 3):
        kp = arm["kp_slide"] if kind == "slide" else arm["kp_hinge"]
        kv = 2 * np.sqrt(kp * arm["armature"])
        actuators.append(f'<position name="act_{name}" joint="{name}" kp="{kp}" kv="{kv:.3f}"/>')
    finger_x = w + 0.006
    mic_x = finger_x + 0.006
    return f"""
<mujoco model="xmodal_twin_{obj.id}">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="{sim["physics_timestep_s"]}" solver="Newton" iterations="50" cone="elliptic" impratio="1"
          integrator="implicitfast"/>
  <visual><global offwidth="{cam["width_px"]}" offheight="{cam["height_px"]}"/>
    <quality shadowsize="0"/><headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0 0 0"/></visual>
  <asset>
    <material name="wood" rgba="0.78 0.62 0.44 1" specular="0" shininess="0" reflectance="0"/>
    <material name="matte" specular="0" shininess="0" reflectance="0"/>
    <material name="metal" rgba="0.35 0.35 0.38 1" specular="0.2"/>
  </asset>
  <worldbody>
    <body name="base" pos="{home[0]} {home[1]} {home[2]}">
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
      {joints_xml[0]}
      <body name="link_y"><inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>{joints_xml[1]}
      <body name="link_z"><inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>{joints_xml[2]}
      <body name="link_yaw"><inertial pos="0 0 0" mass="0.5" diaginertia="0.005 0.005 0.005"/>{joints_xml[3]}
      <body name="link_pitch"><inertial pos="0 0 0" mass="0.5" diaginertia="0.005 0.005 0.005"/>{joints_xml[4]}
      <body name="hand" pos="0 0 0">
        {joints_xml[5]}
        <site name="ee" pos="0 0 0"/>
        <site name="wrist_ft" pos="0 0 0.09"/>
        <geom name="palm" group="{HIDDEN_GROUP}" type="box" size="0.07 0.02 0.01" pos="0 0 0.075" material="metal" mass="{arm["hand_mass_kg"] * 0.6:.4f}" contype="0" conaffinity="0"/>
        <geom name="finger_pos" group="{HIDDEN_GROUP}" type="box" size="0.004 0.025 0.04" pos="{finger_x:.4f} 0 0.03" material="metal" mass="{arm["hand_mass_kg"] * 0.2:.4f}" contype="0" conaffinity="0"/>
        <geom name="finger_neg" group="{HIDDEN_GROUP}" type="box" size="0.004 0.025 0.04" pos="{-finger_x:.4f} 0 0.03" material="metal" mass="{arm["hand_mass_kg"] * 0.2:.4f}" contype="0" conaffinity="0"/>
        <site name="mic_pos" pos="{mic_x:.4f} 0 0"/>
        <site name="mic_neg" pos="{-mic_x:.4f} 0 0"/>
        <body name="box" pos="0 0 {-centre[2]:.5f}">
          {"".join(grasp_xml)}
          <inertial pos="0 0 {ih:.4f}" mass="{sim["box"]["mass_kg"]}" diaginertia="{sim["box"]["mass_kg"] * (4 * il**2 + 4 * ih**2) / 12:.6f} {sim["box"]["mass_kg"] * (4 * iw**2 + 4 * ih**2) / 12:.6f} {sim["box"]["mass_kg"] * (4 * iw**2 + 4 * il**2) / 12:.6f}"/>
          <geom name="floor" type="box" size="{w:.5f} {l:.5f} {t / 2:.5f}" pos="0 0 {-t / 2:.5f}" {wall} mass="0"/>
          <geom name="wall_xp" type="box" size="{t / 2:.5f} {l:.5f} {ih:.5f}" pos="{iw + t / 2:.5f} 0 {ih:.5f}" {wall} mass="0"/>
          <geom name="wall_xn" type="box" size="{t / 2:.5f} {l:.5f} {ih:.5f}" pos="{-iw - t / 2:.5f} 0 {ih:.5f}" {wall} mass="0"/>
          <geom name="wall_yp" type="box" size="{iw:.5f} {t / 2:.5f} {ih:.5f}" pos="0 {il + t / 2:.5f} {ih:.5f}" {wall} mass="0"/>
          <geom name="wall_yn" type="box" size="{iw:.5f} {t / 2:.5f} {ih:.5f}" pos="0 {-il - t / 2:.5f} {ih:.5f}" {wall} mass="0"/>
          <geom name="lid" type="box" size="{w:.5f} {l:.5f} {t / 2:.5f}" pos="0 0 {2 * ih + t / 2:.5f}" {wall} mass="0" group="{HIDDEN_GROUP}"/>
          <camera name="top" pos="0 0 {cam["height_mm"] * MM:.4f}" fovy="{cam["fovy_deg"]}"/>
          <light name="box_light" pos="0 0 {cam["height_mm"] * MM:.4f}" dir="0 0 -1" directional="true" castshadow="false" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
        </body>
      </body></body></body></body></body>
    </body>
    <body name="object" pos="0 0 {home[2] + object_rest_height_m(obj):.5f}">
      <freejoint name="object_free"/>
      {_geom_xml(obj, sim["rolling_friction"])}
    </body>
  </worldbody>
  <actuator>{"".join(actuators)}</actuator>
  <sensor>
    <force name="ft_force" site="wrist_ft"/>
    <torque name="ft_torque" site="wrist_ft"/>
    <contact name="object_box" geom1="object" body2="box" data="found force pos" reduce="netforce" num="1"/>
  </sensor>
</mujoco>
"""
