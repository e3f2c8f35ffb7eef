"""The 30 sensorimotor channels the paper's robot records: name, unit and group, in their fixed order.

A recorded dataset may hold any subset of them and further named channels of its own (dataset.yaml
lists them; raw.metadata checks them); the twin records all 30.
"""

from __future__ import annotations

POSE = [("ee_x", "mm"), ("ee_y", "mm"), ("ee_z", "mm"), ("ee_yaw", "deg"), ("ee_pitch", "deg"), ("ee_roll", "deg")]
FORCE_TORQUE = [("ft_fx", "N"), ("ft_fy", "N"), ("ft_fz", "N"), ("ft_tx", "N m"), ("ft_ty", "N m"), ("ft_tz", "N m")]
TACTILE = [(f"tactile_s{s}_u{u}", "N") for s in range(1, 5) for u in range(1, 5)]
MIC = [("mic_1", "V"), ("mic_2", "V")]

GROUPS = {"pose": POSE, "force_torque": FORCE_TORQUE, "tactile": TACTILE, "mic": MIC}
CHANNELS = [{"name": name, "unit": unit, "group": group} for group, members in GROUPS.items() for name, unit in members]
CHANNEL_NAMES = [c["name"] for c in CHANNELS]
KNOWN = {c["name"]: c for c in CHANNELS}
TIME_COLUMN = "time_s"
