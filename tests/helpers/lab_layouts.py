"""Seven layouts of real lab logs and one the workflow refuses (issues 'Real logs from other labs,
second pass' and 'third pass'), each written with rosbags (or as text) the way its lab's recorder
writes it, with the mapping a lab writes from docs/import.md alone. Used by tests/importers/test_layouts.py,
tests/datasets/test_learnability.py and benchmarks/lab_layouts.py.

- vio_pose: a ROS 1 TransformStamped pose log whose header stamps run a year before the bag's clock;
  spans read off `xmodal inspect`.
- unnamed_joints: a ROS 1 dVRK-like JointState without joint names, its first header stamp 0.1 ms
  before the bag's first message: joints by index, the first message kept.
- abb_field_time: a ROS 1 custom Cartesian type (defined in the bag) with its time in a message field
  and its quaternion as four scalars, w first.
- int32_trials: ROS 2 (sqlite) Int32 force and position topics at 10 Hz, four trials whose sources
  restart microseconds apart; the force in ADC counts.
- vicon_custom: a ROS 2 Vicon-like custom type the bag holds no definition of (message_definitions).
- ati_text: a headerless ATI F/T + quaternion text log (.txt) through import-csv.
- ft_yaw_wrap: a CSV force/torque logger whose hand's yaw crosses ±180°, mapped without centre_deg.
- two_fixed_poses (DEGENERATE_LAYOUTS): one object in two fixed-pose training recordings: nothing to learn.
"""

from __future__ import annotations

import numpy as np
import yaml
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import Writer as Ros2Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from scipy.spatial.transform import Rotation

from helpers.workflow import REPO

OBJECTS_FILE = REPO / "config/objects.yaml"
LABELLING = yaml.safe_load((REPO / "config/config.yaml").read_text())["labelling"]
T0_NS = 1_700_000_000 * 10**9  # the bag's clock: seconds since 1970, as real bags have
YEAR_NS = 365 * 86_400 * 10**9
# no camera: the object was held in place, in another pose for each recording
POSES = [
    {"x_mm": 5.0, "y_mm": -3.0, "theta_deg": 30.0},
    {"x_mm": -12.0, "y_mm": 8.0, "theta_deg": 75.0},
    {"x_mm": 10.0, "y_mm": 4.0, "theta_deg": 120.0},
    {"x_mm": -6.0, "y_mm": -9.0, "theta_deg": 160.0},
]
RIG = {"rate_hz": 50, "box": {"inner_mm": [87.4, 107.4, 57.4]}}
VICON_MSG = (
    "string subject_name\nstring segment_name\nfloat32 x_trans\nfloat32 y_trans\nfloat32 z_trans\n"
    "float32 x_rot\nfloat32 y_rot\nfloat32 z_rot\nfloat32 w\nint32 frame_number\n"
)
ABB_MSG = "float64 timestamp\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 q0\nfloat64 q1\nfloat64 q2\nfloat64 q3\n"


def ns(t: float) -> int:
    return T0_NS + round(t * 1e9)


def quat(yaw_deg: float) -> np.ndarray:
    """x, y, z, w of a hand pointing down (roll 180°) turned by yaw."""
    return Rotation.from_euler("ZYX", [yaw_deg, 5.0, 180.0], degrees=True).as_quat()


def store(ros1: bool, custom: dict[str, str] | None = None):
    types = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    for name, text in (custom or {}).items():
        types.register(get_types_from_msg(text, name))
    return types


def write_bag(path, ros1: bool, types, topics: dict) -> None:
    """topics: {topic: (msgtype, [(receive ns, message)])}."""
    writer = Ros1Writer(path) if ros1 else Ros2Writer(path, version=9)
    serialize = types.serialize_ros1 if ros1 else types.serialize_cdr
    with writer:
        for topic, (msgtype, items) in topics.items():
            connection = writer.add_connection(topic, msgtype, typestore=types)
            for receive_ns, msg in items:
                writer.write(connection, receive_ns, serialize(msg, msgtype))


def header(types, stamp_ns: int, ros1: bool):
    stamp = types.types["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
    return types.types["std_msgs/msg/Header"](stamp=stamp, frame_id="world", **({"seq": 0} if ros1 else {}))


# --- the six layouts: each writes its log and returns (log, mapping, entries, checks, first_s) ----------
# checks: {channel: f(t)}, t in seconds on the log's data clock from its first sample; first_s: where the
# first recording starts on that clock


def vio_pose(root):
    types, times = store(True), np.arange(0.0, 10.0, 1 / 30)
    msgs = []
    for t in times:
        q = quat(5.0 * t)
        transform = types.types["geometry_msgs/msg/Transform"](
            translation=types.types["geometry_msgs/msg/Vector3"](x=0.1 + 0.01 * t, y=0.2, z=0.3 - 0.002 * t),
            rotation=types.types["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
        )
        msg = types.types["geometry_msgs/msg/TransformStamped"](
            header=header(types, ns(t) - YEAR_NS, True), child_frame_id="imu", transform=transform
        )
        msgs.append((ns(t) + 2_000_000, msg))  # received 2 ms after the estimator's (other) clock ticks
    log = root / "vio.bag"
    write_bag(log, True, types, {"/vio/pose": ("geometry_msgs/msg/TransformStamped", msgs)})
    mapping = {
        **RIG,
        "topics": {
            "/vio/pose": {
                "type": "geometry_msgs/TransformStamped",
                "fields": {
                    "ee_x": {"field": "transform.translation.x", "scale": 1000},
                    "ee_z": {"field": "transform.translation.z", "scale": 1000},
                },
                "quaternion": {
                    "field": "transform.rotation",
                    "channels": ["ee_yaw", "ee_pitch", "ee_roll"],
                    "centre_deg": [0, 0, 180],
                },
            }
        },
    }
    entries = [{"span_s": [a, a + 2.2]} for a in (0.5, 2.8, 5.1, 7.4)]  # read off `xmodal inspect`
    return log, mapping, entries, {"ee_x": lambda t: 100 + 10 * t, "ee_yaw": lambda t: 5.0 * t}, 0.5


def unnamed_joints(root):
    types, times = store(True), np.arange(0.0, 10.0, 0.01)
    empty = np.array([], dtype=np.float64)
    msgs = [
        (
            ns(t) + 100_000 * (k == 0),  # the first message arrives 0.1 ms after its stamp, and opens the bag
            types.types["sensor_msgs/msg/JointState"](
                header=header(types, ns(t), True),
                name=[],
                position=np.array([0.5 + 0.1 * t, -0.2 * t, 0.05 * t]),
                velocity=empty,
                effort=np.array([1.0 + t, 0.0, 0.0]),
            ),
        )
        for k, t in enumerate(times)
    ]
    log = root / "dvrk.bag"
    write_bag(log, True, types, {"/PSM1/measured_js": ("sensor_msgs/msg/JointState", msgs)})
    joint = {"unit": "rad", "group": "joint_position"}
    mapping = {
        **RIG,
        "own_channels": {"q_0": joint, "q_1": joint, "tau_0": {"unit": "N m", "group": "joint_effort"}},
        "topics": {
            "/PSM1/measured_js": {
                "type": "sensor_msgs/JointState",
                "fields": {"q_0": "position[0]", "q_1": "position[1]", "tau_0": "effort[0]"},
            }
        },
    }
    entries = [{"span_s": [a, a + 2.4]} for a in (0.0, 2.5, 5.0, 7.5)]
    return log, mapping, entries, {"q_0": lambda t: 0.5 + 0.1 * t, "tau_0": lambda t: 1.0 + t}, 0.0


def abb_field_time(root):
    types = store(True, {"abb_msgs/msg/CartesianLog": ABB_MSG})
    rng = np.random.default_rng(0)
    msgs = []
    for t in np.arange(0.0, 10.0, 0.004):  # 250 Hz, received with up to 3 ms of jitter (never reordered)
        q = quat(20.0 + 2.0 * t)
        msg = types.types["abb_msgs/msg/CartesianLog"](
            timestamp=1000.0 + t, x=400.0 + 3.0 * t, y=0.0, z=600.0, q0=q[3], q1=q[0], q2=q[1], q3=q[2]
        )
        msgs.append((ns(t) + int(rng.integers(0, 3_000_000)), msg))
    log = root / "abb.bag"
    write_bag(log, True, types, {"/egm/cartesian": ("abb_msgs/msg/CartesianLog", msgs)})
    mapping = {
        **RIG,
        "topics": {
            "/egm/cartesian": {
                "type": "abb_msgs/CartesianLog",
                "stamp": {"field": "timestamp"},
                "fields": {"ee_x": "x", "ee_y": "y", "ee_z": "z"},  # mm already
                "quaternion": {
                    "fields": ["q1", "q2", "q3", "q0"],  # ABB logs w first
                    "channels": ["ee_yaw", "ee_pitch", "ee_roll"],
                    "centre_deg": [0, 0, 180],
                },
            }
        },
    }
    entries = [{"span_s": [a, a + 2.4]} for a in (0.0, 2.5, 5.0, 7.5)]
    return log, mapping, entries, {"ee_x": lambda t: 400.0 + 3.0 * t, "ee_yaw": lambda t: 20.0 + 2.0 * t}, 0.0


def int32_trials(root):
    types = store(False)
    int32 = types.types["std_msgs/msg/Int32"]
    topics = {"/force": ("std_msgs/msg/Int32", []), "/position": ("std_msgs/msg/Int32", [])}
    for begin in (0.0, 5.0, 10.0, 15.0):  # four trials, the recorder paused 2 s between them
        for t in begin + np.arange(0.0, 3.0, 0.1):
            topics["/force"][1].append((ns(t), int32(data=int(round(1000 + 100 * t)))))
            topics["/position"][1].append((ns(t) + 3_000, int32(data=int(round(20 * t)))))  # 3 µs later
    log = root / "int32"
    write_bag(log, False, types, topics)
    mapping = {
        **RIG,
        "max_gap_s": 0.25,  # 10 Hz sources: 0.1 s between samples
        "channel_units": {"ft_fz": "counts"},  # the load cell's ADC counts
        "own_channels": {"slider": {"unit": "counts", "group": "slider"}},
        "topics": {
            "/force": {"type": "std_msgs/msg/Int32", "fields": {"ft_fz": "data"}},
            "/position": {"type": "std_msgs/msg/Int32", "fields": {"slider": "data"}},
        },
    }
    entries = [{"trial": k} for k in range(4)]
    checks = {"ft_fz": lambda t: 1000 + 100 * t, "slider": lambda t: 20 * (t - 3e-6)}
    return log, mapping, entries, checks, 3e-6  # the trial starts with the later source's first sample


def vicon_custom(root):
    import sqlite3

    types = store(False, {"vicon_msgs/msg/Position": VICON_MSG})
    position = types.types["vicon_msgs/msg/Position"]
    msgs = []
    for k, t in enumerate(np.arange(0.0, 10.0, 0.01)):
        q = quat(175.0 + 2.0 * t)  # yaw crosses 180° in the second recording
        msgs.append(
            (
                ns(t),
                position(
                    subject_name="box", segment_name="box", x_trans=100.0 + t, y_trans=50.0, z_trans=300.0,
                    x_rot=q[0], y_rot=q[1], z_rot=q[2], w=q[3], frame_number=k,
                ),
            )
        )  # fmt: skip
    log = root / "vicon"
    write_bag(log, False, types, {"/vicon/box/box": ("vicon_msgs/msg/Position", msgs)})
    with sqlite3.connect(log / "vicon.db3") as db:  # recorded before the type's definition was stored
        db.execute("DELETE FROM message_definitions WHERE topic_type = 'vicon_msgs/msg/Position'")
    (root / "Position.msg").write_text(VICON_MSG)
    mapping = {
        **RIG,
        "message_definitions": {"vicon_msgs/msg/Position": "Position.msg"},
        "topics": {
            "/vicon/box/box": {
                "type": "vicon_msgs/msg/Position",
                "fields": {"ee_x": "x_trans", "ee_y": "y_trans", "ee_z": "z_trans"},
                "quaternion": {
                    "fields": ["x_rot", "y_rot", "z_rot", "w"],
                    "channels": ["ee_yaw", "ee_pitch", "ee_roll"],
                    "centre_deg": [180, 0, 180],
                },
            }
        },
    }
    entries = [{"span_s": [a, a + 2.1]} for a in (1.0, 3.3, 5.6, 7.8)]
    return log, mapping, entries, {"ee_x": lambda t: 100.0 + t, "ee_yaw": lambda t: 175.0 + 2.0 * t}, 1.0


def ati_text(root):
    t = 1234.5 + np.arange(0.0, 10.0, 0.002)  # 500 Hz, the logger's own clock in seconds
    q = np.array([quat(10.0 + (s - 1234.5)) for s in t])
    force = np.column_stack([0.5 + 0.1 * (t - 1234.5), -0.2 + 0 * t, 9.0 + 0 * t, 0 * t, 0.01 + 0 * t, 0 * t])
    log = root / "ati.txt"
    np.savetxt(log, np.column_stack([t, force, q]), delimiter=",", fmt="%.9f")  # no header row
    names = ["t", "fx", "fy", "fz", "tx", "ty", "tz", "qx", "qy", "qz", "qw"]
    mapping = {
        **RIG,
        "column_names": names,
        "time": {"column": "t", "scale": 1.0},
        "columns": {f"ft_{c}": c for c in names[1:7]},
        "quaternion": {"columns": names[7:], "channels": ["ee_yaw", "ee_pitch", "ee_roll"], "centre_deg": [0, 0, 180]},
    }
    entries = [{"span_s": [a, a + 2.4]} for a in (0.0, 2.5, 5.0, 7.5)]
    return log, mapping, entries, {"ft_fx": lambda s: 0.5 + 0.1 * s, "ee_yaw": lambda s: 10.0 + s}, 0.0


def ft_yaw_wrap(root):
    """A force/torque logger whose hand's yaw runs through ±180°, its mapping without centre_deg: the
    recordings' yaws come out in two clusters (+168°, +176° and about −176° in train, −169° in test),
    the case docs/import.md warns about, and the import says so."""
    t = np.arange(0.0, 10.0, 0.004)  # 250 Hz
    yaw = 165.0 + 3.0 * t
    q = np.array([quat(a) for a in yaw])
    table = np.column_stack([t, 2.0 + 0.3 * np.sin(t), 0.1 * t, 9.5 + 0.02 * np.cos(t), q])
    log = root / "ft_yaw.csv"
    names = ["time", "fx", "fy", "fz", "qx", "qy", "qz", "qw"]
    np.savetxt(log, table, delimiter=",", fmt="%.9f", header=",".join(names), comments="")
    mapping = {
        **RIG,
        "time": {"column": "time"},
        "columns": {"ft_fx": "fx", "ft_fy": "fy", "ft_fz": "fz"},
        "quaternion": {"columns": names[4:], "channels": ["ee_yaw", "ee_pitch", "ee_roll"]},  # no centre_deg
    }
    entries = [{"span_s": [a, a + 2.4]} for a in (0.0, 2.5, 5.0, 7.5)]
    return log, mapping, entries, {"ft_fx": lambda s: 2.0 + 0.3 * np.sin(s), "ft_fy": lambda s: 0.1 * s}, 0.0


def two_fixed_poses(root):
    """A force/torque log of one object in two training recordings and one test recording, each in a
    fixed pose: once phase 2 holds one training recording out for validation, one pose of one shape is
    left and there is nothing to learn. The workflow refuses it before any job."""
    t = np.arange(0.0, 7.5, 0.01)  # 100 Hz
    table = np.column_stack([t, 1.0 + 0.2 * np.cos(3 * t), -0.5 + 0.05 * t, 9.8 + 0.01 * np.sin(t)])
    log = root / "ft_still.csv"
    np.savetxt(log, table, delimiter=",", fmt="%.9f", header="time,fx,fy,fz", comments="")
    mapping = {**RIG, "time": {"column": "time"}, "columns": {"ft_fx": "fx", "ft_fy": "fy", "ft_fz": "fz"}}
    entries = [
        {"span_s": [a, a + 2.4], "split": split} for a, split in zip((0.0, 2.5, 5.0), ("train", "train", "test"))
    ]
    return log, mapping, entries, {"ft_fx": lambda s: 1.0 + 0.2 * np.cos(3 * s)}, 0.0


# the layouts that train and evaluate; DEGENERATE_LAYOUTS import but are refused when the workflow starts
LAYOUTS = {
    f.__name__: f for f in (vio_pose, unnamed_joints, abb_field_time, int32_trials, vicon_custom, ati_text, ft_yaw_wrap)
}
DEGENERATE_LAYOUTS = {f.__name__: f for f in (two_fixed_poses,)}


# each layout's four recordings of one object: phase 2 holds one training recording out for validation
# (an entry's own "split" overrides)
SPLITS = ("train", "train", "train", "test")


def import_layout(root, name):
    """Write the layout's log, mapping and recordings file into root; run the CLI as docs/import.md shows."""
    from xmodal.cli import main

    root.mkdir(parents=True)
    log, mapping, entries, checks, first_s = {**LAYOUTS, **DEGENERATE_LAYOUTS}[name](root)
    assert main(["inspect", str(log)]) == 0  # what a lab looks at before writing the mapping
    (root / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    sequences = [
        {"split": split, "object": "prism_wood", "path": log.name, "pose": pose, **entry}  # entry's split wins
        for split, pose, entry in zip(SPLITS, POSES, entries)
    ]
    recordings = {"name": name, "objects_file": str(OBJECTS_FILE), "sequences": sequences}
    (root / "recordings.yaml").write_text(yaml.safe_dump(recordings))
    command = "import-csv" if log.suffix in (".txt", ".csv") else "import-rosbag"
    args = [command, "--mapping", str(root / "mapping.yaml"), "--recordings", str(root / "recordings.yaml")]
    assert main([*args, "--out", str(root / "raw")]) == 0
    return root / "raw", checks, first_s
