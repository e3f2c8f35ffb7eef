"""A lab's camera-free inputs made from the bag of a real KUKA LWR arm (tests/fixtures/real_bags):
its measured joint torques and joint angles as 14 channels of the lab's own, the 41 s bag cut into
seven recordings by span, labelled by made-up tables and fixed poses (no object was in a box)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from rosbags.highlevel import AnyReader

from helpers.workflow import REPO

BAG = REPO / "tests/fixtures/real_bags/kuka_lwr_joint_states.bag"
SHA256 = "3faeed9e494e68b57ed4b9516444795387c008d7dc232adb9e309ce2c4a99022"
JOINTS = [f"lwr_arm_{j}_joint" for j in range(7)]
# trained objects: two train recordings each (one is held out for validation) and one test recording
SPLITS = [
    ("train", "prism_wood"),
    ("train", "sphere_small"),
    ("train", "prism_wood"),
    ("train", "sphere_small"),
    ("test", "prism_wood"),
    ("test", "sphere_small"),
    ("untrained", "u_sphere_medium"),
]
SPAN_S = 4.0  # seconds per recording, contiguous from 5 s on (the arm rests before)


def mapping() -> dict:
    torques = [f"tau_{j}" for j in range(7)]
    own = {f"q_{j}": {"unit": "rad", "group": "joint_position"} for j in range(7)}
    own |= {name: {"unit": "N m", "group": "joint_torque"} for name in torques}
    return {
        "rate_hz": 50,
        "frame_rate_hz": 10,
        "box": {"inner_mm": [87.4, 107.4, 57.4]},
        "own_channels": own,
        "topics": {
            "/joint_states": {
                "type": "sensor_msgs/JointState",  # the ROS 1 spelling
                "fields": {f"q_{j}": f"position[{joint}]" for j, joint in enumerate(JOINTS)},
                "array": {"field": "effort", "channels": torques},
            }
        },
    }


def pose_table(start_s: float, theta: bool) -> pd.DataFrame:
    """A made-up object pose over the whole bag, on the header stamps' clock (seconds)."""
    t = np.arange(0.0, 42.0, 0.5)
    table = pd.DataFrame({"time_s": start_s + t, "x_mm": 10 + 5 * np.sin(t), "y_mm": -5 + 3 * np.cos(t)})
    return table.assign(theta_deg=20 + 10 * np.sin(0.3 * t) if theta else np.nan)


def write_inputs(root: Path) -> tuple[Path, Path, float]:
    """mapping.yaml, recordings.yaml and the label tables in `root`; returns both files and the bag's start (s)."""
    with AnyReader([BAG]) as reader:
        start_s = reader.start_time / 1e9
    sequences = []
    for k, (split, obj) in enumerate(SPLITS):
        entry = {"split": split, "object": obj, "path": str(BAG), "span_s": [5 + SPAN_S * k, 5 + SPAN_S * (k + 1)]}
        if k % 2:  # every other recording: a table over time, the rest a fixed pose
            sphere = "sphere" in obj
            entry["labels"] = f"labels_{k}.csv"
            pose_table(start_s, not sphere).to_csv(root / entry["labels"], index=False)
        else:
            entry["pose"] = {"x_mm": 4.0 * k, "y_mm": -3.0, **({} if "sphere" in obj else {"theta_deg": 30.0})}
        sequences.append(entry)
    (root / "mapping.yaml").write_text(yaml.safe_dump(mapping(), sort_keys=False))
    recordings = {"name": "kuka", "objects_file": str(REPO / "config/objects.yaml"), "sequences": sequences}
    (root / "recordings.yaml").write_text(yaml.safe_dump(recordings, sort_keys=False))
    return root / "mapping.yaml", root / "recordings.yaml", start_s
