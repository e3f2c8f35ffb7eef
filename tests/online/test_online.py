"""Online recognition: the paper's low-pass filter, the tracker, streaming = batch, bad samples."""

import numpy as np
import pytest
import torch

from helpers.metadata import small_metadata
from xmodal.core import targets as tg
from xmodal.core.channels import CHANNEL_NAMES
from xmodal.core.errors import InputError
from xmodal.core.targets import TARGETS
from xmodal.ingest.scaling import normalise
from xmodal.learn.model_file import HapticModelInfo, save_haptic
from xmodal.learn.models.haptic import HapticLSTM
from xmodal.online.filters import LowPass, ShapeFilter, Tracker
from xmodal.online.recogniser import Recognizer
from xmodal.raw.metadata import read_metadata


def save_model(path, meta, window: dict, scalers_path) -> None:
    """An untrained phase-2 model file that records what it needs, like one train_haptic writes."""
    torch.manual_seed(0)
    info = HapticModelInfo.describe("none", window, meta, CHANNEL_NAMES, TARGETS, scalers_path)
    save_haptic(path, HapticLSTM().state_dict(), {"encoder_hidden": 128, "hidden": 15}, 30, info)


META = small_metadata()
VALUES = META.shape_values


def test_lowpass_matches_the_papers_equation_by_hand():
    f = LowPass()
    outputs = [float(f(np.array([v]))[0]) for v in (10.0, 0.0, 0.0, 20.0)]
    # t0: past filled with 10 -> 10; t1: .4*0 + .3*10 + .2*10 + .1*10 = 6
    # t2: .4*0 + .3*6 + .2*10 + .1*10 = 4.8; t3: .4*20 + .3*4.8 + .2*6 + .1*10 = 11.64
    assert outputs == pytest.approx([10.0, 6.0, 4.8, 11.64])


def test_tracker_converges_on_a_constant_and_rejects_an_outlier():
    tracker = Tracker(VALUES)
    truth = np.array([12.0, -20.0, np.sin(np.radians(60)), np.cos(np.radians(60)), 0.35])
    rng = np.random.default_rng(0)
    for _ in range(60):
        out = tracker.step(truth + rng.normal(0, [8, 8, 0.2, 0.2, 0.05]))
    assert out["x_mm"] == pytest.approx(12.0, abs=5) and out["y_mm"] == pytest.approx(-20.0, abs=5)  # raw noise: 8 mm
    assert abs(out["theta_deg"] - 30.0) < 8 and out["shape_class"] == 1 and out["shape_probability"] > 0.9
    before = (out["x_mm"], out["y_mm"])
    jump = tracker.step(np.array([80.0, 60.0, -1.0, 0.0, 0.8]))  # one wild output
    assert not jump["position_accepted"] and not jump["orientation_accepted"]
    assert np.hypot(jump["x_mm"] - before[0], jump["y_mm"] - before[1]) < 2
    assert jump["shape_class"] == 1  # a single vote does not flip the sticky shape belief
    assert jump["x_std_mm"] > 0
    # a move that persists is a real move: the filter follows it after two rejections
    for _ in range(3):
        moved = tracker.step(np.array([-30.0, 40.0, truth[2], truth[3], 0.35]))
    assert moved["x_mm"] == pytest.approx(-30.0, abs=8) and moved["y_mm"] == pytest.approx(40.0, abs=8)


def test_shape_filter_moves_to_a_persistent_new_class():
    f = ShapeFilter(VALUES)
    for _ in range(5):
        f.step(0.2)
    for _ in range(10):
        belief = f.step(0.8)
    assert int(np.argmax(belief)) == 4


@pytest.fixture(scope="module")
def setup():
    torch.manual_seed(0)
    model = HapticLSTM().eval()
    rng = np.random.default_rng(1)
    raw = rng.normal(0, 1, (420, 30)).cumsum(0) * 0.1
    scalers = {
        "low": 0.2,
        "high": 0.8,
        "channels": {
            c: {"min": float(raw[:, i].min()), "max": float(raw[:, i].max())} for i, c in enumerate(CHANNEL_NAMES)
        },
    }
    model.set_input_scaling(torch.from_numpy(normalise(raw, scalers)).float()[None])
    return model, scalers, raw


def batch_predictions(model, scalers, raw, ends, window):
    x = torch.from_numpy(np.stack([normalise(raw[e - window + 1 : e + 1], scalers) for e in ends])).float()
    with torch.no_grad():
        return tg.from_model(model(x)["prediction"].numpy(), META.box_inner_mm)


def test_streaming_equals_batch_over_the_same_windows(setup):
    model, scalers, raw = setup
    rec = Recognizer(model, scalers, META, window=250)
    emitted = {}
    for k, sample in enumerate(raw):
        p = rec.push(k / 50, sample)
        if p is not None:
            emitted[k] = np.array([p.raw[c] for c in ("x_mm", "y_mm", "sin2t", "cos2t", "shape_label")])
    assert min(emitted) == 249 and all((k + 1) % 5 == 0 for k in emitted)  # 10 Hz after a full window
    ends = sorted(emitted)
    batch = batch_predictions(model, scalers, raw, ends, 250)
    assert np.allclose(np.stack([emitted[e] for e in ends]), batch, atol=1e-3)


def test_streaming_a_class_loss_model_equals_batch(setup):
    _, scalers, raw = setup
    torch.manual_seed(1)
    model = HapticLSTM(shape_values=sorted(VALUES)).eval()
    model.set_input_scaling(torch.from_numpy(normalise(raw, scalers)).float()[None])
    with torch.no_grad():
        model.head.bias[4:] = torch.tensor([0.0, 0.5, 0.0, 0.0, 0.0]) * 10  # a clear favourite class
    rec = Recognizer(model, scalers, META, window=250)
    emitted = {k: p for k, sample in enumerate(raw) if (p := rec.push(k / 50, sample)) is not None}
    ends = sorted(emitted)
    batch = batch_predictions(model, scalers, raw, ends, 250)
    stream = np.stack([[emitted[e].raw[c] for c in ("x_mm", "y_mm", "sin2t", "cos2t", "shape_label")] for e in ends])
    assert np.allclose(stream, batch, atol=1e-3) and set(stream[:, 4]) <= set(np.float32(sorted(VALUES)))


def test_streaming_a_model_of_some_channels_reads_them_by_name(setup):
    """A model of the force/torque channels only takes its 6 from a full 30-channel sample, by name,
    and equals the batch model on those columns."""
    _, scalers, raw = setup
    ft = [i for i, c in enumerate(CHANNEL_NAMES) if c.startswith("ft_")]
    names = [CHANNEL_NAMES[i] for i in ft]
    torch.manual_seed(2)
    model = HapticLSTM(n_channels=len(ft)).eval()
    model.set_input_scaling(torch.from_numpy(normalise(raw[:, ft], scalers, names)).float()[None])
    rec = Recognizer(model, scalers, META, window=100, channels=names)
    emitted = {}
    for k, sample in enumerate(raw):
        if (p := rec.push(k / 50, dict(zip(CHANNEL_NAMES, sample)))) is not None:
            emitted[k] = [p.raw[c] for c in ("x_mm", "y_mm", "sin2t", "cos2t", "shape_label")]
    ends = sorted(emitted)
    x = torch.from_numpy(np.stack([normalise(raw[e - 99 : e + 1, ft], scalers, names) for e in ends])).float()
    with torch.no_grad():
        batch = tg.from_model(model(x)["prediction"].numpy(), META.box_inner_mm)
    assert len(ends) > 10 and np.allclose(np.array([emitted[e] for e in ends]), batch, atol=1e-3)
    assert rec.push(1e3, {c: 0.0 for c in names[:-1]}) is None and rec.rejected == 1  # one of its channels missing


def test_online_recognition_refuses_a_reference_model(tmp_path):
    from xmodal.learn.models.reference import GRUReference
    from xmodal.online.recogniser import checked_model

    (tmp_path / "s").write_text("{}")
    info = HapticModelInfo.describe(
        "gru_none", {"length": 50, "stride": 5}, META, CHANNEL_NAMES, TARGETS, tmp_path / "s"
    )
    gru = GRUReference(30, 8, 15, sorted(VALUES))
    params = {"model": "gru", "units": 8, "hidden": 15, "shape_loss": "class"}
    save_haptic(tmp_path / "gru.pt", gru.state_dict(), params, 30, info)
    with pytest.raises(InputError, match="holds a GRUReference: online recognition runs the paper's LSTM"):
        checked_model(tmp_path / "gru.pt", tmp_path / "s", META)


def test_bad_samples_are_dropped_and_gaps_restart_the_window(setup):
    model, scalers, raw = setup
    rec = Recognizer(model, scalers, META, window=50)
    out = [rec.push(k / 50, raw[k]) for k in range(60)]
    assert sum(p is not None for p in out) == 3  # windows ending at samples 49, 54 and 59
    bad = dict(zip(CHANNEL_NAMES, raw[60]))
    bad["ft_fz"] = float("nan")
    assert rec.push(60 / 50, bad) is None
    missing = dict(zip(CHANNEL_NAMES, raw[60]))
    del missing["mic_2"]
    assert rec.push(60 / 50, missing) is None
    assert rec.push(59 / 50, raw[61]) is None  # time going backwards
    assert rec.rejected == 3
    # a 1 s gap: nothing until a full 50-sample window has come in again
    after = [rec.push(2.5 + k / 50, raw[k]) for k in range(60)]
    assert all(p is None for p in after[:49]) and after[49] is not None


def test_cli_replays_a_recording(tiny_raw, tmp_path):
    from xmodal.cli import main
    from xmodal.ingest.scaling import fit_scalers
    from xmodal.ingest.signals import ingest_shard
    from xmodal.raw.format import sequence_shard
    from xmodal.raw.metadata import read_metadata

    shard = sequence_shard(tiny_raw, "train", "prism_wood")
    ingest_shard(shard, read_metadata(tiny_raw / "dataset.yaml"), tmp_path / "s.parquet", 50)
    fit_scalers([tmp_path / "s.parquet"], tmp_path / "scalers.json", 0.2, 0.8)
    meta = read_metadata(tiny_raw / "dataset.yaml")
    save_model(tmp_path / "model.pt", meta, {"length": 100, "stride": 50}, tmp_path / "scalers.json")
    recording = next(shard.iterdir())
    args = [
        "online",
        "--model",
        str(tmp_path / "model.pt"),
        "--recording",
        str(recording),
        "--metadata",
        str(tiny_raw / "dataset.yaml"),
        "--scalers",
        str(tmp_path / "scalers.json"),
        "--out",
        str(tmp_path / "p.csv"),
    ]
    assert main(args) == 0
    import pandas as pd

    table = pd.read_csv(tmp_path / "p.csv")
    assert len(table) == (300 - 100) // 5 + 1
    assert {"raw_x_mm", "lowpass_x_mm", "tracked_x_mm", "tracked_shape_probability"} <= set(table.columns)
    # a recording that is not there is a clear error, not a traceback
    assert main([*args[:4], str(tmp_path / "missing"), *args[5:]]) == 1


def test_live_runs_the_twin_in_real_time(tmp_path):
    import time

    from helpers.workflow import REPO
    from xmodal.cli import main
    from xmodal.raw.objects import load_objects  # noqa: F401 (the CLI loads the object set from the config)

    scalers = {"low": 0.2, "high": 0.8, "channels": {c: {"min": -50.0, "max": 900.0} for c in CHANNEL_NAMES}}
    (tmp_path / "scalers.json").write_text(__import__("json").dumps(scalers))
    meta = {
        "format_version": 1,
        "name": "live",
        "rate_hz": 50,
        "frame_rate_hz": 10,
        "channels": [],
        "objects": [],
        "shape_classes": META.shape_classes,
        "box": {"inner_mm": list(META.box_inner_mm)},
        "camera": {"width_px": 96, "height_px": 96, "fovy_deg": 30, "height_mm": 250},
    }
    import yaml

    from xmodal.core.channels import CHANNELS

    meta["channels"] = CHANNELS
    (tmp_path / "dataset.yaml").write_text(yaml.safe_dump(meta))
    save_model(
        tmp_path / "model.pt",
        read_metadata(tmp_path / "dataset.yaml"),
        {"length": 50, "stride": 5},
        tmp_path / "scalers.json",
    )
    start = time.perf_counter()
    code = main(
        [
            "online",
            "--live",
            "--seconds",
            "3",
            "--object",
            "sphere_small",
            "--config",
            str(REPO / "config/config.yaml"),
            "--model",
            str(tmp_path / "model.pt"),
            "--metadata",
            str(tmp_path / "dataset.yaml"),
            "--scalers",
            str(tmp_path / "scalers.json"),
            "--out",
            str(tmp_path / "live.csv"),
        ]
    )
    elapsed = time.perf_counter() - start
    assert code == 0 and elapsed >= 2.9  # paced by the simulated clock, not as fast as possible
    import pandas as pd

    table = pd.read_csv(tmp_path / "live.csv")
    assert len(table) == (150 - 50) // 5 + 1
    assert table["latency_s"].max() < 0.1  # every prediction within the 100 ms budget


def test_online_refuses_inputs_the_model_was_not_trained_for(tiny_raw, tmp_path, capsys):
    import json

    import yaml

    from xmodal.cli import main
    from xmodal.ingest.scaling import fit_scalers
    from xmodal.ingest.signals import ingest_shard
    from xmodal.raw.format import sequence_shard

    shard = sequence_shard(tiny_raw, "train", "prism_wood")
    meta = read_metadata(tiny_raw / "dataset.yaml")
    ingest_shard(shard, meta, tmp_path / "s.parquet", 50)
    fit_scalers([tmp_path / "s.parquet"], tmp_path / "scalers.json", 0.2, 0.8)
    save_model(tmp_path / "model.pt", meta, {"length": 100, "stride": 50}, tmp_path / "scalers.json")

    def online(model="model.pt", scalers="scalers.json", metadata=tiny_raw / "dataset.yaml") -> str:
        args = [
            "online",
            "--model",
            str(tmp_path / model),
            "--recording",
            str(next(shard.iterdir())),
            "--metadata",
            str(metadata),
            "--scalers",
            str(tmp_path / scalers),
            "--out",
            str(tmp_path / "p.csv"),
        ]
        assert main(args) == 1
        return capsys.readouterr().err

    other = json.loads((tmp_path / "scalers.json").read_text())
    other["channels"]["ft_fx"]["max"] += 1.0
    (tmp_path / "other.json").write_text(json.dumps(other))
    assert "not the ones the model was trained with" in online(scalers="other.json")
    fast = yaml.safe_load((tiny_raw / "dataset.yaml").read_text())
    fast["rate_hz"] = 100
    (tmp_path / "fast.yaml").write_text(yaml.safe_dump(fast))
    assert "the dataset is at 100 Hz, the model reads windows at 50.0 Hz" in online(metadata=tmp_path / "fast.yaml")
    torch.save(
        {"model": HapticLSTM().state_dict(), "params": {"encoder_hidden": 128, "hidden": 15}, "n_channels": 30},
        tmp_path / "old.pt",
    )
    assert "does not record its window" in online(model="old.pt")
    (tmp_path / "garbage.pt").write_bytes(b"not a model")
    assert "is not a phase-2 model file" in online(model="garbage.pt")
    assert "model file is missing" in online(model="absent.pt")
    assert "scalers file is missing" in online(scalers="absent.json")
    (tmp_path / "garbage.json").write_text("{not json")
    assert "is not a scalers file" in online(scalers="garbage.json")
    assert not (tmp_path / "p.csv").exists()


def test_online_refuses_a_window_longer_than_the_recording_and_inconsistent_model_files(tiny_raw, tmp_path, capsys):
    """Issue 24 (hidden bad inputs): a window longer than the recording used to print "0 predictions"
    and write an empty file; a model file recording a window of 0, or weights for another number of
    channels than it names, ended in a traceback naming no file."""
    from xmodal.cli import main
    from xmodal.ingest.scaling import fit_scalers
    from xmodal.ingest.signals import ingest_shard
    from xmodal.raw.format import sequence_shard

    shard = sequence_shard(tiny_raw, "train", "prism_wood")
    meta = read_metadata(tiny_raw / "dataset.yaml")
    ingest_shard(shard, meta, tmp_path / "s.parquet", 50)
    fit_scalers([tmp_path / "s.parquet"], tmp_path / "scalers.json", 0.2, 0.8)

    def online(model: str) -> str:
        args = ["online", "--model", str(tmp_path / model), "--recording", str(next(shard.iterdir()))]
        args += ["--metadata", str(tiny_raw / "dataset.yaml"), "--scalers", str(tmp_path / "scalers.json")]
        assert main([*args, "--out", str(tmp_path / "p.csv")]) == 1
        return capsys.readouterr().err

    save_model(tmp_path / "long.pt", meta, {"length": 400, "stride": 50}, tmp_path / "scalers.json")
    message = online("long.pt")
    assert "signals.parquet" in message and "holds 300 sample(s), fewer than the model's window of 400" in message
    save_model(tmp_path / "zero.pt", meta, {"length": 0, "stride": 50}, tmp_path / "scalers.json")
    assert "zero.pt" in (message := online("zero.pt")) and "window_length of 0 steps" in message
    info = HapticModelInfo.describe(
        "none", {"length": 100, "stride": 50}, meta, CHANNEL_NAMES[:29], TARGETS, tmp_path / "scalers.json"
    )
    save_haptic(tmp_path / "narrow.pt", HapticLSTM().state_dict(), {"encoder_hidden": 128, "hidden": 15}, 30, info)
    message = online("narrow.pt")
    assert "narrow.pt" in message and "its weights read 30 channel(s) but it records 29" in message
    assert not (tmp_path / "p.csv").exists()
