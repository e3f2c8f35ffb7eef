"""Importers: ROS 1 / ROS 2 bags and CSV logs -> raw format -> the data stages of the pipeline.

The bags are written with rosbags' own writers. Every signal is a known function of time (linear,
so interpolation is exact), the camera shows the object at a known pose, and the tests check the
imported values, the quaternion -> yaw/pitch/roll conversion, the labels and the windows.

The bags here are written with rosbags' writers (test_real_bag.py imports two recorded on real
robots; no small public bag with a wrist force/torque sensor was found). They copy the layouts that
robot drivers write: WrenchStamped and PoseStamped with header stamps, Float32MultiArray without
a header, JointState with named joints, TFMessage with several transforms per message and pairs that
come and go, a camera stamped on another clock, ROS 1, ROS 2 SQLite and MCAP storage, a bag without
the definition of a type.

`write_example_inputs` is public: it writes bags and stills at the paths that
config/import/recordings.example.yaml names, for workflow-level tests of an imported dataset.
"""

from __future__ import annotations

import re
import sqlite3
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest
import yaml
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import Writer as Ros2Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from scipy.spatial.transform import Rotation

from helpers.workflow import REPO, copy_workflow, snakemake, tree_digest
from xmodal.core.channels import CHANNEL_NAMES
from xmodal.core.errors import InputError
from xmodal.evaluate.models import CONSTANT
from xmodal.raw.format import sequence_shard, snapshot_shard, write_image
from xmodal.raw.metadata import Camera, read_metadata
from xmodal.raw.objects import ObjectSpec, load_objects

ROS_MAPPING = REPO / "config/import/rosbag-mapping.yaml"
CSV_MAPPING = REPO / "config/import/csv-mapping.yaml"
EXAMPLE = REPO / "config/import/recordings.example.yaml"
OBJECTS_FILE = REPO / "config/objects.yaml"
LABELLING = yaml.safe_load((REPO / "config/config.yaml").read_text())["labelling"]
CAMERA = yaml.safe_load(ROS_MAPPING.read_text())["camera"]

T0_NS = 1_700_000_000 * 10**9  # an epoch-like clock, as real bags have
LATENCY_NS = 3_000_000  # receive time = header stamp + 3 ms
SECONDS = 3.0
# topic: (rate Hz, first sample s); the signals overlap from 0.1 s (tactile starts last)
TIMING = {
    "/ft_sensor/wrench": (100, 0.0),
    "/ee_pose": (60, 0.05),
    "/tactile/forces": (40, 0.1),
    "/mic/rms": (50, 0.02),
    "/camera/top/image_raw": (20, 0.0),
}
SPAN_START = 0.1
ANGLES = {"ee_yaw": (10.0, 5.0), "ee_pitch": (-5.0, 3.0), "ee_roll": (170.0, 10.0)}  # roll crosses 180 deg at t = 1 s
WOOD, BLUE = (199, 158, 112), (26, 56, 217)  # the twin's box floor and object colours (sim/scene.py)
WINDOW, STRIDE = 20, 10


def expected(channel: str, t: np.ndarray) -> np.ndarray:
    """The true value of a channel at t seconds after T0: linear in time, a different line per channel."""
    if channel in ANGLES:
        a, b = ANGLES[channel]
    else:
        i = CHANNEL_NAMES.index(channel)
        a, b = 1.0 + i, 0.25 * (i % 7) - 0.5
    return a + b * np.asarray(t, dtype=float)


def object_pose(t: float, variant: int) -> tuple[float, float, float]:
    """x_mm, y_mm, theta_deg of the object at time t: a slow slide and turn, different per recording."""
    return -8.0 + 3.0 * variant + 4.0 * t, 5.0 - 3.0 * t, 20.0 + 25.0 * variant + 15.0 * t


def top_view(obj: ObjectSpec, x: float, y: float, theta_deg: float) -> np.ndarray:
    """The camera's view of the object at (x, y, theta) on the box floor, outline on its centre plane."""
    h, w = CAMERA["height_px"], CAMERA["width_px"]
    focal = (h / 2) / np.tan(np.radians(CAMERA["fovy_deg"]) / 2)
    depth = CAMERA["height_mm"] - obj.height_mm / 2
    if obj.is_sphere:
        a = np.linspace(0, 2 * np.pi, 64, endpoint=False)
        outline = obj.size_mm[0] / 2 * np.stack([np.cos(a), np.sin(a)], axis=1)
    else:
        half = np.array([obj.size_mm[0], obj.size_mm[1]]) / 2
        outline = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * half
        c, s = np.cos(np.radians(theta_deg)), np.sin(np.radians(theta_deg))
        outline = outline @ np.array([[c, s], [-s, c]])
    points = outline + [x, y]
    uv = np.stack([points[:, 0] / depth * focal + (w - 1) / 2, -points[:, 1] / depth * focal + (h - 1) / 2], axis=1)
    image = np.full((h, w, 3), WOOD, np.uint8)
    cv2.fillPoly(image, [np.round(uv * 16).astype(np.int32)], BLUE, lineType=cv2.LINE_AA, shift=4)
    return image


def sample_times(topic: str, seconds: float) -> np.ndarray:
    rate, first = TIMING[topic]
    return first + np.arange(int(np.floor((seconds - first) * rate + 1e-9)) + 1) / rate


def ns(t: float) -> int:
    return T0_NS + round(t * 1e9)


class Messages:
    """Builds the messages of one recording with a ROS 1 or ROS 2 typestore."""

    def __init__(self, ros1: bool):
        self.ros1 = ros1
        self.store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
        if "tf2_msgs/msg/TFMessage" not in self.store.types:  # rosbags' ROS 1 store leaves tf2 out
            self.store.register(
                get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage")
            )
        self.types = self.store.types

    def header(self, stamp_ns: int):
        stamp = self.types["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
        extra = {"seq": 0} if self.ros1 else {}
        return self.types["std_msgs/msg/Header"](stamp=stamp, frame_id="box", **extra)

    def wrench(self, stamp_ns: int, t: float):
        v = self.types["geometry_msgs/msg/Vector3"]
        f = [float(expected(c, t)) for c in ("ft_fx", "ft_fy", "ft_fz", "ft_tx", "ft_ty", "ft_tz")]
        wrench = self.types["geometry_msgs/msg/Wrench"](
            force=v(x=f[0], y=f[1], z=f[2]), torque=v(x=f[3], y=f[4], z=f[5])
        )
        return self.types["geometry_msgs/msg/WrenchStamped"](header=self.header(stamp_ns), wrench=wrench)

    def pose(self, stamp_ns: int, t: float):
        x, y, z = (float(expected(c, t)) / 1000 for c in ("ee_x", "ee_y", "ee_z"))  # metres in the bag
        q = Rotation.from_euler("ZYX", [float(expected(c, t)) for c in ANGLES], degrees=True).as_quat()
        pose = self.types["geometry_msgs/msg/Pose"](
            position=self.types["geometry_msgs/msg/Point"](x=x, y=y, z=z),
            orientation=self.types["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
        )
        return self.types["geometry_msgs/msg/PoseStamped"](header=self.header(stamp_ns), pose=pose)

    def array(self, values: list[float]):
        layout = self.types["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        return self.types["std_msgs/msg/Float32MultiArray"](layout=layout, data=np.array(values, dtype=np.float32))

    def image(self, stamp_ns: int, rgb: np.ndarray, encoding: str = "rgb8"):
        h, w, _ = rgb.shape
        return self.types["sensor_msgs/msg/Image"](
            header=self.header(stamp_ns),
            height=h,
            width=w,
            encoding=encoding,
            is_bigendian=0,
            step=w * 3,
            data=rgb.reshape(-1).copy(),
        )

    def recording(self, obj: ObjectSpec, seconds: float = SECONDS, variant: int = 0) -> dict:
        """topic -> (message type, [(receive ns, message)]): what the example mapping expects."""
        tactile = [c for c in CHANNEL_NAMES if c.startswith("tactile")]
        out = {}
        stamped = {
            "/ft_sensor/wrench": ("geometry_msgs/msg/WrenchStamped", self.wrench),
            "/ee_pose": ("geometry_msgs/msg/PoseStamped", self.pose),
        }
        for topic, (msgtype, make) in stamped.items():
            out[topic] = (msgtype, [(ns(t) + LATENCY_NS, make(ns(t), t)) for t in sample_times(topic, seconds)])
        for topic, channels in (
            ("/tactile/forces", tactile),
            ("/mic/rms", ["mic_1", "mic_2"]),
        ):  # no header: receive time
            out[topic] = (
                "std_msgs/msg/Float32MultiArray",
                [(ns(t), self.array([float(expected(c, t)) for c in channels])) for t in sample_times(topic, seconds)],
            )
        out["/camera/top/image_raw"] = (
            "sensor_msgs/msg/Image",
            [
                (ns(t) + LATENCY_NS, self.image(ns(t), top_view(obj, *object_pose(t, variant))))
                for t in sample_times("/camera/top/image_raw", seconds)
            ],
        )
        return out


def write_bag(path: Path, topics: dict, ros1: bool) -> Path:
    """Write `topics` (from Messages.recording) as a ROS 1 .bag file or a ROS 2 bag folder."""
    messages = Messages(ros1)
    writer = Ros1Writer(path) if ros1 else Ros2Writer(path, version=9)
    serialize = messages.store.serialize_ros1 if ros1 else messages.store.serialize_cdr
    with writer:
        for topic, (msgtype, items) in topics.items():
            connection = writer.add_connection(topic, msgtype, typestore=messages.store)
            for receive_ns, msg in items:
                writer.write(connection, receive_ns, serialize(msg, msgtype))
    return path


def write_stills(folder: Path, obj: ObjectSpec, count: int) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(count):
        write_image(folder / f"still_{k}.png", top_view(obj, *object_pose(0.5 * k, k + 1)))


def write_example_inputs(root: Path | str, seconds: float = SECONDS, stills: int = 2) -> Path:
    """Bags (.bag -> ROS 1, folder -> ROS 2) and stills at the paths the example recordings file names,
    under `root`, plus root/recordings.yaml: the example with objects_file pointing at config/objects.yaml."""
    root = Path(root)
    spec = yaml.safe_load(EXAMPLE.read_text())
    spec["objects_file"] = str(OBJECTS_FILE)
    objects = load_objects(OBJECTS_FILE)
    for k, entry in enumerate(spec["sequences"]):
        path = root / entry["path"]
        path.parent.mkdir(parents=True, exist_ok=True)
        ros1 = path.suffix == ".bag"
        write_bag(path, Messages(ros1).recording(objects.get(entry["object"]), seconds, variant=k % 3), ros1)
    for entry in spec["snapshots"]:
        write_stills(root / Path(entry["images"]).parent, objects.get(entry["object"]), stills)
    (root / "recordings.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    return root / "recordings.yaml"


def run_data_stages(
    raw: Path, work: Path, train_objects: list[str], test_objects: list[str], snapshot_splits: dict
) -> dict:
    """What the workflow does after the raw data exists (workflow/scripts/*.py), on one dataset."""
    from xmodal.datasets.snapshots import build_snapshot_set
    from xmodal.datasets.windows import make_windows
    from xmodal.ingest.scaling import fit_scalers
    from xmodal.ingest.signals import ingest_shard
    from xmodal.label.labelling import label_frames, label_snapshots

    meta_path = raw / "dataset.yaml"
    meta = read_metadata(meta_path)
    paths = {}
    for split, objects in (("train", train_objects), ("test", test_objects)):
        for oid in objects:
            shard = sequence_shard(raw, split, oid)
            sig, lab = work / f"signals/{split}/{oid}.parquet", work / f"labels/{split}/{oid}.parquet"
            ingest_shard(shard, meta, sig, 50)
            label_frames(shard, meta, oid, LABELLING, lab)
            paths.setdefault(split, []).append((sig, lab))
    scalers = fit_scalers([s for s, _ in paths["train"]], work / "scalers.json", 0.2, 0.8)
    windows = {
        split: make_windows(
            [s for s, _ in pairs],
            [lab for _, lab in pairs],
            scalers,
            WINDOW,
            STRIDE,
            meta.label_period_s,
            work / f"windows/{split}.npz",
        )
        for split, pairs in paths.items()
    }
    snapshots = {}
    for split, objects in snapshot_splits.items():
        shards = [snapshot_shard(raw, split, oid) for oid in objects]
        labels = [work / f"snapshot_labels/{split}/{oid}.parquet" for oid in objects]
        for shard, lab, oid in zip(shards, labels, objects):
            label_snapshots(shard, meta, oid, LABELLING, lab)
        snapshots[split] = build_snapshot_set(shards, labels, work / f"snapshots/{split}.npz")
    return {"windows": windows, "snapshots": snapshots}


def check_recording(rec: Path, variant: int, obj_id: str, labels: pd.DataFrame | None = None) -> None:
    """Imported signals equal the known functions of time; frames are 10 Hz on the same clock."""
    signals = pd.read_parquet(rec / "signals.parquet")
    t = signals["time_s"].to_numpy()
    assert np.allclose(np.diff(t), 1 / 50) and t[0] == 0
    for channel in CHANNEL_NAMES:
        assert np.allclose(signals[channel], expected(channel, SPAN_START + t), rtol=1e-6, atol=1e-4), channel
    assert signals["ee_roll"].max() > 185  # unwrapped across 180 deg, no jump to -180
    frames = pd.read_csv(rec / "frames.csv")
    assert np.allclose(frames["time_s"], 0.1 * np.arange(len(frames)), atol=1e-6)
    assert frames["time_s"].iloc[-1] < t[-1] + 1 / 50 and len(frames) >= 25
    if labels is not None:
        rows = labels[labels["recording"] == rec.name]
        truth = np.array([object_pose(SPAN_START + s, variant) for s in rows["time_s"]])
        assert np.abs(rows["x_mm"] - truth[:, 0]).max() < 1.0 and np.abs(rows["y_mm"] - truth[:, 1]).max() < 1.0
        if obj_id.startswith("prism"):
            turn = (rows["theta_deg"].to_numpy() - truth[:, 2] + 90) % 180 - 90
            assert np.abs(turn).max() < 3.0


# --- ROS 1 and ROS 2 bags through the data stages --------------------------------------------


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """The example recordings (ROS 1 and ROS 2 bags mixed) imported through the CLI."""
    from xmodal.cli import main

    root = tmp_path_factory.mktemp("import")
    recordings = write_example_inputs(root / "lab")
    before = tree_digest(root / "lab")
    out = root / "raw" / "lab"
    assert (
        main(["import-rosbag", "--mapping", str(ROS_MAPPING), "--recordings", str(recordings), "--out", str(out)]) == 0
    )
    assert tree_digest(root / "lab") == before  # inputs untouched
    return root, out


def test_rosbag_import_writes_the_raw_format(imported):
    _, out = imported
    meta = read_metadata(out / "dataset.yaml")
    assert meta.source == "rosbag" and meta.name == "lab" and meta.rate_hz == 50 and meta.frame_rate_hz == 10
    assert meta.object_ids == ["prism_wood", "sphere_small", "u_sphere_medium"]
    assert meta.camera == Camera(*(CAMERA[k] for k in ("width_px", "height_px", "fovy_deg", "height_mm")))
    assert meta.box_inner_mm == (87.4, 107.4, 57.4)
    assert sorted(p.name for p in sequence_shard(out, "train", "prism_wood").iterdir()) == [
        "train-prism_wood-000",
        "train-prism_wood-001",
    ]
    assert (sequence_shard(out, "test", "sphere_small") / "test-sphere_small-extra").is_dir()
    assert sorted(p.name for p in snapshot_shard(out, "test", "prism_wood").iterdir()) == ["still_0.png", "still_1.png"]
    check_recording(sequence_shard(out, "train", "prism_wood") / "train-prism_wood-001", 1, "prism_wood")  # ROS 1
    check_recording(sequence_shard(out, "train", "sphere_small") / "train-sphere_small-000", 0, "sphere_small")  # ROS 2


def test_imported_bags_run_through_the_data_stages(imported):
    root, out = imported
    work = root / "interim"
    objects = ["prism_wood", "sphere_small"]
    result = run_data_stages(out, work, objects, objects, {"train": objects, "test": objects})
    labels = pd.read_parquet(work / "labels/train/prism_wood.parquet")
    check_recording(sequence_shard(out, "train", "prism_wood") / "train-prism_wood-000", 0, "prism_wood", labels)
    check_recording(sequence_shard(out, "train", "prism_wood") / "train-prism_wood-001", 1, "prism_wood", labels)
    steps = len(pd.read_parquet(out / "sequences/train/prism_wood/train-prism_wood-000/signals.parquet"))
    train = result["windows"]["train"]
    assert train["X"].shape == (4 * ((steps - WINDOW) // STRIDE + 1), WINDOW, 30)
    assert np.isfinite(train["X"]).all() and np.isfinite(train["y"]).all()
    assert result["snapshots"]["train"]["images"].shape == (4, 96, 96, 3)
    # the untrained split ingests and labels as well
    meta = read_metadata(out / "dataset.yaml")
    from xmodal.ingest.signals import ingest_shard
    from xmodal.label.labelling import label_frames

    shard = sequence_shard(out, "untrained", "u_sphere_medium")
    ingest_shard(shard, meta, work / "u.parquet", 50)
    assert len(label_frames(shard, meta, "u_sphere_medium", LABELLING, work / "u_labels.parquet")) >= 25


# --- CSV logs ---------------------------------------------------------------------------------


def write_csv_recording(path: Path, obj: ObjectSpec, variant: int, seconds: float = SECONDS) -> None:
    """A CSV log at 100 Hz with the columns of config/import/csv-mapping.yaml, and its frames folder."""
    mapping = yaml.safe_load(CSV_MAPPING.read_text())
    t = np.arange(int(seconds * 100) + 1) / 100
    table = {"t": 1.7e9 + t}
    for channel, spec in mapping["columns"].items():
        column, scale = (spec, 1.0) if isinstance(spec, str) else (spec["column"], spec.get("scale", 1.0))
        table[column] = expected(channel, t) / scale
    quat = Rotation.from_euler("ZYX", np.stack([expected(c, t) for c in ANGLES], axis=1), degrees=True).as_quat()
    table.update(dict(zip(mapping["quaternion"]["columns"], quat.T)))
    pd.DataFrame(table).to_csv(path, index=False)
    frames = path.with_suffix("")
    frames.mkdir()
    ft = np.arange(0.0, seconds + 1e-9, 1 / 30)  # a 30 Hz camera, thinned to about 10 Hz
    for k, s in enumerate(ft):
        write_image(frames / f"img_{k:03d}.png", top_view(obj, *object_pose(s, variant)))
    pd.DataFrame({"file": [f"img_{k:03d}.png" for k in range(len(ft))], "t": 1.7e9 + ft}).to_csv(
        frames / "frames.csv", index=False
    )


def test_csv_import_runs_through_the_data_stages(tmp_path):
    from xmodal.cli import main

    objects = load_objects(OBJECTS_FILE)
    logs = tmp_path / "logs"
    logs.mkdir()
    sequences = []
    for k, oid in enumerate(["prism_wood", "sphere_small"]):
        write_csv_recording(logs / f"{oid}.csv", objects.get(oid), k)
        write_stills(logs / "stills" / oid, objects.get(oid), 2)
        sequences.append({"split": "train", "object": oid, "path": f"logs/{oid}.csv"})
    snapshots = [
        {"split": "train", "object": oid, "images": f"logs/stills/{oid}/*.png"}
        for oid in ["prism_wood", "sphere_small"]
    ]
    recordings = tmp_path / "recordings.yaml"
    recordings.write_text(
        yaml.safe_dump(
            {"name": "csvlab", "objects_file": str(OBJECTS_FILE), "sequences": sequences, "snapshots": snapshots}
        )
    )
    out = tmp_path / "raw"
    assert main(["import-csv", "--mapping", str(CSV_MAPPING), "--recordings", str(recordings), "--out", str(out)]) == 0
    assert read_metadata(out / "dataset.yaml").source == "csv"
    rec = sequence_shard(out, "train", "prism_wood") / "train-prism_wood-000"
    signals = pd.read_parquet(rec / "signals.parquet")
    for channel in CHANNEL_NAMES:
        assert np.allclose(signals[channel], expected(channel, signals["time_s"]), rtol=1e-6, atol=1e-5), channel
    frame_times = pd.read_csv(rec / "frames.csv")["time_s"].to_numpy()
    assert np.all(np.diff(frame_times) > 0.075) and np.all(np.diff(frame_times) < 0.11) and len(frame_times) >= 25
    result = run_data_stages(out, tmp_path / "interim", ["prism_wood", "sphere_small"], [], {"train": ["prism_wood"]})
    assert result["windows"]["train"]["X"].shape[1:] == (WINDOW, 30)
    labels = pd.read_parquet(tmp_path / "interim/labels/train/prism_wood.parquet")
    truth = np.array([object_pose(s, 0) for s in labels["time_s"]])
    assert np.abs(labels["x_mm"] - truth[:, 0]).max() < 1.0


def camera_free_csv_lab(tmp_path) -> tuple[Path, dict, Path]:
    """One CSV log of prism_wood (logs/run.csv), the CSV mapping without its camera (written to
    mapping.yaml, returned to change) and a recordings file that gives the log a fixed pose."""
    log = tmp_path / "logs" / "run.csv"
    log.parent.mkdir()
    write_csv_recording(log, load_objects(OBJECTS_FILE).get("prism_wood"), 0)
    mapping = yaml.safe_load(CSV_MAPPING.read_text())
    mapping.pop("camera")
    (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    entry = {
        "split": "train",
        "object": "prism_wood",
        "path": "logs/run.csv",
        "pose": {"x_mm": 1, "y_mm": 2, "theta_deg": 3},
    }
    recordings = tmp_path / "recordings.yaml"
    recordings.write_text(yaml.safe_dump({"name": "csvlab", "objects_file": str(OBJECTS_FILE), "sequences": [entry]}))
    return log, mapping, recordings


def test_a_csv_log_without_header_and_with_a_fixed_pose_imports(tmp_path):
    """column_names name the columns of a log without a header row; no camera: a pose per recording."""
    from xmodal.importers import import_csv

    log, mapping, recordings = camera_free_csv_lab(tmp_path)
    header = list(pd.read_csv(log).columns)
    pd.read_csv(log).to_csv(log, index=False, header=False)
    mapping["column_names"] = header
    (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    import_csv(tmp_path / "mapping.yaml", recordings, tmp_path / "raw")
    rec = sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000"
    signals = pd.read_parquet(rec / "signals.parquet")
    assert np.allclose(signals["ft_fx"], expected("ft_fx", signals["time_s"]), rtol=1e-6, atol=1e-5)
    labels = pd.read_csv(rec / "labels.csv")
    assert list(labels["time_s"]) == [0.0, signals["time_s"].iloc[-1]] and (labels["theta_deg"] == 3).all()
    mapping["column_names"] = header[:-1]
    (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    with pytest.raises(InputError, match=f"has {len(header)} columns, the mapping's column_names lists"):
        import_csv(tmp_path / "mapping.yaml", recordings, tmp_path / "raw2")


def test_a_standard_channel_in_raw_counts_keeps_its_declared_unit(tmp_path):
    """Issue 'real logs, second pass', item 6: an ADC-count force sensor had to be mislabelled "N" or
    declared as an own channel; channel_units records its unit, marked raw_unit, not converted."""
    from xmodal.importers import import_csv

    log, mapping, recordings = camera_free_csv_lab(tmp_path)
    mapping["channel_units"] = {"ft_fx": "counts", "mic_1": "ADC counts"}
    (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    import_csv(tmp_path / "mapping.yaml", recordings, tmp_path / "raw")
    meta = read_metadata(tmp_path / "raw/dataset.yaml")
    units = {c.name: (c.unit, c.raw_unit) for c in meta.channels}
    assert units["ft_fx"] == ("counts", True) and units["mic_1"] == ("ADC counts", True)
    assert units["ft_fy"] == ("N", False)
    rec = sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000"
    signals = pd.read_parquet(rec / "signals.parquet")
    assert np.allclose(signals["ft_fx"], expected("ft_fx", signals["time_s"]), rtol=1e-6, atol=1e-5)  # as logged
    # dataset.yaml without the mark: the unit is refused, with the way to declare it
    described = yaml.safe_load((tmp_path / "raw/dataset.yaml").read_text())
    for channel in described["channels"]:
        channel.pop("raw_unit", None)
    (tmp_path / "unmarked.yaml").write_text(yaml.safe_dump(described))
    with pytest.raises(InputError, match=r"channel 'ft_fx' has unit 'counts', expected 'N' .*raw_unit: true"):
        read_metadata(tmp_path / "unmarked.yaml")
    mapping["columns"].pop("tactile_s1_u1")
    for units, words in (
        ({"gripper": "mm"}, "channel_units.gripper: not one of the 30 channels"),
        ({"tactile_s1_u1": "counts"}, "channel_units.tactile_s1_u1: the mapping feeds no such channel"),
        ({"ft_fx": ""}, "channel_units.ft_fx must be the unit as text"),
    ):
        mapping["channel_units"] = units
        (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
        with pytest.raises(InputError, match=re.escape(words)):
            import_csv(tmp_path / "mapping.yaml", recordings, tmp_path / "raw_bad")


def test_a_header_only_or_boolean_csv_log_is_named_for_what_it_is(tmp_path):
    """Issue 24 (hidden bad inputs): a header-only CSV was reported as "not numeric"; a True/False
    column was read as 0/1."""
    from xmodal.importers import import_csv

    log, _, recordings = camera_free_csv_lab(tmp_path)
    table = pd.read_csv(log)
    table.iloc[:0].to_csv(log, index=False)
    with pytest.raises(InputError, match="run.csv: holds no data rows below its header"):
        import_csv(tmp_path / "mapping.yaml", recordings, tmp_path / "raw")
    flagged = table.copy()
    flagged[flagged.columns[1]] = flagged[flagged.columns[1]] > flagged[flagged.columns[1]].median()
    flagged.to_csv(log, index=False)
    with pytest.raises(InputError, match=f"column '{flagged.columns[1]}' .* holds booleans"):
        import_csv(tmp_path / "mapping.yaml", recordings, tmp_path / "raw")
    assert not (tmp_path / "raw").exists()


# --- bad bags and bad mappings ----------------------------------------------------------------


def swap_stamps(topics: dict, topic: str, i: int) -> None:
    items = topics[topic][1]
    (_, m1), (_, m2) = items[i], items[i + 1]
    m1.header.stamp, m2.header.stamp = m2.header.stamp, m1.header.stamp


def bad_encoding(topics: dict, ros1: bool) -> None:
    for _, msg in topics["/camera/top/image_raw"][1]:
        msg.encoding = "16UC1"


def wrong_type(topics: dict, ros1: bool) -> None:
    topics["/ft_sensor/wrench"] = topics["/ee_pose"]


def tilt_towards_gimbal_lock(topics: dict, ros1: bool) -> None:
    """The hand pitched by 85 deg from the 50th pose on: yaw and roll are ill-posed there."""
    q = Rotation.from_euler("ZYX", [10.0, 85.0, 170.0], degrees=True).as_quat()
    for _, msg in topics["/ee_pose"][1][50:]:
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in q)


def camera_on_another_clock(topics: dict, ros1: bool) -> None:
    """The camera driver stamps with a clock a day off the signals' (its bag receive times are right)."""
    for _, msg in topics["/camera/top/image_raw"][1]:
        msg.header.stamp.sec += 86_400


BAD_BAGS = {  # case -> (how to spoil the recording, words the error must contain)
    "missing_topic": (lambda topics, ros1: topics.pop("/tactile/forces"), ["'/tactile/forces'", "not in the bag"]),
    "wrong_type": (wrong_type, ["'/ft_sensor/wrench'", "PoseStamped", "expects geometry_msgs/msg/WrenchStamped"]),
    "empty_topic": (lambda topics, ros1: topics["/mic/rms"][1].clear(), ["'/mic/rms'", "no messages"]),
    "empty_bag": (lambda topics, ros1: [items.clear() for _, items in topics.values()], ["no messages"]),
    "out_of_order": (
        lambda topics, ros1: swap_stamps(topics, "/ft_sensor/wrench", 10),
        ["'/ft_sensor/wrench'", "out of order"],
    ),
    "bad_encoding": (bad_encoding, ["'/camera/top/image_raw'", "16UC1"]),
    "gimbal_lock": (tilt_towards_gimbal_lock, ["'/ee_pose'", "pitch reaches 85.0 deg at sample", "gimbal lock"]),
    "camera_clock": (camera_on_another_clock, ["'/camera/top/image_raw'", "different clocks", "stamp: receive"]),
    "camera_stops_early": (
        lambda topics, ros1: drop_second_half(topics["/camera/top/image_raw"][1]),
        ["'/camera/top/image_raw'", "the camera stops"],
    ),
}


def drop_second_half(items: list) -> None:
    del items[len(items) // 2 :]


def one_recording(tmp_path: Path, bag: Path) -> Path:
    recordings = tmp_path / "recordings.yaml"
    recordings.write_text(
        yaml.safe_dump(
            {
                "name": "bad",
                "objects_file": str(OBJECTS_FILE),
                "sequences": [{"split": "train", "object": "prism_wood", "path": bag.relative_to(tmp_path).as_posix()}],
            }
        )
    )
    return recordings


def expect_import_error(tmp_path: Path, bag: Path, words: list[str], mapping: Path = ROS_MAPPING) -> str:
    from xmodal.importers import import_rosbag

    out = tmp_path / "raw"
    with pytest.raises(InputError) as err:
        import_rosbag(mapping, one_recording(tmp_path, bag), out)
    message = str(err.value)
    assert str(bag) in message, message
    for word in words:
        assert word in message, message
    assert not out.exists() and not list(tmp_path.glob(".raw.*"))  # no partial output
    return message


@pytest.mark.parametrize("ros1", [False, True], ids=["ros2", "ros1"])
@pytest.mark.parametrize("case", sorted(BAD_BAGS))
def test_bad_bags_name_the_bag_and_topic(tmp_path, case, ros1):
    spoil, words = BAD_BAGS[case]
    topics = Messages(ros1).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=1.0)
    spoil(topics, ros1)
    bag = write_bag(tmp_path / ("rec.bag" if ros1 else "rec"), topics, ros1)
    expect_import_error(tmp_path, bag, words)


def test_unknown_message_type(tmp_path):
    """A ROS 2 bag without a definition of the F/T topic's type (and no such type in the default store)."""
    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"))
    bag = write_bag(tmp_path / "rec", topics, ros1=False)
    with sqlite3.connect(bag / "rec.db3") as db:
        db.execute("DELETE FROM message_definitions WHERE topic_type = 'geometry_msgs/msg/WrenchStamped'")
    expect_import_error(tmp_path, bag, ["'/ft_sensor/wrench'", "unknown", "message_definitions in"])
    # a wrong definition reads garbage lengths: the error names the mapping's definition, not damage
    wrong = {
        "geometry_msgs/msg/WrenchStamped": "std_msgs/Header header\nstring label\ngeometry_msgs/Wrench wrench\n",
        "geometry_msgs/msg/Wrench": "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n",
        "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    }
    message = expect_import_error(
        tmp_path,
        bag,
        ["'/ft_sensor/wrench'", "does not decode", "message_definitions", "field by field"],
        edited_mapping(tmp_path, lambda m: m.update(message_definitions=wrong)),
    )
    assert "damaged" not in message
    # the mapping supplies the definitions: as .msg text, and as a .msg file beside the mapping
    (tmp_path / "Wrench.msg").write_text("geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n")
    definitions = {
        "geometry_msgs/msg/WrenchStamped": "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
        "geometry_msgs/Wrench": "Wrench.msg",
        "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    }
    mapping = edited_mapping(tmp_path, lambda m: m.update(message_definitions=definitions))
    from xmodal.importers import import_rosbag

    import_rosbag(mapping, one_recording(tmp_path, bag), tmp_path / "raw")
    check_recording(sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000", 0, "prism_wood")


def test_a_ros2_folder_without_metadata_points_to_its_storage_file(tmp_path):
    from xmodal.importers import import_rosbag

    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"))
    bag = write_bag(tmp_path / "rec", topics, ros1=False)
    (bag / "metadata.yaml").unlink()
    expect_import_error(tmp_path, bag, ["no metadata.yaml", "give the storage file itself", "rec.db3"])
    import_rosbag(ROS_MAPPING, one_recording(tmp_path, bag / "rec.db3"), tmp_path / "raw")  # as the hint says
    check_recording(sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000", 0, "prism_wood")


@pytest.mark.parametrize("name", ["garbage.bag", "truncated.bag", "garbage_ros2"])
def test_corrupt_bags_name_the_file(tmp_path, name):
    bag = tmp_path / name
    if name == "truncated.bag":
        write_bag(bag, Messages(True).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=1.0), ros1=True)
        bag.write_bytes(bag.read_bytes()[: bag.stat().st_size // 2])
    elif name == "garbage.bag":
        bag.write_bytes(b"not a bag" * 100)
    else:
        bag.mkdir()
        (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [")
    expect_import_error(tmp_path, bag, [])


def edited_mapping(tmp_path: Path, edit) -> Path:
    mapping = yaml.safe_load(ROS_MAPPING.read_text())
    edit(mapping)
    path = tmp_path / "mapping.yaml"
    path.write_text(yaml.safe_dump(mapping))
    return path


@pytest.mark.parametrize(
    "edit, words",
    [
        (
            lambda m: m["topics"]["/ft_sensor/wrench"]["fields"].update(ft_tz={"field": "wrench.torque.z", "scale": 0}),
            ["ft_tz", "scale is 0", "leave an absent sensor"],
        ),
        (
            lambda m: m["topics"]["/ft_sensor/wrench"]["fields"].update(grip="wrench.force.x"),
            ["'grip'", "own_channels"],
        ),
        (lambda m: m.update(own_channels={"grip": {"unit": "N", "group": "grip"}}), ["['grip']", "fed by no source"]),
        (
            lambda m: m.update(own_channels={"ft_fx": {"unit": "N", "group": "ft"}}),
            ["own_channels.ft_fx", "not one of"],
        ),
        (lambda m: m["topics"]["/ft_sensor/wrench"]["fields"].update(mic_2="wrench.force.x"), ["'mic_2'", "fed twice"]),
        (lambda m: m["topics"]["/ee_pose"].update(feilds={}), ["feilds", "unknown key"]),
        (lambda m: m.update(image={"topic": "/cam", "type": "sensor_msgs/msg/PointCloud2"}), ["image.type"]),
    ],
    ids=[
        "zero_scale",
        "undeclared_channel",
        "unfed_own_channel",
        "own_shadows_known",
        "duplicate_channel",
        "unknown_key",
        "image_type",
    ],
)
def test_bad_mappings_name_the_file_and_channel(tmp_path, edit, words):
    from xmodal.importers.rosmapping import load_rosbag_mapping

    path = edited_mapping(tmp_path, edit)
    with pytest.raises(InputError) as err:
        load_rosbag_mapping(path)
    assert str(path) in str(err.value) and all(w in str(err.value) for w in words), str(err.value)


def test_a_rig_without_tactile_pads_and_microphones_imports_only_its_channels(tmp_path):
    """Force/torque and pose only, plus a channel of the lab's own: the dataset lists exactly those,
    the recordings hold exactly those columns, and the data stages cut windows of those channels."""
    from xmodal.cli import main

    def without_pads_and_mics(mapping):
        for topic in ("/tactile/forces", "/mic/rms"):
            mapping["topics"].pop(topic)
        mapping["own_channels"] = {"grip_z": {"unit": "N", "group": "grip"}}
        mapping["topics"]["/ft_sensor/wrench"]["fields"]["grip_z"] = {"field": "wrench.force.z", "scale": 2}

    mapping = edited_mapping(tmp_path, without_pads_and_mics)
    recordings = write_example_inputs(tmp_path / "lab")
    out = tmp_path / "raw"
    assert main(["import-rosbag", "--mapping", str(mapping), "--recordings", str(recordings), "--out", str(out)]) == 0
    meta = read_metadata(out / "dataset.yaml")
    pose_ft = [c for c in CHANNEL_NAMES if c.startswith(("ee_", "ft_"))]
    assert meta.channel_names == [*pose_ft, "grip_z"]
    assert dict(meta.channel_groups)["grip_z"] == "grip"
    rec = sequence_shard(out, "train", "prism_wood") / "train-prism_wood-000"
    signals = pd.read_parquet(rec / "signals.parquet")
    assert list(signals.columns) == ["time_s", *meta.channel_names]
    t = TIMING["/ee_pose"][1] + signals["time_s"]  # without the pads, the pose starts the span
    assert np.allclose(signals["ft_fz"], expected("ft_fz", t), rtol=1e-6, atol=1e-4)
    assert np.allclose(signals["grip_z"], 2 * signals["ft_fz"])
    objects = ["prism_wood", "sphere_small"]
    windows = run_data_stages(out, tmp_path / "interim", objects, objects, {"train": objects})["windows"]
    assert windows["train"]["X"].shape[2] == 13 and list(windows["train"]["channels"]) == meta.channel_names


def test_a_camera_free_rig_needs_labels_for_every_recording(tmp_path, capsys):
    from xmodal.cli import main
    from xmodal.importers.recordings import load_recordings

    mapping, recordings = camera_free_inputs(tmp_path)
    spec = yaml.safe_load(recordings.read_text())
    spec["sequences"][1].pop("pose")
    recordings.write_text(yaml.safe_dump(spec, sort_keys=False))
    out = tmp_path / "raw"
    args = ["import-rosbag", "--mapping", str(mapping), "--recordings", str(recordings), "--out", str(out)]
    assert main(args) == 1 and not out.exists()
    assert "['train-prism_wood-001'] have no labels" in capsys.readouterr().err
    spec["sequences"][1]["pose"] = {"x_mm": 1.0, "y_mm": 2.0, "theta_deg": float("nan")}
    recordings.write_text(yaml.safe_dump(spec, sort_keys=False))
    with pytest.raises(InputError, match=r"sequences\[1\].pose: every value must be a finite number"):
        load_recordings(recordings)


def joints_and_tf(ros1: bool) -> dict:
    """A recording plus /joint_states (3 named joints; elbow = 2 t) and /tf, whose every other message
    also holds base > tool0 (x = t): what robot drivers and tf publishers write."""
    m = Messages(ros1)
    types = m.types
    topics = m.recording(load_objects(OBJECTS_FILE).get("prism_wood"))
    joints, tf = [], []
    for k, t in enumerate(sample_times("/ft_sensor/wrench", SECONDS)):
        position = np.array([0.1, 2 * t, 3.0])
        empty = np.array([], dtype=np.float64)
        joints.append(
            (
                ns(t),
                types["sensor_msgs/msg/JointState"](
                    header=m.header(ns(t)),
                    name=["shoulder", "elbow", "wrist"],
                    position=position,
                    velocity=empty,
                    effort=empty,
                ),
            )
        )
        pairs = [("world", "base", 0.0)] + ([("base", "tool0", t)] if k % 2 else [])
        transforms = [
            types["geometry_msgs/msg/TransformStamped"](
                header=m.header(ns(t)).__class__(**{**vars(m.header(ns(t))), "frame_id": parent}),
                child_frame_id=child,
                transform=types["geometry_msgs/msg/Transform"](
                    translation=types["geometry_msgs/msg/Vector3"](x=x, y=0.0, z=0.0),
                    rotation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                ),
            )
            for parent, child, x in pairs
        ]
        tf.append((ns(t), types["tf2_msgs/msg/TFMessage"](transforms=transforms)))
    topics["/joint_states"] = ("sensor_msgs/msg/JointState", joints)
    topics["/tf"] = ("tf2_msgs/msg/TFMessage", tf)
    return topics


def with_joints_and_tf(fields: dict):
    def edit(mapping):
        mapping["own_channels"] = {name: {"unit": "rad", "group": "arm"} for name in fields}
        mapping["topics"]["/joint_states"] = {
            "type": "sensor_msgs/msg/JointState",
            "fields": {k: v for k, v in fields.items() if v.startswith("position")},
        }
        mapping["topics"]["/tf"] = {
            "type": "tf2_msgs/msg/TFMessage",
            "fields": {k: v for k, v in fields.items() if v.startswith("transforms")},
        }

    return edit


ELEMENTS = {
    "elbow": "position[elbow]",
    "shoulder": "position[0]",
    "tool_x": "transforms[base>tool0].transform.translation.x",
}


@pytest.mark.parametrize("ros1", [False, True], ids=["ros2", "ros1"])
def test_elements_are_selected_by_index_joint_name_and_frame_pair(tmp_path, ros1):
    from xmodal.importers import import_rosbag

    bag = write_bag(tmp_path / ("rec.bag" if ros1 else "rec"), joints_and_tf(ros1), ros1)
    import_rosbag(
        edited_mapping(tmp_path, with_joints_and_tf(ELEMENTS)), one_recording(tmp_path, bag), tmp_path / "raw"
    )
    signals = pd.read_parquet(
        sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000" / "signals.parquet"
    )
    t = SPAN_START + signals["time_s"]
    assert np.allclose(signals["elbow"], 2 * t, atol=1e-6) and np.allclose(signals["shoulder"], 0.1)
    assert np.allclose(signals["tool_x"], t, atol=1e-6)  # from the /tf messages that hold base > tool0
    from xmodal.importers.inspect import inspect_log

    named = inspect_log(bag).set_index("topic")["elements"]  # what inspect offers for a mapping's selections
    assert named["/joint_states"].startswith("shoulder, elbow") and "base>tool0" in named["/tf"].split(", ")


def test_a_joint_state_without_names_is_listed_with_a_word_on_selecting_by_index(tmp_path):
    """A dVRK-like JointState whose driver leaves `name` empty: inspect says to select by index, and a
    name selection fails naming the empty list."""
    from xmodal.importers import import_rosbag
    from xmodal.importers.inspect import inspect_log

    topics = joints_and_tf(False)
    for _, msg in topics["/joint_states"][1]:
        msg.name = []
    bag = write_bag(tmp_path / "rec", topics, False)
    assert inspect_log(bag).set_index("topic").loc["/joint_states", "elements"] == (
        "(no joint names: select by index, e.g. position[0])"
    )
    by_index = {**ELEMENTS, "elbow": "position[1]"}
    import_rosbag(edited_mapping(tmp_path, with_joints_and_tf(by_index)), one_recording(tmp_path, bag), tmp_path / "a")
    signals = pd.read_parquet(
        sequence_shard(tmp_path / "a", "train", "prism_wood") / "train-prism_wood-000" / "signals.parquet"
    )
    assert np.allclose(signals["elbow"], 2 * (SPAN_START + signals["time_s"]), atol=1e-6)
    words = ["'/joint_states'", "'elbow' is not in the message's name list []"]
    expect_import_error(tmp_path, bag, words, edited_mapping(tmp_path, with_joints_and_tf(ELEMENTS)))


@pytest.mark.parametrize(
    "path, words",
    [
        ("position[knee]", ["'/joint_states'", "'knee' is not in the message's name list"]),
        ("position[7]", ["'/joint_states'", "position[7]: the field holds 3 elements"]),
        ("transforms[world>tool0].transform.translation.x", ["'/tf'", "no transform world > tool0 in any"]),
    ],
    ids=["unknown_joint", "index_out_of_range", "absent_frame_pair"],
)
def test_a_selection_that_finds_nothing_names_the_topic(tmp_path, path, words):
    bag = write_bag(tmp_path / "rec", joints_and_tf(False), False)
    fields = {**ELEMENTS, ("tool_x" if path.startswith("transforms") else "elbow"): path}
    expect_import_error(tmp_path, bag, words, edited_mapping(tmp_path, with_joints_and_tf(fields)))


@pytest.mark.parametrize("ros1", [False, True], ids=["ros2", "ros1"])
def test_inspect_lists_a_bags_topics_with_types_counts_and_rates(tmp_path, capsys, ros1):
    from xmodal.cli import main

    topics = Messages(ros1).recording(load_objects(OBJECTS_FILE).get("prism_wood"))
    bag = write_bag(tmp_path / ("rec.bag" if ros1 else "rec"), topics, ros1)
    assert main(["inspect", str(bag)]) == 0
    from xmodal.importers.inspect import inspect_log

    table = inspect_log(bag).set_index("topic")
    assert set(table.index) == set(TIMING)
    for topic, (rate, _) in TIMING.items():
        assert table.loc[topic, "rate_hz"] == pytest.approx(rate, rel=1e-3)
        assert table.loc[topic, "messages"] == len(sample_times(topic, SECONDS))
    assert table.loc["/ee_pose", "type"] == "geometry_msgs/msg/PoseStamped"
    assert "/tactile/forces" in capsys.readouterr().out


def test_inspect_lists_a_csv_logs_columns_and_finds_the_time(tmp_path):
    from xmodal.importers.inspect import inspect_log

    write_csv_recording(tmp_path / "log.csv", load_objects(OBJECTS_FILE).get("prism_wood"), 0)
    table = inspect_log(tmp_path / "log.csv").set_index("column")
    assert table.loc["t", "rate_per_unit"] == pytest.approx(100, rel=1e-6)  # the 100 Hz time column
    assert table.loc["t", "values"] == 301 and table.loc["t", "type"] == "float64"


def test_inspect_reads_a_headerless_text_log_by_column_index(tmp_path, capsys):
    """Issue 'real logs, second pass', item 7: a .txt CSV log was refused, and a headerless one had
    its first data row taken for the column names."""
    from xmodal.cli import main
    from xmodal.importers.inspect import inspect_log

    log = tmp_path / "ati.txt"
    rows = [f"{0.002 * k:.3f},{0.5 + 0.01 * k:.3f},-1.25,0.7071,0.0,0.0,0.7071" for k in range(50)]
    log.write_text("\n".join(rows) + "\n")
    table = inspect_log(log).set_index("column")
    assert list(table.index) == [str(k) for k in range(7)]
    assert table.loc["0", "values"] == 50 and table.loc["0", "rate_per_unit"] == pytest.approx(500, rel=1e-6)
    assert table.loc["2", "min"] == -1.25
    assert main(["inspect", str(log)]) == 0
    assert "no header row: columns by index" in capsys.readouterr().out
    headed = tmp_path / "with_header.txt"
    headed.write_text("t,fx\n0.0,1.0\n0.1,2.0\n")
    assert list(inspect_log(headed)["column"]) == ["t", "fx"]


def test_the_import_warns_about_upsampling_constant_channels_and_a_log_in_two_splits(tmp_path, caplog):
    import logging

    from xmodal.importers import import_rosbag

    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"))
    for _, msg in topics["/mic/rms"][1]:
        msg.data[:] = 0.25  # a microphone that records nothing
    bag = write_bag(tmp_path / "rec", topics, False)
    recordings = one_recording(tmp_path, bag)
    spec = yaml.safe_load(recordings.read_text())
    spec["sequences"].append({**spec["sequences"][0], "split": "test"})
    recordings.write_text(yaml.safe_dump(spec))
    with caplog.at_level(logging.WARNING, logger="xmodal.importers"):
        import_rosbag(ROS_MAPPING, recordings, tmp_path / "raw")
    text = caplog.text
    assert "topic '/tactile/forces' runs at 40.0 Hz and is interpolated up to 50 Hz in 2 of 2 recordings" in text
    assert "channel mic_1 is constant (0.25) over 2 of 2 recordings (train-prism_wood-000, test-prism_wood-000)" in text
    assert (
        "sequences[0] and sequences[1] take the same stretch" in text
        and "into the train and one into the test split" in text
    )


def test_a_message_field_can_be_the_time_source(tmp_path):
    """/tf has no header: its transforms' own stamps (the first one's) give its time."""
    from xmodal.importers import import_rosbag

    def tf_stamped_by_field(mapping):
        with_joints_and_tf(ELEMENTS)(mapping)
        mapping["topics"]["/tf"]["stamp"] = {"field": "transforms[0].header.stamp"}

    topics = joints_and_tf(False)
    topics["/tf"] = ("tf2_msgs/msg/TFMessage", [(r + 7_000_000, m) for r, m in topics["/tf"][1]])  # received late
    bag = write_bag(tmp_path / "rec", topics, False)
    import_rosbag(edited_mapping(tmp_path, tf_stamped_by_field), one_recording(tmp_path, bag), tmp_path / "raw")
    rec = sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000"
    signals = pd.read_parquet(rec / "signals.parquet")
    assert np.allclose(signals["tool_x"], SPAN_START + signals["time_s"], atol=1e-6)  # not 7 ms late


@pytest.mark.parametrize("storage", ["mcap"])
def test_an_mcap_bag_imports(tmp_path, storage):
    from rosbags.rosbag2 import StoragePlugin

    from xmodal.importers import import_rosbag

    messages = Messages(False)
    topics = messages.recording(load_objects(OBJECTS_FILE).get("prism_wood"))
    path = tmp_path / "rec"
    with Ros2Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, (msgtype, items) in topics.items():
            connection = writer.add_connection(topic, msgtype, typestore=messages.store)
            for receive_ns, msg in items:
                writer.write(connection, receive_ns, messages.store.serialize_cdr(msg, msgtype))
    assert list(path.glob("*.mcap"))
    import_rosbag(ROS_MAPPING, one_recording(tmp_path, path), tmp_path / "raw")
    check_recording(sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000", 0, "prism_wood")


def paused_bag(tmp_path: Path, edit=None) -> tuple[Path, Path]:
    """A 7 s bag whose recorder paused from 3 to 5 s, `edit(topics)` applied, and its recordings file."""
    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=7.0)
    for _, items in topics.values():
        items[:] = [(r, m) for r, m in items if not 3.0 <= (r - T0_NS) / 1e9 <= 5.0]
    if edit is not None:
        edit(topics)
    bag = write_bag(tmp_path / "rec", topics, False)
    return bag, one_recording(tmp_path, bag)


def first_sample_s(signals: pd.DataFrame) -> float:
    """Where on the log's clock a recording starts, read back from its linear ft_fx channel."""
    return (signals["ft_fx"].iloc[0] - expected("ft_fx", 0.0)) / (expected("ft_fx", 1.0) - expected("ft_fx", 0.0))


def test_a_bag_with_two_trials_is_cut_into_two_recordings_by_span(tmp_path):
    """The robot pauses from 3 to 5 s: as one recording the gap check refuses it; span_s cuts it."""
    from xmodal.importers import import_rosbag

    bag, recordings = paused_bag(tmp_path)
    expect_import_error(tmp_path, bag, ["gap of"])
    spec = yaml.safe_load(recordings.read_text())
    first = spec["sequences"][0]
    spec["sequences"] = [{**first, "span_s": [0.0, 2.9]}, {**first, "span_s": [5.1, 7.0]}]
    recordings.write_text(yaml.safe_dump(spec))
    import_rosbag(ROS_MAPPING, recordings, tmp_path / "raw")
    shard = sequence_shard(tmp_path / "raw", "train", "prism_wood")
    for name, starts in (("train-prism_wood-000", SPAN_START), ("train-prism_wood-001", 5.1)):
        signals = pd.read_parquet(shard / name / "signals.parquet")
        # each end lies up to one sample of the slowest sources (40 and 60 Hz) inside the span, which
        # counts on the bag's receive clock: 3 ms after the header stamps here
        assert abs(signals["time_s"].iloc[-1] - (2.9 - SPAN_START if starts < 1 else 1.9)) < 0.07
        t0 = first_sample_s(signals)
        assert abs(t0 - starts) < 0.03, (name, t0)  # where its span does, to a sample of the 40 Hz pads


def test_a_bag_with_two_trials_is_cut_at_its_pause_by_trial_index(tmp_path):
    """`trial: k` takes the k-th stretch between pauses longer than max_gap_s: no spans to look up."""
    from xmodal.importers import import_rosbag
    from xmodal.importers.inspect import inspect_log

    bag, recordings = paused_bag(tmp_path)
    spec = yaml.safe_load(recordings.read_text())
    first = spec["sequences"][0]
    assert (inspect_log(bag)["pauses_over_1_s"] == 1).all()  # where to look for trials
    spec["sequences"] = [{**first, "trial": 1, "name": "second"}, {**first, "trial": 0, "name": "first"}]
    recordings.write_text(yaml.safe_dump(spec))
    import_rosbag(ROS_MAPPING, recordings, tmp_path / "raw")
    shard = sequence_shard(tmp_path / "raw", "train", "prism_wood")
    for name, (start, end) in (("first", (SPAN_START, 3.0)), ("second", (5.0, 7.0))):
        signals = pd.read_parquet(shard / name / "signals.parquet")
        assert abs(signals["time_s"].iloc[-1] - (end - start)) < 0.06, name
        t0 = first_sample_s(signals)
        assert start - 0.01 < t0 < start + 0.05, (name, t0)  # where every source has samples again
    spec["sequences"] = [{**first, "trial": 2, "name": "third"}]
    recordings.write_text(yaml.safe_dump(spec))
    # listed on the bag's receive clock (where span_s counts): trial 1 starts with the first message
    # received after the pause
    listed = r"0: \[0\.000, 2\.99\d\] s, 1: \[5\.00\d"
    with pytest.raises(InputError, match=r"trial 2: the log holds 2 trial\(s\) between pauses .*" + listed):
        import_rosbag(ROS_MAPPING, recordings, tmp_path / "raw2")
    assert not (tmp_path / "raw2").exists()


def drop_out(topics: dict) -> None:
    """The force/torque sensor is silent for 0.3 s in the first trial: longer than max_gap_s."""
    items = topics["/ft_sensor/wrench"][1]
    items[:] = [(r, m) for r, m in items if not 1.0 <= (r - T0_NS) / 1e9 <= 1.3]


def stamp_glitch(topics: dict) -> None:
    """One pose stamped 2 s early: out of order, which must not pass for a pause."""
    _, msg = topics["/ee_pose"][1][100]
    msg.header.stamp.sec -= 2


@pytest.mark.parametrize(
    ("edit", "trial", "words"),
    [
        (drop_out, 0, ["'/ft_sensor/wrench'", "gap of 0.3", "recording train/train-prism_wood-000"]),
        (drop_out, 2, ["trial 2: the log holds 2 trial(s)"]),  # the dropout is no pause: trial 1 is still 5-7 s
        (stamp_glitch, 1, ["'/ee_pose'", "timestamps out of order"]),
    ],
    ids=["dropout", "dropout-shifts-nothing", "stamp-glitch"],
)
def test_a_dropout_or_a_stamp_glitch_in_a_paused_log_fails_instead_of_moving_the_trials(tmp_path, edit, trial, words):
    from xmodal.importers import import_rosbag

    bag, recordings = paused_bag(tmp_path, edit)
    spec = yaml.safe_load(recordings.read_text())
    spec["sequences"][0]["trial"] = trial
    recordings.write_text(yaml.safe_dump(spec))
    with pytest.raises(InputError) as err:
        import_rosbag(ROS_MAPPING, recordings, tmp_path / "raw")
    assert all(w in str(err.value) for w in words), str(err.value)
    assert not (tmp_path / "raw").exists()
    if edit is drop_out:  # the second trial, untouched, imports
        spec["sequences"][0]["trial"] = 1
        recordings.write_text(yaml.safe_dump(spec))
        import_rosbag(ROS_MAPPING, recordings, tmp_path / "raw")


@pytest.mark.parametrize(
    ("part", "words"),
    [
        ({"trial": 0, "span_s": [0, 1]}, "not both"),
        ({"trial": -1}, "trial index"),
        ({"trial": True}, "trial index"),
        ({"trial": "1"}, "trial index"),
        (
            {"pose": {"x_mm": 1, "y_mm": 2, "theta": 3}},
            r"lacks the key\(s\) \['theta_deg'\] and has unknown key\(s\) \['theta'\]",
        ),
    ],
)
def test_a_bad_recordings_entry_names_it(tmp_path, part, words):
    from xmodal.importers.recordings import load_recordings

    bag = write_bag(
        tmp_path / "rec", Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"), 1.0), False
    )
    recordings = one_recording(tmp_path, bag)
    spec = yaml.safe_load(recordings.read_text())
    spec["sequences"][0].update(part)
    recordings.write_text(yaml.safe_dump(spec))
    with pytest.raises(InputError, match=rf"{recordings}: sequences\[0\].*{words}"):
        load_recordings(recordings)


def test_a_csv_log_with_three_trials_is_cut_at_its_pauses(tmp_path):
    from xmodal.importers import import_csv

    logs = tmp_path / "logs"
    logs.mkdir()
    write_csv_recording(logs / "run.csv", load_objects(OBJECTS_FILE).get("prism_wood"), 0, seconds=9.0)
    table = pd.read_csv(logs / "run.csv")
    since_start = table["t"] - table["t"].iloc[0]
    table[~since_start.between(3.0, 4.5) & ~since_start.between(6.0, 7.5)].to_csv(logs / "run.csv", index=False)
    mapping = yaml.safe_load(CSV_MAPPING.read_text())
    mapping.pop("camera")
    (tmp_path / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    entries = [
        {
            "split": "train",
            "object": "prism_wood",
            "path": "logs/run.csv",
            "trial": k,
            "pose": {"x_mm": k, "y_mm": 0, "theta_deg": 0},
        }
        for k in range(3)
    ]
    recordings = tmp_path / "recordings.yaml"
    recordings.write_text(yaml.safe_dump({"name": "csvlab", "objects_file": str(OBJECTS_FILE), "sequences": entries}))
    import_csv(tmp_path / "mapping.yaml", recordings, tmp_path / "raw")
    shard = sequence_shard(tmp_path / "raw", "train", "prism_wood")
    durations = [
        pd.read_parquet(shard / f"train-prism_wood-{k:03d}" / "signals.parquet")["time_s"].iloc[-1] for k in range(3)
    ]
    assert np.allclose(durations, [3.0, 1.5, 1.5], atol=0.06), durations


def test_every_problem_of_a_mapping_and_a_bag_is_named_at_once(tmp_path):
    from xmodal.importers.rosmapping import load_rosbag_mapping

    def two_mistakes(mapping):
        mapping["topics"]["/ee_pose"]["feilds"] = {}
        mapping["image"]["type"] = "sensor_msgs/msg/PointCloud2"
        mapping["typestore"] = "ros9"

    path = edited_mapping(tmp_path, two_mistakes)
    with pytest.raises(InputError) as err:
        load_rosbag_mapping(path)
    message = str(err.value)
    assert message.startswith(f"{path}: 3 problems: (1) ") and "feilds" in message and "image.type" in message
    assert "typestore must be one of" in message
    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=1.0)
    for topic in ("/tactile/forces", "/mic/rms"):
        topics.pop(topic)
    bag = write_bag(tmp_path / "rec", topics, False)
    message = expect_import_error(tmp_path, bag, ["2 problems", "'/tactile/forces'", "'/mic/rms'"])
    assert message.count("is not in the bag") == 2
    # field problems found while reading: every topic is read to its end, and each is named
    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=1.0)
    for topic, size in (("/tactile/forces", 12), ("/mic/rms", 3)):
        for _, msg in topics[topic][1][5:]:
            msg.data = msg.data[:size] if size < len(msg.data) else np.resize(msg.data, size)
    bag = write_bag(tmp_path / "rec2", topics, False)
    expect_import_error(
        tmp_path,
        bag,
        ["2 problems", "'/tactile/forces'", "holds 12 values, the mapping lists 16", "'/mic/rms'", "holds 3 values"],
    )


def test_a_wrong_field_beside_a_selection_is_named_without_a_false_absence(tmp_path):
    """/tf holds the pair in every other message; a wrong field of the same topic is the only problem
    named (not "no transform in any of its messages"), together with a stamp problem of another topic."""

    def wrong_field_and_stamp(mapping):
        with_joints_and_tf({**ELEMENTS, "tool_y": "transforms[base>tool0].transform.translation.q"})(mapping)
        mapping["topics"]["/mic/rms"]["stamp"] = "header"  # Float32MultiArray has no header

    bag = write_bag(tmp_path / "rec", joints_and_tf(False), False)
    message = expect_import_error(
        tmp_path,
        bag,
        ["2 problems", "'/tf'", "has no field 'q'", "'/mic/rms'", "no header"],
        edited_mapping(tmp_path, wrong_field_and_stamp),
    )
    assert "in any of its messages" not in message


def test_a_pause_shorter_than_the_gap_check_is_refused(tmp_path):
    from xmodal.importers.rosmapping import load_rosbag_mapping

    def short_pause(mapping):
        mapping["pause_s"] = 0.05

    path = edited_mapping(tmp_path, short_pause)
    with pytest.raises(InputError, match=r"pause_s \(0\.05\) must be at least max_gap_s \(0\.1\)"):
        load_rosbag_mapping(path)


def test_the_cli_ends_quietly_when_its_reader_stops(tmp_path):
    """`xmodal inspect LOG | head`: a closed pipe ends the command with 141 and no traceback, also when
    stdout is buffered (as it is without PYTHONUNBUFFERED)."""
    import os

    bag = write_bag(tmp_path / "rec", Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood")), False)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    child = subprocess.Popen(
        [sys.executable, "-m", "xmodal.cli", "inspect", str(bag)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
    )
    child.stdout.close()  # the reader is gone before the first line
    _, err = child.communicate(timeout=120)
    assert child.returncode == 141 and b"Traceback" not in err and b"BrokenPipe" not in err, err


def test_a_quaternion_from_four_scalar_fields_equals_the_quaternion_field(tmp_path):
    from xmodal.importers import import_rosbag

    def as_scalars(mapping):
        feed = mapping["topics"]["/ee_pose"]["quaternion"]
        feed["fields"] = [f"pose.orientation.{c}" for c in "xyzw"]
        del feed["field"]

    bag = write_bag(tmp_path / "rec", Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood")), False)
    import_rosbag(edited_mapping(tmp_path, as_scalars), one_recording(tmp_path, bag), tmp_path / "raw")
    check_recording(sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000", 0, "prism_wood")


def test_duplicate_yaml_keys_fail(tmp_path):
    from xmodal.importers.csv import load_csv_mapping

    path = tmp_path / "mapping.yaml"
    path.write_text(CSV_MAPPING.read_text().replace("  ft_fy: fy\n", "  ft_fy: fy\n  ft_fy: fz\n"))
    with pytest.raises(InputError, match="duplicate key 'ft_fy'"):
        load_csv_mapping(path)


def test_output_folder_is_never_an_input_or_a_stranger(tmp_path):
    from xmodal.importers import import_rosbag

    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=1.0)
    bag = write_bag(tmp_path / "rec", topics, ros1=False)
    recordings = one_recording(tmp_path, bag)
    with pytest.raises(InputError, match="holds the input"):
        import_rosbag(ROS_MAPPING, recordings, tmp_path)
    with pytest.raises(InputError, match="inside the input"):
        import_rosbag(ROS_MAPPING, recordings, bag / "raw")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("keep me")
    with pytest.raises(InputError, match="not a raw dataset"):
        import_rosbag(ROS_MAPPING, recordings, tmp_path / "other")
    assert (tmp_path / "other" / "notes.txt").read_text() == "keep me"


def test_cli_reports_a_bad_bag_and_exits_1(tmp_path):
    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=1.0)
    topics.pop("/tactile/forces")
    bag = write_bag(tmp_path / "rec", topics, ros1=False)
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "xmodal.cli",
            "import-rosbag",
            "--mapping",
            str(ROS_MAPPING),
            "--recordings",
            str(one_recording(tmp_path, bag)),
            "--out",
            str(tmp_path / "raw"),
        ],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 1
    assert "xmodal: bad input:" in result.stderr and "'/tactile/forces'" in result.stderr and str(bag) in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "raw").exists()


@pytest.mark.slow
def test_the_whole_dag_runs_on_imported_bags(imported, tmp_path):
    """data.source path on the imported ROS 1 + ROS 2 dataset: every rule of `all`, quick settings."""
    _, out = imported
    workdir = copy_workflow(tmp_path / "wf")
    lab = tmp_path / "lab.yaml"
    lab.write_text(
        yaml.safe_dump(
            {
                "dataset": "lab",
                "data": {
                    "source": "path",
                    "path": str(out),
                    "objects": ["prism_wood", "sphere_small", "u_sphere_medium"],
                },
                "learning": {
                    "strategies": ["head", "none"]
                },  # transfer and baseline; the other strategies add nothing here
            }
        )
    )
    before = tree_digest(out)
    result = snakemake(workdir, "--cores", "2", "all", "--configfile", "config/quick.yaml", str(lab))
    assert result.returncode == 0, result.stderr[-4000:]
    assert tree_digest(out) == before  # the user's folder is only read
    results = workdir / "results/lab/reproduction"
    assert (results / "evaluation/summary.json").is_file() and (
        results / "figures/latent_pca.png"
    ).stat().st_size > 10_000
    online = pd.read_csv(results / "online/errors.csv")
    assert set(online["output"]) == {"raw", "lowpass", "tracked"}
    assert not (workdir / "data/raw").exists() and not (workdir / "results/lab/label_audit").exists()


def force_torque_and_pose(mapping: dict) -> None:
    """The example mapping edited down to a camera-free rig with force/torque and pose only."""
    for key in ("camera", "image"):
        mapping.pop(key)
    for topic in ("/tactile/forces", "/mic/rms"):
        mapping["topics"].pop(topic)


def camera_free_inputs(tmp_path: Path) -> tuple[Path, Path]:
    """The example bags through a mapping with force/torque and pose only, no camera; the recordings
    labelled by tables instead: every other one by the object's pose over time (on the bag's clock),
    the rest by a fixed pose. No snapshots."""

    mapping = edited_mapping(tmp_path, force_torque_and_pose)
    recordings = write_example_inputs(tmp_path / "lab")
    spec = yaml.safe_load(recordings.read_text())
    spec.pop("snapshots")
    objects = load_objects(OBJECTS_FILE)
    for k, entry in enumerate(spec["sequences"]):
        if k % 2 == 0:
            t = np.arange(0.0, SECONDS + 1e-9, 0.1)
            pose = np.array([object_pose(s, k % 3) for s in t])
            table = pd.DataFrame({"time_s": T0_NS / 1e9 + t, "x_mm": pose[:, 0], "y_mm": pose[:, 1]})
            table["theta_deg"] = pose[:, 2]
            entry["labels"] = f"labels_{k}.csv"
            table.to_csv(recordings.parent / entry["labels"], index=False)
        else:
            sphere = objects.get(entry["object"]).is_sphere
            entry["pose"] = {"x_mm": 5.0, "y_mm": -3.0, **({} if sphere else {"theta_deg": 30.0})}
    recordings.write_text(yaml.safe_dump(spec, sort_keys=False))
    return mapping, recordings


@pytest.mark.slow
def test_a_camera_free_rig_with_labels_from_tables_runs_the_whole_dag(tmp_path):
    """No camera, no tactile pads, no microphones: the import writes label tables, the DAG says that
    phase 1 and the transfer runs are left out, and trains and evaluates the baseline and references."""
    from xmodal.cli import main

    mapping, recordings = camera_free_inputs(tmp_path)
    out = tmp_path / "raw"
    assert main(["import-rosbag", "--mapping", str(mapping), "--recordings", str(recordings), "--out", str(out)]) == 0
    meta = read_metadata(out / "dataset.yaml")
    assert meta.camera is None and len(meta.channel_names) == 12 and not (out / "snapshots").exists()
    rec = sequence_shard(out, "train", "prism_wood")
    assert sorted(p.name for p in (rec / "train-prism_wood-000").iterdir()) == ["labels.csv", "signals.parquet"]
    workdir = copy_workflow(tmp_path / "wf")
    lab = tmp_path / "lab.yaml"
    data = {"source": "path", "path": str(out), "objects": ["prism_wood", "sphere_small", "u_sphere_medium"]}
    lab.write_text(yaml.safe_dump({"dataset": "lab", "data": data}))
    before = tree_digest(out)
    result = snakemake(workdir, "--cores", "2", "all", "--configfile", "config/quick.yaml", str(lab))
    assert result.returncode == 0, result.stderr[-4000:]
    assert "phase 1 and the runs ['distill', 'gru_distill', 'gru_head', 'head', 'init_state']" in result.stderr
    assert tree_digest(out) == before
    # the pose over time, moved onto the recording's clock (the span starts with the pose topic)
    labels = pd.read_parquet(workdir / "data/interim/lab/labels/train/prism_wood.parquet")
    first = labels[labels["recording"] == "train-prism_wood-000"]
    truth = np.array([object_pose(TIMING["/ee_pose"][1] + s, 0) for s in first["time_s"]])
    assert np.allclose(first[["x_mm", "y_mm"]], truth[:, :2], atol=1e-6)
    fixed = labels[labels["recording"] == "train-prism_wood-001"]
    assert (fixed["x_mm"] == 5.0).all() and (fixed["theta_deg"] == 30.0).all()
    results = workdir / "results/lab/reproduction"
    overall = pd.read_csv(results / "evaluation/overall.csv")
    assert set(overall["model"]) == {"baseline (none)", "GRU reference (none)", "ExtraTrees reference", CONSTANT}
    assert not (workdir / "results/lab/phase1").exists() and not (results / "figures/latent_pca.png").exists()


def quaternions(yaws=None, rolls=None):
    n = len(yaws if yaws is not None else rolls)
    yaws = np.zeros(n) if yaws is None else yaws
    rolls = np.zeros(n) if rolls is None else rolls
    return Rotation.from_euler("ZYX", np.column_stack([yaws, np.zeros(n), rolls]), degrees=True).as_quat()


def angle_series(quats, centre=(0.0, 0.0, 0.0), rate_hz=10.0):
    from xmodal.importers.mapping import Feed
    from xmodal.importers.series import Series

    feed = Feed("quaternion", "orientation", ("yaw_deg", "pitch_deg", "roll_deg"), centre_deg=centre)
    times = np.arange(len(quats)) / rate_hz
    return Series(Path("log.bag"), "topic '/pose'", times, feed.finish(quats), feed.channels, feed.turn_centres())


def test_angles_agree_across_recordings_that_start_either_side_of_180():
    from xmodal.importers.series import recentre

    up, down = np.linspace(178.0, 186.0, 20), np.linspace(183.0, 175.0, 20)
    for rolls in (up, down):
        roll = recentre(angle_series(quaternions(rolls=rolls), (0.0, 0.0, 180.0))).values[:, 2]
        np.testing.assert_allclose(roll, rolls, atol=1e-6)  # continuous and on the same side, whatever the start
    assert recentre(angle_series(quaternions(rolls=up))).values[:, 2].max() < 0  # default centre: the turn nearest 0


def test_each_recording_cut_from_a_log_is_recentred_on_its_own():
    """Issue 'real logs, second pass', item 2: a log whose heading turns several times (a Vicon bag)
    was unwrapped and recentred as a whole, so a span late in it kept a median of -367.6 deg."""
    from types import SimpleNamespace

    from xmodal.importers.series import cut_log

    yaws = np.linspace(0.0, -1100.0, 600)  # three turns over 60 s at 10 Hz
    log = [angle_series(quaternions(yaws=yaws))]
    rig = SimpleNamespace(pause_s=1.0, max_gap_s=0.5)
    for span in ((0.0, 10.0), (40.0, 50.0), (50.0, 60.0)):
        yaw = cut_log(log, span, None, rig, Path("log.bag"))[0].values[:, 0]
        assert -180.0 <= np.median(yaw) <= 180.0, span
        assert np.abs(np.diff(yaw)).max() < 5.0  # still continuous inside the recording
    late = cut_log(log, (40.0, 50.0), None, rig, Path("log.bag"))[0].values[:, 0]
    np.testing.assert_allclose(late, yaws[400:500] + 720.0, atol=1e-6)  # whole turns removed, nothing else


def test_a_tool_rotation_takes_a_log_out_of_gimbal_lock():
    """Issue 'real logs, second pass', item 4: a pose log pitched near 90 deg was refused with no
    remedy inside the mapping."""
    from xmodal.importers.mapping import Feed

    rng = np.random.default_rng(0)
    n = 200
    ypr = np.column_stack([rng.uniform(-20, 20, n), 86.0 + rng.uniform(-3, 3, n), np.zeros(n)])
    logged = Rotation.from_euler("ZYX", ypr, degrees=True).as_quat()
    channels = ("yaw_deg", "pitch_deg", "roll_deg")
    with pytest.raises(ValueError, match=r"gimbal lock.*tool_rotation_deg, e\.g\. \[0, -90, 0\]"):
        Feed("quaternion", "orientation", channels).finish(logged)
    angles = Feed("quaternion", "orientation", channels, tool_rotation_deg=(0.0, -90.0, 0.0)).finish(logged)
    np.testing.assert_allclose(angles[:, 1], ypr[:, 1] - 90.0, atol=1e-6)  # pitch now near -4 deg
    np.testing.assert_allclose(angles[:, 0], ypr[:, 0], atol=1e-6)


def test_a_mapping_names_the_tool_rotation_it_reads(tmp_path):
    from xmodal.importers.csv import parse_quaternion

    block = {"columns": ["qx", "qy", "qz", "qw"], "channels": ["yaw_deg", "pitch_deg", "roll_deg"]}
    assert parse_quaternion(tmp_path / "m.yaml", {**block, "tool_rotation_deg": [0, -90, 0]}).tool_rotation_deg == (
        0.0,
        -90.0,
        0.0,
    )
    with pytest.raises(InputError, match="quaternion.tool_rotation_deg must be"):
        parse_quaternion(tmp_path / "m.yaml", {**block, "tool_rotation_deg": [90]})


@pytest.mark.parametrize("where", ["object id", "recording name"])
def test_a_name_cannot_write_outside_the_output_folder(tmp_path, where):
    """An object id or recording name like ../../x is refused before anything is written."""
    from xmodal.importers import import_rosbag

    (tmp_path / "lab").mkdir()
    prism = load_objects(OBJECTS_FILE).get("prism_wood")
    bag = write_bag(tmp_path / "lab/run.bag", Messages(True).recording(prism, 2.0, 0), True)
    objects = yaml.safe_load(OBJECTS_FILE.read_text())
    entry = {"split": "train", "object": "prism_wood", "path": str(bag)}
    if where == "object id":
        objects["objects"][0]["id"] = entry["object"] = "../../../escaped"
    else:
        entry["name"] = "../../escaped"
    (tmp_path / "objects.yaml").write_text(yaml.safe_dump(objects))
    recordings = tmp_path / "recordings.yaml"
    recordings.write_text(yaml.safe_dump({"name": "lab", "objects_file": "objects.yaml", "sequences": [entry]}))
    with pytest.raises(InputError, match="may hold only"):
        import_rosbag(ROS_MAPPING, recordings, tmp_path / "out/raw")
    assert not list(tmp_path.rglob("escaped*")) and not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("part", "other", "shared"),
    [
        (([0.0, 5.0], None), ([5.0, 9.0], None), False),  # contiguous: a span holds its start, not its end
        (([0.0, 5.1], None), ([5.0, 9.0], None), True),
        ((None, 1), (None, 2), False),
        ((None, 1), (None, 1), True),
        ((None, None), ([0.0, 1.0], None), True),
        (([0.0, 1.0], None), (None, 0), True),
    ],
)
def test_a_log_in_two_splits_warns_only_where_the_parts_may_share_samples(part, other, shared):
    from xmodal.importers.recordings import overlap

    assert overlap(part, other) is shared


def test_inspect_lists_a_topic_whose_messages_it_cannot_read_without_its_elements(tmp_path):
    """A JointState topic with damaged messages, beside a readable topic: inspect lists both."""
    from rosbags.rosbag2 import Writer

    from xmodal.importers.inspect import inspect_log

    store = get_typestore(Stores.ROS2_HUMBLE)
    with Writer(tmp_path / "rec", version=8) as writer:
        joints = writer.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=store)
        other = writer.add_connection("/other", "std_msgs/msg/Float64", typestore=store)
        value = store.serialize_cdr(store.types["std_msgs/msg/Float64"](1.0), "std_msgs/msg/Float64")
        for k in range(5):
            writer.write(joints, T0_NS + k * 10**9, b"\x00\x01\x00\x00\x05\x00")  # cut off after 2 bytes of data
            writer.write(other, T0_NS + k * 10**9, value)
    table = inspect_log(tmp_path / "rec").set_index("topic")
    assert list(table["messages"]) == [5, 5] and table.loc["/joint_states", "elements"] == ""


def series_at(times: list[float]):
    from xmodal.importers.series import Series

    t = np.array(times)
    return Series(Path("log"), "topic 'a'", t, t[:, None], ("a",))


def test_sources_that_restart_microseconds_apart_keep_their_first_samples():
    """Issue 'real logs, second pass', item 3: ROS 2 Int32 trials whose force and position topics
    restart a few microseconds apart lost the earlier one's first sample to the later restart."""
    from xmodal.importers.series import Series, trial_spans

    def source(name, shift):
        first = np.arange(0.0, 2.0, 0.1) + shift
        second = np.arange(5.0, 7.0, 0.1) + shift
        times = np.concatenate([first, second])
        return Series(Path("log"), name, times, np.zeros((len(times), 1)), (name,))

    force, position = source("force", 0.0), source("position", 3e-6)
    (a0, a1), (b0, b1) = trial_spans([force, position], pause_s=1.0)
    assert a0 == pytest.approx(0.0) and a1 == pytest.approx(1.9 + 3e-6)  # the later source's last sample too
    assert b0 == pytest.approx(5.0) and b1 == pytest.approx(6.9 + 3e-6)  # the earlier source's first sample too


def test_a_span_holds_its_start_not_its_end_and_a_trial_holds_its_last_sample():
    from xmodal.importers.mapping import Rig
    from xmodal.importers.series import cut_log, within

    log = series_at([0.0, 0.5, 1.0, 1.5, 2.0, 5.0, 5.5, 6.0])  # a pause from 2 to 5 s
    assert list(within(log, (0.5, 1.5)).times) == [0.5, 1.0]
    rig = Rig(50.0, 10.0, None, {"inner_mm": [1, 1, 1]}, max_gap_s=0.6, pause_s=1.0, channels=())
    assert list(cut_log([log], None, 0, rig, Path("log"))[0].times) == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert list(cut_log([log], None, 1, rig, Path("log"))[0].times) == [5.0, 5.5, 6.0]
    with pytest.raises(InputError, match=r"timestamps out of order: sample 3"):
        cut_log([series_at([0.0, 0.5, 1.0, 0.2, 3.0, 3.5])], None, 1, rig, Path("log"))


def test_span_s_counts_on_the_bags_receive_clock_when_header_stamps_run_on_another(tmp_path):
    """Issue 'real logs, second pass', item 3: a pose estimator stamping its headers a year before the
    bag's clock. span_s, read off `xmodal inspect` (receive times), selected nothing; now a span counts
    on the receive clock for every topic, and the samples keep their header stamps."""
    from xmodal.importers import import_rosbag
    from xmodal.importers.inspect import inspect_log

    year_ns = 365 * 86_400 * 10**9
    topics = Messages(False).recording(load_objects(OBJECTS_FILE).get("prism_wood"), seconds=4.0)
    for topic in ("/ft_sensor/wrench", "/ee_pose"):
        for _, msg in topics[topic][1]:
            msg.header.stamp.sec -= year_ns // 10**9
    for topic in ("/tactile/forces", "/mic/rms", "/camera/top/image_raw"):
        topics.pop(topic)
    bag = write_bag(tmp_path / "rec", topics, False)
    listed = inspect_log(bag).set_index("topic")
    assert listed.loc["/ee_pose", "first_s"] >= 0 and listed.loc["/ee_pose", "last_s"] < 4.1  # receive clock

    mapping = edited_mapping(tmp_path, force_torque_and_pose)
    recordings = one_recording(tmp_path, bag)
    spec = yaml.safe_load(recordings.read_text())
    pose = {"x_mm": 5.0, "y_mm": -3.0, "theta_deg": 30.0}
    spec["sequences"] = [{**spec["sequences"][0], "span_s": [1.0, 3.0], "pose": pose}]
    recordings.write_text(yaml.safe_dump(spec))
    import_rosbag(mapping, recordings, tmp_path / "raw")
    rec = sequence_shard(tmp_path / "raw", "train", "prism_wood") / "train-prism_wood-000"
    signals = pd.read_parquet(rec / "signals.parquet")
    # the span's first message received at or after 1 s was stamped 3 ms before it: the signals start there
    assert abs(first_sample_s(signals) - (1.0 - LATENCY_NS / 1e9)) < 0.021
    assert abs(signals["time_s"].iloc[-1] - 2.0) < 0.05


def test_a_span_and_a_trial_select_on_the_span_clock_not_on_the_stamps():
    from xmodal.importers.mapping import Rig
    from xmodal.importers.series import Series, cut_log

    receive = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 5.0, 5.5, 6.0])  # a pause from 2 to 5 s on the bag's clock
    stamps = receive - 3.2e7  # header stamps on another clock, a year before
    log = Series(Path("log"), "topic 'a'", stamps, receive[:, None], ("a",), None, receive)
    rig = Rig(50.0, 10.0, None, {"inner_mm": [1, 1, 1]}, max_gap_s=0.6, pause_s=1.0, channels=())
    spanned = cut_log([log], (0.5, 1.6), None, rig, Path("log"))[0]
    assert list(spanned.values[:, 0]) == [0.5, 1.0, 1.5] and list(spanned.times) == list(stamps[1:4])
    assert list(cut_log([log], None, 1, rig, Path("log"))[0].values[:, 0]) == [5.0, 5.5, 6.0]
    with pytest.raises(InputError, match=r"holds 0 sample\(s\); the source runs 0\.000-6\.000 s"):
        cut_log([log], (7.0, 8.0), None, rig, Path("log"))
