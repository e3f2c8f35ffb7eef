"""MJCF scene of the twin: 6-DoF end effector, two-finger gripper with compliant pads, box, one object.

The scene is data: its MJCF is the template scene.xml next to this module, which `build_scene_xml`
fills with values computed from the config (str.format, the number formats live in the template).
The few repeated elements (grasp springs, actuators) and the object's geometry are rendered here
from the small element templates below.

The box hangs in the grasp on six spring joints whose stiffness is the sum of the tactile units'
normal and shear stiffness over the pad layout (a lumped model of compliant pads that do not slip).
That keeps the grasp stable (no creep, no solver-dependent slip) while the pads still deflect, in
normal and shear, under the loads the object puts on the box: the tactile signals come from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

from xmodal.raw.objects import ObjectSpec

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


ARM_KINDS = ("slide",) * 3 + ("hinge",) * 3  # scene.xml spells out each arm joint in its body
GRASP_AXES = ("1 0 0", "0 1 0", "0 0 1") * 2
GRASP_KINDS = ("slide",) * 3 + ("hinge",) * 3

# Element templates of the repeated and object-dependent parts, formatted like scene.xml: one tuple per
# element, one entry per line of attributes (continuation lines are indented under the first attribute).
_GRASP_JOINT = (
    '<joint name="{name}" type="{kind}" axis="{axis}" pos="0 0 {z:.5f}"',
    'stiffness="{stiffness:.4f}" damping="{damping:.5f}"/>',
)
_ACTUATOR = ('<position name="act_{joint}" joint="{joint}" kp="{kp}" kv="{kv:.3f}"/>',)
_OBJECT_GEOM = {
    "box": ('<geom type="box" size="{sx:.5f} {sy:.5f} {sz:.5f}" condim="4" friction="{friction} 0.005 0.0001"',),
    # MuJoCo cylinders run along z: turn the axis onto the body's x
    "cylinder": (
        '<geom type="cylinder" size="{sy:.5f} {sx:.5f}" euler="0 90 0" condim="6"',
        'friction="{friction} 0.005 {rolling}"',
    ),
    "sphere": ('<geom type="sphere" size="{sx:.5f}" condim="6" friction="{friction} 0.005 {rolling}"',),
}
_OBJECT_COMMON = (
    'name="object" rgba="0.10 0.22 0.85 1" material="matte" mass="{mass:.6f}"',
    'contype="2" conaffinity="1" solref="0.004 1"/>',
)


@cache
def scene_template() -> str:
    """The MJCF template, scene.xml, installed next to this module."""
    return resources.files(__package__).joinpath("scene.xml").read_text(encoding="utf-8")


def _element(template: tuple[str, ...], indent: int, **values) -> str:
    """One element from its template lines, indented by `indent` spaces."""
    first, *rest = (line.format(**values) for line in template)
    hang = "\n" + " " * (indent + first.index(" ") + 1)
    return " " * indent + hang.join([first, *rest])


def _geom_xml(obj: ObjectSpec, rolling: float, indent: int = 0) -> str:
    half = dict(zip(("sx", "sy", "sz"), np.array(obj.size_mm) * MM / 2))  # as many as the geometry has
    geom = _OBJECT_GEOM[obj.geometry if obj.geometry in ("box", "cylinder") else "sphere"]
    mass = obj.mass_g * 1e-3
    return _element(geom + _OBJECT_COMMON, indent, **half, friction=obj.friction, rolling=rolling, mass=mass)


def object_rest_height_m(obj: ObjectSpec) -> float:
    return obj.height_mm * MM / 2


def build_scene_xml(obj: ObjectSpec, sim: dict) -> str:
    """MJCF for one object in the box. `sim` is the `simulation` section of the config."""
    box = BoxGeometry(tuple(sim["box"]["outer_mm"]), sim["box"]["wall_mm"])
    w, l, h = np.array(box.outer_mm) * MM / 2  # half extents
    t = box.wall_mm * MM
    iw, il, ih = box.inner_mm * MM / 2
    box_mass = sim["box"]["mass_kg"]
    pad = sim["pads"]
    centre = np.array([0.0, 0.0, pad["grasp_height_mm"] * MM])
    units = taxel_layout({**pad, "box_half_width_mm": box.outer_mm[0] / 2})
    stiff = grasp_stiffness(units, centre, pad["k_normal_n_per_m"], pad["k_shear_n_per_m"])
    damp = 2 * pad["damping_ratio"] * np.sqrt(stiff * np.array([0.3, 0.3, 0.3, 4e-4, 4e-4, 4e-4]))
    cam = sim["camera"]
    arm = sim["arm"]
    home = np.array(arm["home_m"])
    grasp_joints = [
        _element(_GRASP_JOINT, 18, name=name, kind=kind, axis=axis, z=centre[2], stiffness=stiff[i], damping=damp[i])
        for i, (name, kind, axis) in enumerate(zip(GRASP_JOINTS, GRASP_KINDS, GRASP_AXES))
    ]
    actuators = []
    for name, kind in zip(ARM_JOINTS, ARM_KINDS):
        kp = arm["kp_slide"] if kind == "slide" else arm["kp_hinge"]
        actuators.append(_element(_ACTUATOR, 4, joint=name, kp=kp, kv=2 * np.sqrt(kp * arm["armature"])))
    finger_x = w + 0.006
    mic_x = finger_x + 0.006
    return scene_template().format(
        object_id=obj.id,
        timestep=sim["physics_timestep_s"],
        camera_width=cam["width_px"],
        camera_height=cam["height_px"],
        camera_z=cam["height_mm"] * MM,
        camera_fovy=cam["fovy_deg"],
        hidden_group=HIDDEN_GROUP,
        home_x=home[0],
        home_y=home[1],
        home_z=home[2],
        armature=arm["armature"],
        palm_mass=arm["hand_mass_kg"] * 0.6,
        finger_mass=arm["hand_mass_kg"] * 0.2,
        finger_x=finger_x,
        finger_neg_x=-finger_x,
        mic_x=mic_x,
        mic_neg_x=-mic_x,
        box_z=-centre[2],
        grasp_joints="\n".join(grasp_joints),
        box_mass=box_mass,
        box_ixx=box_mass * (4 * il**2 + 4 * ih**2) / 12,
        box_iyy=box_mass * (4 * iw**2 + 4 * ih**2) / 12,
        box_izz=box_mass * (4 * iw**2 + 4 * il**2) / 12,
        half_w=w,
        half_l=l,
        half_t=t / 2,
        inner_half_w=iw,
        inner_half_h=ih,
        floor_z=-t / 2,
        wall_xp_x=iw + t / 2,
        wall_xn_x=-iw - t / 2,
        wall_yp_y=il + t / 2,
        wall_yn_y=-il - t / 2,
        lid_z=2 * ih + t / 2,
        object_z=home[2] + object_rest_height_m(obj),
        object_geom=_geom_xml(obj, sim["rolling_friction"], indent=6),
        actuators="\n".join(actuators),
    )
