"""Phase 1, transfer and phase 2 on tiny synthetic data: learning, transfer, determinism, resume."""

import copy
import json

import numpy as np
import pytest
import torch

from helpers.metadata import small_metadata
from xmodal.core.channels import CHANNEL_NAMES
from xmodal.core.errors import InputError
from xmodal.learn.experiments import check_experiments, resolve
from xmodal.learn.haptic import build_model, train_haptic
from xmodal.learn.loop import Interrupted
from xmodal.learn.models.haptic import EncoderGates, HapticLSTM, SigmoidLSTMRecurrence
from xmodal.learn.models.vision import VisionVAE, vae_loss
from xmodal.learn.runs import parse_run
from xmodal.learn.settings import HapticSettings
from xmodal.learn.transfer import MATCHING_LAYERS
from xmodal.learn.vision import load_vision, train_vision

META = small_metadata({"a": "box", "b": "sphere"})
SHAPE_VALUES = sorted(META.shape_values)
P1 = {
    "alpha": 0.25,
    "beta": 0.5,
    "latent_dim": 15,
    "epochs": 6,
    "patience": None,
    "batch_size": 8,
    "lr": 1e-3,
    "val_fraction": 0.2,
    "seed": 0,
    "threads": 1,
    "checkpoint_every": 1,
}
P2 = {
    "model": "lstm",
    "shape_loss": "regression",
    "channels": "all",
    "epochs": 6,
    "min_epochs": 0,
    "patience": None,
    "batch_size": 8,
    "lr": 3e-3,
    "loss_balance": "none",
    "encoder_hidden": 128,
    "hidden": 15,
    "val_sequences_per_object": 1,
    "distill_weight": 1.0,
    "curve_every": 1,
    "threads": 1,
}
ARCH = HapticSettings.parse(P2).architecture


def targets(rng, n, objects):
    theta = rng.uniform(0, np.pi, n)
    y = np.stack(
        [
            rng.uniform(-30, 30, n),
            rng.uniform(-40, 40, n),
            np.sin(2 * theta),
            np.cos(2 * theta),
            np.where(objects == "a", 0.2, 0.8),
        ],
        axis=1,
    )
    y[objects == "b", 2:4] = 0
    return y.astype(np.float32)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny_learning")
    rng = np.random.default_rng(0)
    for split, n in (("train", 24), ("test", 8)):
        objects = np.array(["a", "b"] * (n // 2))
        y = targets(rng, n, objects)
        images = rng.integers(0, 255, (n, 32, 32, 3), dtype=np.uint8)
        images[..., 2] = np.where(objects == "a", 40, 220)[:, None, None]  # learnable from the image
        np.savez(root / f"snap_{split}.npz", images=images, y=y, object=objects)
        recordings = np.array([f"{o}-{i // 2 % 3}" for i, o in enumerate(objects)])
        x = rng.uniform(0.2, 0.8, (n, 20, 30)).astype(np.float32)
        x[:, :, 0] += np.where(objects == "a", -0.1, 0.1)[:, None]
        np.savez(
            root / f"win_{split}.npz",
            X=x,
            y=y,
            object=objects,
            recording=recordings,
            end_step=np.arange(n) + 19,
            targets=np.array(["x_mm", "y_mm", "sin2t", "cos2t", "shape_label"]),
            channels=np.array(CHANNEL_NAMES),
        )
    (root / "scalers.json").write_text(
        json.dumps({"low": 0.2, "high": 0.8, "channels": {c: {"min": 0, "max": 1} for c in CHANNEL_NAMES}})
    )
    return root


def outputs(directory, names):
    directory.mkdir(parents=True, exist_ok=True)
    return {n: str(directory / (n + (".npz" if n == "latents" else ""))) for n in names}


P1_OUT = ["model", "history", "metrics", "latents", "checkpoint"]
P2_OUT = ["model", "history", "metrics", "predictions", "checkpoint"]


def phase1(tiny, out_dir, **over):
    return train_vision(tiny / "snap_train.npz", tiny / "snap_test.npz", META, {**P1, **over}, outputs(out_dir, P1_OUT))


def fake_transfer(tiny, tmp_path):
    out = outputs(tmp_path / "p1", P1_OUT)
    train_vision(tiny / "snap_train.npz", tiny / "snap_test.npz", META, {**P1, "epochs": 1}, out)
    vision = load_vision(out["model"])
    state = {k: v for k, v in vision.state_dict().items() if k in set(MATCHING_LAYERS.values())}
    latents = {s: torch.rand(len(np.load(tiny / f"win_{s}.npz")["y"]), 15) for s in ("train", "test")}
    path = tmp_path / "transfer.pt"
    torch.save({"state": state, "latent_dim": 15, "latent_end": latents, "latent_start": latents}, path)
    return path, vision


def phase2(tiny, out_dir, strategy="none", transfer=None, seeds=(0,), **over):
    """Train phase 2 for `seeds` in one batched run; the metrics of the first seed, or all if several."""
    metrics = phase2_seeds(tiny, out_dir, strategy, transfer, seeds, **over)
    return metrics[0] if len(seeds) == 1 else metrics


def phase2_seeds(tiny, out_dir, strategy, transfer, seeds, stop_after=None, **over):
    windows = {s: str(tiny / f"win_{s}.npz") for s in ("train", "test")}
    outs = (
        [outputs(out_dir / f"seed{seed}", P2_OUT[:-1]) for seed in seeds]
        if len(seeds) > 1
        else [outputs(out_dir, P2_OUT[:-1])]
    )
    return train_haptic(
        windows,
        [transfer] * len(seeds),
        strategy,
        META,
        {**(GRU if over.get("model") == "gru" else P2), **over},
        list(seeds),
        outs,
        checkpoint=out_dir / "checkpoint",
        stop_after=stop_after,
        **described(tiny),
    )


def described(tiny) -> dict:
    """What a phase-2 model file records beside its weights: the window and the scalers."""
    return {"window": {"length": 20, "stride": 1}, "scalers": tiny / "scalers.json"}


def test_vision_vae_shapes_and_loss():
    model = VisionVAE(image_size=96)
    out = model(torch.rand(4, 3, 96, 96))
    assert out["reconstruction"].shape == (4, 3, 96, 96) and out["prediction"].shape == (4, 5)
    assert out["features"].min() >= 0 and out["features"].max() <= 1  # the sigmoid layer
    assert model.fc1.in_features == 4608 and model.fc3.out_features == 15
    losses = vae_loss(out, torch.rand(4, 3, 96, 96), torch.rand(4, 5), 0.25, 0.5)
    assert torch.isclose(losses["loss"], 0.25 * losses["kl"] + 0.5 * losses["reconstruction"] + losses["prediction"])


def test_fast_recurrence_and_encoder_match_autograd_and_the_plain_loop():
    torch.manual_seed(0)
    k, steps, n, hid = 2, 6, 3, 2

    def leaf(*shape):
        return torch.randn(*shape, dtype=torch.double, requires_grad=True)

    recurrence = (leaf(k, steps, n, 4 * hid), leaf(k, 4 * hid, hid), leaf(k, n, hid), leaf(k, n, hid))
    assert torch.autograd.gradcheck(SigmoidLSTMRecurrence.apply, recurrence)
    x = torch.randn(k, 300, 3, dtype=torch.double)  # more rows than one chunk
    encoder = (x, leaf(k, 4, 3), leaf(k, 4), leaf(k, hid, 4), leaf(k, hid), leaf(k, 4 * hid, hid), leaf(k, 4 * hid))
    assert torch.autograd.gradcheck(EncoderGates.apply, encoder, fast_mode=True)
    model = HapticLSTM().double()
    model.set_input_scaling(torch.rand(4, 12, 30, dtype=torch.double))
    x = torch.rand(4, 12, 30, dtype=torch.double)
    fast, plain = model(x)["prediction"], model.forward_reference(x)["prediction"]
    assert torch.allclose(fast, plain)


@pytest.mark.parametrize(
    "model, run",
    [
        (
            VisionVAE(image_size=32),
            lambda m: vae_loss(m(torch.rand(4, 3, 32, 32)), torch.rand(4, 3, 32, 32), torch.rand(4, 5), 0.25, 0.5)[
                "loss"
            ],
        ),
        (HapticLSTM(), lambda m: m(torch.rand(4, 10, 30))["prediction"].sum()),
    ],
)
def test_gradients_reach_every_trainable_layer(model, run):
    run(model).backward()
    for name, param in model.named_parameters():
        assert param.grad is not None and param.grad.abs().sum() > 0, name


def test_phase1_learns_and_is_deterministic(tiny, tmp_path):
    import pandas as pd

    first = phase1(tiny, tmp_path / "a")
    history = pd.read_csv(tmp_path / "a/history")
    assert history["train_loss"].iloc[-1] < history["train_loss"].iloc[0]
    assert phase1(tiny, tmp_path / "b") == first
    again = pd.read_csv(tmp_path / "b/history")
    pd.testing.assert_frame_equal(history.drop(columns="seconds"), again.drop(columns="seconds"))


def test_phase2_learns_and_is_deterministic(tiny, tmp_path):
    first = phase2(tiny, tmp_path / "a", epochs=8)
    import pandas as pd

    hist = pd.read_csv(tmp_path / "a/history")
    assert hist["train_prediction"].iloc[-1] < hist["train_prediction"].iloc[0]
    assert phase2(tiny, tmp_path / "b", epochs=8) == first


def test_the_nan_fill_of_new_tensors_changes_no_number(tiny, tmp_path, monkeypatch):
    """configure_torch turns off deterministic mode's NaN fill of new tensors for speed: a model that
    read memory it never wrote would then give other numbers, so with and without it must agree."""
    without_fill = phase1(tiny, tmp_path / "p1"), phase2(tiny, tmp_path / "p2", epochs=3)
    gru_without_fill = phase2(tiny, tmp_path / "g", "gru_none", **{**GRU_REGULARISED, "epochs": 3})
    assert not torch.utils.deterministic.fill_uninitialized_memory  # configure_torch turned it off
    monkeypatch.setattr("xmodal.learn.loop.FILL_UNINITIALIZED_MEMORY", True)
    assert (phase1(tiny, tmp_path / "p1f"), phase2(tiny, tmp_path / "p2f", epochs=3)) == without_fill
    assert phase2(tiny, tmp_path / "gf", "gru_none", **{**GRU_REGULARISED, "epochs": 3}) == gru_without_fill
    assert torch.utils.deterministic.fill_uninitialized_memory


def test_head_transfer_copies_the_intended_tensors(tiny, tmp_path):
    transfer, vision = fake_transfer(tiny, tmp_path)
    artifact = torch.load(transfer, weights_only=True)
    torch.manual_seed(0)
    proposed = build_model(30, ARCH, "head", artifact, SHAPE_VALUES)
    torch.manual_seed(0)
    baseline = build_model(30, ARCH, "none", artifact, SHAPE_VALUES)
    source = vision.state_dict()
    for dst, src in MATCHING_LAYERS.items():
        assert torch.equal(proposed.state_dict()[dst], source[src]), dst
        assert not torch.equal(baseline.state_dict()[dst], source[src]), dst
    # everything else is the same fresh initialisation
    for name, value in baseline.state_dict().items():
        if name not in MATCHING_LAYERS:
            assert torch.equal(proposed.state_dict()[name], value), name


def test_transfer_strategies_use_the_visual_latents(tiny, tmp_path):
    import pandas as pd

    transfer, _ = fake_transfer(tiny, tmp_path)
    runs = {s: phase2(tiny, tmp_path / s, s, transfer, epochs=2) for s in ("head", "distill", "init_state")}
    assert all(runs[s]["strategy"] == s for s in runs)
    # distill trains against the latents: its loss is recorded and the run differs from head
    assert "train_distill" in pd.read_csv(tmp_path / "distill/history").columns
    assert runs["distill"]["test"] != runs["head"]["test"]
    # init_state starts the LSTM from the latents: same weights and seed as head, other answers
    assert runs["init_state"]["test"] != runs["head"]["test"]


def test_resume_after_a_kill_gives_the_same_result(tiny, tmp_path):
    reference = phase2(tiny, tmp_path / "straight")
    with pytest.raises(Interrupted):
        phase2(tiny, tmp_path / "killed", stop_after=3)
    resumed = phase2(tiny, tmp_path / "killed")
    assert resumed.pop("resumed_at") == 3 and reference.pop("resumed_at") is None
    assert resumed == reference
    assert not (tmp_path / "killed/checkpoint").exists()  # a finished job leaves no checkpoint behind


def test_vision_resume_after_a_kill(tiny, tmp_path):
    reference = phase1(tiny, tmp_path / "straight")
    out = outputs(tmp_path / "killed", P1_OUT)
    with pytest.raises(Interrupted):
        train_vision(tiny / "snap_train.npz", tiny / "snap_test.npz", META, P1, out, stop_after=2)
    resumed = train_vision(tiny / "snap_train.npz", tiny / "snap_test.npz", META, P1, out)
    assert resumed.pop("resumed_at") == 2 and reference.pop("resumed_at") is None
    assert resumed == reference


def test_invalid_learning_settings_fail_before_training(config):
    with pytest.raises(InputError, match="unknown run 'warm'"):
        parse_run("warm")
    bad = json.loads(json.dumps(config))
    bad["experiments"] = {"small_latent": {"latent_dim": 10, "hidden": 15}}
    bad["reproduce"], bad["ablations"] = "small_latent", {}
    with pytest.raises(InputError, match=r"experiments\.small_latent.*does not fit"):
        check_experiments(bad)
    bad["experiments"] = {"baseline_only": {"latent_dim": 10, "hidden": 15, "strategies": ["none"]}}
    bad["reproduce"] = "baseline_only"
    check_experiments(bad)
    bad["ablations"] = {"alpha": ["nope"]}
    with pytest.raises(InputError, match=r"ablations\.alpha.*nope"):
        check_experiments(bad)  # no transfer, no constraint


def test_experiments_share_phase1_when_only_phase2_changes(config):
    cfg = json.loads(json.dumps(config))
    cfg["experiments"] = {"base": {}, "short": {"window_length": 100}, "kl0": {"alpha": 0}}
    base, short, kl0 = (resolve(cfg, n) for n in ("base", "short", "kl0"))
    assert base["phase1_key"] == short["phase1_key"] != kl0["phase1_key"]
    assert short["windows_key"] == "L100_S50"


def model_tensors(path):
    return torch.load(path, weights_only=True)["model"]


# Stacking K models changes where a tensor's vectorised loops end, so a few elementwise results
# (sigmoid, Adam's lerp) differ in the last bit between K = 1 and K > 1; the runs must agree on
# every epoch count and to this relative tolerance on every number.
BATCHED_RTOL = 1e-4


def assert_same_numbers(ours, theirs, rtol=BATCHED_RTOL):
    if isinstance(ours, dict):
        assert ours.keys() == theirs.keys()
        for key in ours:
            assert_same_numbers(ours[key], theirs[key], rtol)
    elif isinstance(ours, float):
        assert ours == pytest.approx(theirs, rel=rtol, abs=1e-9)
    else:
        assert ours == theirs


@pytest.mark.parametrize("strategy", ["none", "distill", "init_state"])
def test_seeds_trained_together_equal_each_seed_trained_alone(tiny, tmp_path, strategy):
    import pandas as pd

    transfer = None if strategy == "none" else fake_transfer(tiny, tmp_path)[0]
    over = {"epochs": 10, "patience": 2}  # early stops at different epochs leave the stack one by one
    together = phase2(tiny, tmp_path / "together", strategy, transfer, seeds=(0, 1, 2), **over)
    alone = [phase2(tiny, tmp_path / f"alone{seed}", strategy, transfer, seeds=(seed,), **over) for seed in (0, 1, 2)]
    assert len({m["epochs_run"] for m in together}) > 1, "the test should see models stop at different epochs"
    for seed, ours, theirs in zip((0, 1, 2), together, alone):
        assert_same_numbers(ours, theirs)
        folder, single = tmp_path / f"together/seed{seed}", tmp_path / f"alone{seed}"
        for name, value in model_tensors(folder / "model").items():
            torch.testing.assert_close(value, model_tensors(single / "model")[name], rtol=0, atol=1e-4)
        pd.testing.assert_frame_equal(
            pd.read_csv(folder / "history").drop(columns="seconds"),
            pd.read_csv(single / "history").drop(columns="seconds"),
            rtol=BATCHED_RTOL,
        )


# uncertainty: the learned loss weights are part of the stack and its checkpoint
@pytest.mark.parametrize("balance", ["none", "uncertainty"])
def test_a_batched_run_killed_midway_resumes_to_the_same_result(tiny, tmp_path, balance):
    over = {"epochs": 10, "patience": 2, "loss_balance": balance}
    reference = phase2(tiny, tmp_path / "straight", seeds=(0, 1, 2), **over)
    stops = sorted(m["epochs_run"] for m in reference)
    kill_at = stops[0] + 1  # after the first model has left the stack, before the last
    assert kill_at < stops[-1]
    with pytest.raises(Interrupted):
        phase2(tiny, tmp_path / "killed", seeds=(0, 1, 2), stop_after=kill_at, **over)
    resumed = phase2(tiny, tmp_path / "killed", seeds=(0, 1, 2), **over)
    for ours, theirs in zip(resumed, reference):
        resumed_at, _ = ours.pop("resumed_at"), theirs.pop("resumed_at")
        assert resumed_at in (None, kill_at) and (resumed_at is None) == (ours["epochs_run"] < kill_at)
    assert resumed == reference


def test_the_test_curve_reads_every_nth_window_of_each_sequence_ending_with_the_last():
    from xmodal.learn.haptic import curve_windows

    windows = {
        "object": np.array(["a"] * 5 + ["b"] * 3),
        "recording": np.array(["r0"] * 5 + ["r0"] * 3),  # same name, other object: another sequence
        "end_step": np.array([49, 99, 149, 199, 249, 99, 49, 149]),
    }
    assert curve_windows(windows, 2).tolist() == [0, 2, 4, 6, 7]  # b: ends 149 (row 7) and 49 (row 6)
    assert curve_windows(windows, 1).tolist() == list(range(8))


def test_a_constant_channel_adds_nothing_to_the_model_input():
    """Its standardised value stays at rounding level (its mean is a float32 sum), whatever its weights."""
    torch.manual_seed(0)
    x = torch.rand(6, 20, 30)
    x[..., 3] = 0.2  # an absent sensor fed a constant
    model = HapticLSTM().eval()
    model.set_input_scaling(x)
    before = model(x)["prediction"]
    with torch.no_grad():
        model.encoder[0].weight[:, 3] *= 1000
    torch.testing.assert_close(model(x)["prediction"], before, rtol=0, atol=1e-5)


# --- the references and the class loss (issue: decide the paper's claims) ---

# the GRU has no per-step encoder: its settings name units instead (learn.settings refuses the other)
GRU = {
    **{k: v for k, v in P2.items() if k != "encoder_hidden"},
    "model": "gru",
    "shape_loss": "class",
    "units": 16,
    "patch_steps": 5,
    "step_encoder": None,
    "summary_readout": False,
    "dropout": 0.0,
}
# window statistics in the readout (as config/config.yaml trains it) and dropout (an option it leaves at 0)
GRU_REGULARISED = {**GRU, "summary_readout": True, "dropout": 0.3}
CLASS_LSTM = {**P2, "shape_loss": "class"}


@pytest.mark.parametrize(
    "strategy, params",
    [
        ("none", CLASS_LSTM),
        ("head", CLASS_LSTM),
        ("gru_none", GRU),
        ("gru_head", GRU),
        ("gru_distill", GRU),
        ("none", {**CLASS_LSTM, "loss_balance": "chance"}),
        ("gru_none", {**GRU, "loss_balance": "uncertainty"}),
        ("gru_distill", {**GRU, "loss_balance": "chance"}),
    ],
)
def test_each_new_model_and_strategy_trains_and_its_loss_decreases(tiny, tmp_path, strategy, params):
    import pandas as pd

    transfer = None if strategy.endswith("none") else fake_transfer(tiny, tmp_path)[0]
    metrics = phase2(tiny, tmp_path / "run", strategy, transfer, **{**params, "epochs": 8})
    history = pd.read_csv(tmp_path / "run/history")
    assert history["train_loss"].iloc[-1] < history["train_loss"].iloc[0]
    assert metrics["strategy"] == strategy and metrics["test"]["n"] == 8
    # the class head answers with one of the label values, so evaluation reads it like the regression
    predicted = pd.read_parquet(tmp_path / "run/predictions")["pred_shape_label"]
    assert set(np.round(predicted, 6)) <= set(np.round(SHAPE_VALUES, 6))


@pytest.mark.parametrize("params", [CLASS_LSTM, GRU], ids=["class-loss LSTM", "GRU"])
def test_head_transfer_into_a_class_head_copies_position_and_orientation_rows(tiny, tmp_path, params):
    transfer, vision = fake_transfer(tiny, tmp_path)
    artifact = torch.load(transfer, weights_only=True)
    torch.manual_seed(0)
    proposed = build_model(30, HapticSettings.parse(params).architecture, "head", artifact, SHAPE_VALUES).state_dict()
    torch.manual_seed(0)
    baseline = build_model(30, HapticSettings.parse(params).architecture, "none", artifact, SHAPE_VALUES).state_dict()
    source = vision.state_dict()
    assert proposed["head.weight"].shape == (4 + len(SHAPE_VALUES), 15)
    for name in ("head.weight", "head.bias"):
        assert torch.equal(proposed[name][:4], source[name][:4])
        assert torch.equal(proposed[name][4:], baseline[name][4:])  # the shape logits start fresh
    copied = {"encoder.2.weight", "encoder.2.bias"} if params["model"] == "lstm" else set()
    for name, value in baseline.items():
        if name.startswith("head."):
            continue
        if name in copied:
            assert torch.equal(proposed[name], source[MATCHING_LAYERS[name]]), name
        else:
            assert torch.equal(proposed[name], value), name


@pytest.mark.parametrize("params", [GRU, GRU_REGULARISED], ids=["plain", "regularised"])
def test_gru_seeds_trained_together_equal_each_seed_trained_alone(tiny, tmp_path, params):
    """With dropout too: each model draws its masks from its own stream, not the shared one."""
    over = {**params, "epochs": 8, "patience": 2}
    together = phase2(tiny, tmp_path / "together", "gru_none", None, seeds=(0, 1), **over)
    alone = [phase2(tiny, tmp_path / f"alone{seed}", "gru_none", None, seeds=(seed,), **over) for seed in (0, 1)]
    for ours, theirs in zip(together, alone):
        assert_same_numbers(ours, theirs)


def test_a_saved_reference_and_class_model_load_for_use(tiny, tmp_path):
    from xmodal.learn.haptic import load_haptic

    x = torch.from_numpy(np.load(tiny / "win_test.npz")["X"])
    for name, strategy, params in (("gru", "gru_none", GRU_REGULARISED), ("class", "none", CLASS_LSTM)):
        phase2(tiny, tmp_path / name, strategy, None, **{**params, "epochs": 2})
        model, info = load_haptic(tmp_path / name / "model")
        assert info.strategy == strategy
        saved = pd_read(tmp_path / name / "predictions")
        test = saved[saved["split"] == "test"]
        with torch.no_grad():
            ours = model(x)["prediction"].numpy()[:, 4]
        np.testing.assert_allclose(ours, test["pred_shape_label"].to_numpy(), rtol=0, atol=1e-6)


def pd_read(path):
    import pandas as pd

    return pd.read_parquet(path)


def test_the_trees_reference_uses_the_same_split_and_learns_an_easy_shape(tiny, tmp_path):
    from xmodal.learn.trees import train_trees

    windows = {s: str(tiny / f"win_{s}.npz") for s in ("train", "test")}
    params = {"n_estimators": 20, "val_sequences_per_object": 1, "channels": "all"}
    outs = [outputs(tmp_path / f"seed{seed}", ["metrics", "predictions"]) for seed in (0, 1)]
    first = train_trees(windows, META, params, [0, 1], outs)
    assert [m["seed"] for m in first] == [0, 1]
    # shape is set by channel 0's offset here (chance: 0.5); the trees find it
    assert all(m["test"]["shape_accuracy"] >= 0.75 for m in first), [m["test"] for m in first]
    phase2_split = phase2(tiny, tmp_path / "lstm", epochs=1)
    assert first[0]["train_windows"] == phase2_split["train_windows"]
    again = train_trees(windows, META, params, [0, 1], outs)
    assert again == first


def window_set(objects, recordings):
    n = len(objects)
    return {
        "X": np.zeros((n, 4, 30), np.float32),
        "y": np.zeros((n, 5), np.float32),
        "object": np.array(objects),
        "recording": np.array(recordings),
        "end_step": np.arange(n),
        "channels": np.array(CHANNEL_NAMES),
        "targets": np.array(["x_mm", "y_mm", "sin2t", "cos2t", "shape_label"]),
    }


def test_train_sequences_takes_each_objects_first_sequences_from_train_then_the_pool():
    from xmodal.learn.haptic import training_windows

    train = window_set(
        ["a", "a", "a", "b", "b"], ["train-a-001", "train-a-000", "train-a-001", "train-b-000", "train-b-001"]
    )
    pool = window_set(["a", "b", "b"], ["train-a-002", "train-b-002", "train-b-003"])
    test = window_set(["a"], ["test-a-000"])
    sets, rows = training_windows({"train": train, "test": test}, 1)
    assert sets["train"]["recording"].tolist() == ["train-a-000", "train-b-000"] and rows.tolist() == [1, 3]
    sets, rows = training_windows({"train": train, "test": test, "pool": pool}, 3)
    assert "pool" not in sets and rows is None  # pool windows have no visual latents
    assert sorted(set(sets["train"]["recording"])) == [
        "train-a-000",
        "train-a-001",
        "train-a-002",
        "train-b-000",
        "train-b-001",
        "train-b-002",
    ]
    assert sets["test"]["recording"].tolist() == ["test-a-000"]  # test and untrained sets never change
    sets, rows = training_windows({"train": train, "test": test}, None)
    assert len(sets["train"]["y"]) == 5 and rows.tolist() == [0, 1, 2, 3, 4]
    with pytest.raises(InputError, match=r"train_sequences.*a has 2 training sequences; train_sequences asks for 3"):
        training_windows({"train": train, "test": test}, 3)


def test_the_data_efficiency_axis_is_generated_and_checked(config):
    cfg = json.loads(json.dumps(config))
    cfg["data_efficiency"] = {"sizes": [2, 16], "strategies": ["head", "none"], "seeds": [0, 1]}
    check_experiments(cfg)
    big = resolve(cfg, "train_seq_16")
    assert big["phase2"]["train_sequences"] == 16 and big["seeds"] == [0, 1] and big["strategies"] == ["head", "none"]
    assert big["runs"]["head"]["train_sequences"] == 16
    assert resolve(cfg, cfg["reproduce"])["phase2"]["train_sequences"] is None
    cfg["data_efficiency"]["strategies"] = ["distill", "none"]  # 16 > the 8 simulated: no latents for the pool
    with pytest.raises(InputError, match=r"train_seq_16\.strategies.*\['distill'\].*visual latent"):
        check_experiments(cfg)
    cfg["data_efficiency"]["sizes"] = [2, 8]
    check_experiments(cfg)
    cfg["experiments"]["train_seq_2"] = {}
    with pytest.raises(InputError, match="data-efficiency axis's own names"):
        check_experiments(cfg)


@pytest.mark.parametrize("strategy", ["distill", "init_state"])
def test_fewer_training_sequences_keep_each_window_with_its_own_visual_latent(tiny, tmp_path, strategy):
    """train_sequences: 2 of the 3 per object equals training on a windows file holding only those
    sequences, with the transfer artifact's latents cut to the same rows."""
    from xmodal.learn.haptic import training_windows

    transfer, _ = fake_transfer(tiny, tmp_path)
    cut = phase2(tiny, tmp_path / "cut", strategy, transfer, train_sequences=2)
    sets, rows = training_windows({s: np.load(tiny / f"win_{s}.npz") for s in ("train", "test")}, 2)
    assert 0 < len(rows) < len(np.load(tiny / "win_train.npz")["y"])
    small = tmp_path / "small"
    small.mkdir()
    np.savez(small / "win_train.npz", **sets["train"])
    np.savez(small / "win_test.npz", **sets["test"])
    (small / "scalers.json").write_text((tiny / "scalers.json").read_text())
    artifact = torch.load(transfer, weights_only=True)
    for key in ("latent_end", "latent_start"):  # fake_transfer shares one dict between the two
        artifact[key] = {**artifact[key], "train": artifact[key]["train"][torch.from_numpy(rows)]}
    torch.save(artifact, small / "transfer.pt")
    whole = phase2(small, tmp_path / "whole", strategy, small / "transfer.pt")
    assert cut.pop("train_sequences_per_object") == 2 and whole.pop("train_sequences_per_object") is None
    assert cut == whole


# --- channel sets: a model reads the channels it is given ---------------------------------------

FT_AND_MIC = [c for c in CHANNEL_NAMES if c.startswith("ft_")] + ["mic_1"]


@pytest.fixture(scope="module")
def scrambled(tiny, tmp_path_factory):
    """The tiny windows with every channel outside FT_AND_MIC replaced by noise of another seed."""
    root = tmp_path_factory.mktemp("scrambled")
    others = [i for i, c in enumerate(CHANNEL_NAMES) if c not in FT_AND_MIC]
    rng = np.random.default_rng(7)
    for split in ("train", "test"):
        data = dict(np.load(tiny / f"win_{split}.npz"))
        data["X"][:, :, others] = rng.uniform(0.2, 0.8, data["X"][:, :, others].shape)
        np.savez(root / f"win_{split}.npz", **data)
    (root / "scalers.json").write_text((tiny / "scalers.json").read_text())
    return root


@pytest.mark.parametrize("run", ["none", "gru_none", "trees"])
def test_a_run_reads_only_its_channels(tiny, scrambled, tmp_path, run):
    """channels: [force_torque, mic_1] (a group and a channel): the run sees those 7 inputs only, so
    noise in the others leaves its predictions unchanged; the model file lists them in the dataset's order."""
    import pandas as pd

    from xmodal.learn.model_file import read_haptic
    from xmodal.learn.trees import train_trees

    def train(root, folder):
        if run == "trees":
            windows = {s: str(root / f"win_{s}.npz") for s in ("train", "test")}
            params = {"n_estimators": 10, "val_sequences_per_object": 1, "channels": ["mic_1", "force_torque"]}
            train_trees(windows, META, params, [0], [outputs(folder, ["metrics", "predictions"])])
        else:
            over = {**(GRU if run == "gru_none" else {}), "epochs": 2, "channels": ["mic_1", "force_torque"]}
            phase2(root, folder, run, **over)
        return pd.read_parquet(folder / "predictions")

    assert train(tiny, tmp_path / "a").equals(train(scrambled, tmp_path / "b"))
    if run != "trees":
        saved = read_haptic(tmp_path / "a" / "model")
        assert saved["info"].channels == tuple(FT_AND_MIC) and saved["n_channels"] == len(FT_AND_MIC)


def test_a_channel_the_dataset_lacks_fails_naming_the_setting(tiny, tmp_path):
    with pytest.raises(InputError, match=r"config: channels.*\['gripper'\] are neither channels nor channel groups"):
        phase2(tiny, tmp_path, epochs=1, channels=["gripper"])


def test_the_twin_checks_channel_names_before_any_job(config):
    config = copy.deepcopy(config)
    config["experiments"]["modality_pose"]["channels"] = ["poses"]
    with pytest.raises(InputError, match=r"experiments.modality_pose.channels.*\['poses'\]"):
        check_experiments(config)
    # a setting in learning.phase2 is blamed there, not on an experiment that inherits it (issue 24)
    config = copy.deepcopy(config)
    config["experiments"]["modality_pose"]["channels"] = ["pose"]
    config["learning"]["phase2"]["channels"] = ["forcetorque"]
    with pytest.raises(InputError, match=r"^config: learning.phase2.channels: .*\['forcetorque'\]"):
        check_experiments(config)


# --- typed run settings (learn.settings) ----------------------------------------------------------


def test_run_settings_refuse_a_misspelt_or_missing_field_naming_it(tiny, tmp_path):
    with pytest.raises(InputError, match=r"unknown setting\(s\) \['patiense'\]"):
        phase2(tiny, tmp_path / "typo", patiense=3)  # before any window is read or model built
    settings = {k: v for k, v in P2.items() if k != "batch_size"}
    with pytest.raises(InputError, match=r"missing setting\(s\) \['batch_size'\]"):
        HapticSettings.parse(settings)
    with pytest.raises(InputError, match=r"unknown setting\(s\) \['encoder_hidden'\] for a gru run"):
        HapticSettings.parse({**GRU, "encoder_hidden": 128})  # a GRU has no per-step encoder
    with pytest.raises(InputError, match=r"run settings: lr.*not a positive number"):
        HapticSettings.parse({**P2, "lr": "3e-3"})
    parsed = HapticSettings.parse({**P2, "channels": ["mic_1", "force_torque"]})
    assert parsed.channels == ("mic_1", "force_torque") and parsed.train_sequences is None
    assert HapticSettings.parse(parsed.to_dict()) == parsed  # what a model file records reads back
    with pytest.raises(InputError, match=r"run settings: patch_steps.*not a positive integer"):
        HapticSettings.parse({**GRU, "patch_steps": 0})
    with pytest.raises(InputError, match=r"unknown setting\(s\) \['patch_steps'\] for a lstm run"):
        HapticSettings.parse({**P2, "patch_steps": 5})


def test_the_gru_reads_patches_of_consecutive_steps_keeping_the_most_recent():
    from xmodal.learn.models.reference import GRUReference

    gru = GRUReference(2, 4, 3, [0.2, 0.8], patch_steps=5)
    x = torch.arange(12 * 2, dtype=torch.float32).reshape(1, 12, 2)  # 12 steps: the oldest 2 are dropped
    patches = gru.patches(x)
    assert patches.shape == (1, 2, 10)
    torch.testing.assert_close(patches[0, 0], x[0, 2:7].reshape(-1))  # steps 2-4 side by side, (step, channel)
    torch.testing.assert_close(patches[0, 1], x[0, 7:12].reshape(-1))
    assert gru(torch.randn(3, 12, 2))["prediction"].shape == (3, 5)
    with pytest.raises(ValueError, match="shorter than one patch"):
        gru.patches(torch.zeros(1, 4, 2))
    # a model file from before patches: one step per input
    from xmodal.learn.settings import Architecture

    assert Architecture.of_saved({"model": "gru", "units": 8, "hidden": 15, "shape_loss": "class"}).patch_steps == 1


def test_the_gru_step_encoder_feeds_latent_sized_features_into_the_patches():
    from xmodal.learn.models.reference import GRUReference
    from xmodal.learn.settings import Architecture

    gru = GRUReference(2, 4, 3, [0.2, 0.8], patch_steps=5, step_encoder=6)
    assert gru.gru.input_size == 3 * 5  # the encoder's latent-sized output, 5 steps side by side
    assert gru(torch.randn(3, 12, 2))["prediction"].shape == (3, 5)
    assert not hasattr(GRUReference(2, 4, 3, [0.2, 0.8], patch_steps=5), "encoder")
    saved = {"model": "gru", "units": 8, "hidden": 15, "shape_loss": "class", "patch_steps": 5}
    assert Architecture.of_saved(saved).step_encoder is None  # a model file from before the option
    assert Architecture.of_saved({**saved, "step_encoder": 32}).step_encoder == 32
    with pytest.raises(InputError, match=r"step_encoder.*not a positive integer or null"):
        HapticSettings.parse({**GRU, "step_encoder": 0})
    with pytest.raises(InputError, match=r"unknown setting\(s\) \['step_encoder'\] for a lstm run"):
        HapticSettings.parse({**P2, "step_encoder": 32})
    assert HapticSettings.parse({**GRU, "step_encoder": 32}).architecture.step_encoder == 32


def test_the_gru_summary_readout_reads_window_statistics_and_dropout_acts_only_while_training():
    from xmodal.learn.models.reference import GRUReference
    from xmodal.learn.settings import Architecture

    torch.manual_seed(0)
    gru = GRUReference(2, 4, 3, [0.2, 0.8], patch_steps=5, summary_readout=True, dropout=0.5)
    assert gru.project.in_features == 4 + 4 * 2  # the last state, then mean, std, max, min per channel
    x = torch.randn(3, 12, 2)
    with torch.no_grad():
        gru.project.weight[:, :4] = 0  # the readout then sees the statistics only
        gru.eval()
        plain = gru(x)["hidden"]
        torch.testing.assert_close(gru(x)["hidden"], plain)  # no dropout in evaluation
        shifted = x.clone()
        shifted[:, 3] += 5  # one step's value moves the window's mean, spread and maximum
        assert not torch.allclose(gru(shifted)["hidden"], plain)
        gru.train()
        first, second = gru(x)["hidden"], gru(x)["hidden"]
    assert not torch.allclose(first, second) and int(gru.noise_step) == 2  # a new mask each training step
    # the statistics are each channel's mean, std (n - 1), max and min over the window, in that order
    from xmodal.learn.models.reference import FunctionalStack, window_summary

    y = x * 3 + 1
    torch.testing.assert_close(window_summary(y), torch.cat([y.mean(1), y.std(1), y.amax(1), y.amin(1)], dim=-1))
    # stacked, each model's step count moves on in its own slot while training, and not in evaluation
    states = [GRUReference(2, 4, 3, [0.2, 0.8], patch_steps=5, dropout=0.5).state_dict() for _ in range(2)]
    stack = FunctionalStack(GRUReference(2, 4, 3, [0.2, 0.8], patch_steps=5, dropout=0.5), states).train()
    z = torch.randn(2, 3, 12, 2)
    with torch.no_grad():
        out = [stack(z)["hidden"] for _ in range(2)]
        assert stack.buffer_noise_step.tolist() == [2, 2] and not torch.allclose(out[0], out[1])
        stack.eval()(z)
    assert stack.buffer_noise_step.tolist() == [2, 2]
    # model files from before the options were trained without them
    saved = {"model": "gru", "units": 8, "hidden": 15, "shape_loss": "class", "patch_steps": 5}
    assert Architecture.of_saved(saved).summary_readout is False and Architecture.of_saved(saved).dropout == 0.0
    with pytest.raises(InputError, match=r"dropout.*not a number in \[0, 1\)"):
        HapticSettings.parse({**GRU, "dropout": 1.0})
    with pytest.raises(InputError, match=r"summary_readout.*not true or false"):
        HapticSettings.parse({**GRU, "summary_readout": "yes"})
    with pytest.raises(InputError, match=r"unknown setting\(s\) \['dropout'\] for a lstm run"):
        HapticSettings.parse({**P2, "dropout": 0.3})


def test_a_gru_with_dropout_killed_midway_resumes_to_the_same_result(tiny, tmp_path):
    over = {**GRU_REGULARISED, "epochs": 6, "patience": None}
    reference = phase2(tiny, tmp_path / "straight", "gru_none", None, **over)
    with pytest.raises(Interrupted):
        phase2(tiny, tmp_path / "killed", "gru_none", None, stop_after=3, **over)
    resumed = phase2(tiny, tmp_path / "killed", "gru_none", None, **over)
    assert resumed.pop("resumed_at") == 3 and reference.pop("resumed_at") is None
    assert resumed == reference


# --- one scale for every target (loss_balance) and a minimum epoch count ---------------------------


def labels(n=40, seed=0):
    """Model-scale targets (A=2 models, n windows, 5) and shape classes of 3 values."""
    gen = torch.Generator().manual_seed(seed)
    classes = torch.randint(0, 3, (2, n), generator=gen)
    y = 0.2 + 0.6 * torch.rand(2, n, 5, generator=gen)
    y[..., 4] = torch.tensor([0.2, 0.5, 0.8])[classes]
    return y, classes


@pytest.mark.parametrize("shape_loss", ["regression", "class"])
def test_the_constant_predictor_scores_one_on_every_term_under_the_chance_balance(shape_loss):
    from xmodal.learn.models.outputs import balanced_loss, chance_losses, chance_scaled, loss_terms

    y, classes = labels()
    n_classes = 3 if shape_loss == "class" else None
    chance = chance_losses(y, classes, n_classes)
    # the best constant: the labels' mean; under the class loss, logits giving the class frequencies
    out = {"prediction": y.mean(-2, keepdim=True).expand_as(y)}
    if n_classes:
        freq = torch.nn.functional.one_hot(classes, 3).float().mean(-2, keepdim=True)
        out["shape_logits"] = freq.log().expand(*classes.shape, 3)
    terms = loss_terms(out, y, classes)
    torch.testing.assert_close(chance_scaled(terms, chance), torch.ones(2, 3))
    torch.testing.assert_close(balanced_loss(terms, chance), torch.ones(2))
    # any other constant does worse on every term
    worse = {**out, "prediction": out["prediction"] + 0.05}
    if n_classes:
        worse["shape_logits"] = torch.zeros(*classes.shape, 3) + torch.tensor([1.0, 0.0, 0.0])
    assert (chance_scaled(loss_terms(worse, y, classes), chance) > 1).all()


def test_a_target_that_does_not_vary_leaves_the_balanced_loss():
    """A fixed pose (every window at one position): nothing to learn there, and no division by ~0."""
    from xmodal.learn.models.outputs import balanced_loss, chance_losses, chance_scaled, loss_terms

    y, classes = labels()
    y[..., 0:2] = 0.5
    chance = chance_losses(y, classes, None)
    assert (chance[:, 0] == 0).all() and (chance[:, 1:] > 0).all()
    out = {"prediction": y.mean(-2, keepdim=True).expand_as(y) + torch.tensor([0.1, 0.1, 0, 0, 0])}
    terms = loss_terms(out, y, classes)
    assert torch.isnan(chance_scaled(terms, chance)[:, 0]).all()
    torch.testing.assert_close(balanced_loss(terms, chance), torch.ones(2))  # the mean of the other two
    log_var = torch.zeros(2, 3, requires_grad=True)
    balanced_loss(terms, chance, log_var).sum().backward()
    assert (log_var.grad[:, 0] == 0).all() and torch.isfinite(log_var.grad).all()


def test_the_uncertainty_weights_are_learned_per_model():
    from xmodal.learn.models.haptic import StackedHapticLSTM
    from xmodal.learn.models.outputs import balanced_loss, chance_losses, loss_terms
    from xmodal.learn.models.stack import LossWeighted

    torch.manual_seed(0)
    stack = LossWeighted(StackedHapticLSTM([HapticLSTM(n_channels=4).state_dict() for _ in range(2)]), 3)
    y, classes = labels(n=6)
    x = torch.rand(2, 6, 5, 4)
    chance = chance_losses(y, classes, None)

    def gradient(x):
        stack.zero_grad()
        balanced_loss(loss_terms(stack(x), y, classes), chance, stack.log_var).sum().backward()
        return stack.log_var.grad.clone()

    first = gradient(x)
    other = x.clone()
    other[1] = torch.rand(6, 5, 4)  # model 1's windows only
    second = gradient(other)
    assert torch.equal(first[0], second[0]) and not torch.equal(first[1], second[1])  # row j: model j's loss
    before = stack.log_var.detach().clone()
    optimizer = torch.optim.Adam(stack.parameters(), lr=0.01)
    optimizer.zero_grad()
    gradient(x)
    optimizer.step()
    learned = stack.log_var.detach().clone()
    assert (learned != before).all()
    stack.select([1])  # a model that stops takes its weights with it
    assert stack.log_var.shape == (1, 3) and torch.equal(stack.log_var.detach()[0], learned[1])
    assert stack.model_state(0).keys() == HapticLSTM(n_channels=4).state_dict().keys()  # no weights in the model


@pytest.mark.parametrize("balance", ["chance", "uncertainty"])
def test_balanced_runs_select_on_the_balanced_validation_loss_and_batch_like_alone(tiny, tmp_path, balance):
    import pandas as pd

    over = {"epochs": 10, "patience": 2, "loss_balance": balance}
    together = phase2(tiny, tmp_path / "together", seeds=(0, 1, 2), **over)
    alone = [phase2(tiny, tmp_path / f"alone{seed}", seeds=(seed,), **over) for seed in (0, 1, 2)]
    assert len({m["epochs_run"] for m in together}) > 1, "the test should see models stop at different epochs"
    for seed, ours, theirs in zip((0, 1, 2), together, alone):
        assert_same_numbers(ours, theirs)
        history = pd.read_csv(tmp_path / f"together/seed{seed}/history")
        scaled = history[["val_position", "val_orientation", "val_shape"]]
        np.testing.assert_allclose(history["val_score"], scaled.mean(axis=1), rtol=1e-5)  # the chance-scaled mean
        assert ours["best_epoch"] == int(history.loc[history["val_score"].idxmin(), "epoch"])
        if balance == "uncertainty":
            weights = history[["weight_position", "weight_orientation", "weight_shape"]]
            assert (weights.iloc[-1] != 1).all()  # learned


def test_loss_balance_none_keeps_the_papers_loss_and_history(tiny, tmp_path):
    import pandas as pd

    from xmodal.learn.haptic import load_haptic

    phase2(tiny, tmp_path, epochs=3)
    history = pd.read_csv(tmp_path / "history")
    assert list(history.columns) == [
        "epoch",
        "train_loss",
        "train_prediction",
        "val_score",
        "val_prediction",
        "test_prediction",
        "seconds",
    ]
    # the regression head's loss is the paper's prediction error, train and validation
    np.testing.assert_array_equal(history["train_loss"], history["train_prediction"])
    np.testing.assert_array_equal(history["val_score"], history["val_prediction"])
    model, _ = load_haptic(tmp_path / "model")
    assert not any("log_var" in name for name in model.state_dict())


def test_patience_stops_a_model_only_after_min_epochs(tmp_path):
    from xmodal.learn.loop import fit
    from xmodal.learn.models.stack import SingleModel

    def run(min_epochs):
        stack = SingleModel(torch.nn.Linear(1, 1))
        scores = iter([1.0, 0.5] + [0.6] * 20)  # best at epoch 2, then a plateau

        def step(batch, models):
            return {"loss": stack(torch.ones(1, 1)).sum().reshape(1)}

        states = fit(
            stack,
            lambda p: torch.optim.SGD(p, lr=0.0),
            4,
            4,
            step,
            lambda models: {"val_score": torch.tensor([next(scores)])},
            20,
            3,
            [0],
            tmp_path / f"ckpt{min_epochs}",
            {"min_epochs": min_epochs},
            min_epochs=min_epochs,
        )
        return states[0]

    assert run(0).epoch == 5  # 3 epochs without improvement after the best
    late = run(12)
    assert late.epoch == 12 and late.best_epoch == 2 and late.stopped  # the first epoch it may stop at
    assert run(30).epoch == 20  # a minimum beyond the budget: no early stop


def test_min_epochs_reaches_the_training_loop(tiny, tmp_path):
    over = {"epochs": 10, "patience": 2}
    stopped = phase2(tiny, tmp_path / "a", seeds=(0, 1, 2), **over)
    assert min(m["epochs_run"] for m in stopped) < 10
    held = phase2(tiny, tmp_path / "b", seeds=(0, 1, 2), min_epochs=10, **over)
    assert [m["epochs_run"] for m in held] == [10, 10, 10]


def test_every_configured_run_reads_as_typed_settings(config):
    """What the rules pass (learn.experiments.run_settings, plus threads) is what HapticSettings
    knows: a setting added to the config but not to the settings, or the reverse, fails here."""
    cfg = json.loads(json.dumps(config))
    cfg["experiments"]["balanced"] = {"loss_balance": "chance", "strategies": ["none", "gru_none"]}
    for name in cfg["experiments"]:
        for run, settings in resolve(cfg, name)["runs"].items():
            if settings["model"] != "trees":
                HapticSettings.parse({**settings, "threads": 1}, f"{name}: {run}")
    balanced = resolve(cfg, "balanced")["runs"]
    assert balanced["none"]["loss_balance"] == "chance"  # the override is the paper's model's
    assert balanced["gru_none"]["loss_balance"] == cfg["learning"]["references"]["gru"]["loss_balance"]


# --- collapse: a seed that answers every validation window alike is flagged ------------------------


def test_collapse_flags_read_constant_answers_per_target():
    from xmodal.learn.metrics import collapse_flags

    rng = np.random.default_rng(0)
    objects = np.array(["a", "b"] * 10)
    y = targets(rng, 20, objects)
    fit, val = np.arange(12), np.arange(12, 20)
    constant = np.broadcast_to(y[fit].mean(0), y.shape).copy()
    assert collapse_flags(y, constant, objects, fit, val, META) == dict.fromkeys(
        ("shape", "position", "orientation"), True
    )
    close = y + rng.normal(0, 0.01, y.shape).astype(np.float32)
    assert collapse_flags(y, close, objects, fit, val, META) == dict.fromkeys(
        ("shape", "position", "orientation"), False
    )
    # orientation is read on the objects that have one: spheres' answers do not count
    spheres_vary = constant.copy()
    spheres_vary[objects == "b", 2:4] = rng.uniform(-1, 1, (10, 2))
    assert collapse_flags(y, spheres_vary, objects, fit, val, META)["orientation"]
    # a target whose training labels are one value has nothing to learn: never flagged
    fixed = y.copy()
    fixed[:, 0:2] = 3.0
    fixed[:, 4] = 0.2
    flags = collapse_flags(fixed, np.broadcast_to(fixed.mean(0), y.shape), objects, fit, val, META)
    assert not flags["position"] and not flags["shape"] and flags["orientation"]


@pytest.fixture(scope="module")
def informative(tiny, tmp_path_factory):
    """The tiny windows with the targets written into channels 1-5: every target can be learned."""
    root = tmp_path_factory.mktemp("informative")
    for split in ("train", "test"):
        data = dict(np.load(tiny / f"win_{split}.npz"))
        y = (data["y"] - data["y"].min(0)) / (np.ptp(data["y"], 0) + 1e-6)
        data["X"][:, :, 1:6] = 0.2 + 0.6 * y[:, None, :]
        np.savez(root / f"win_{split}.npz", **data)
    (root / "scalers.json").write_text((tiny / "scalers.json").read_text())
    return root


@pytest.fixture(scope="module")
def uninformative(tiny, tmp_path_factory):
    """The tiny windows, every one replaced by the first: any model answers them with a constant."""
    root = tmp_path_factory.mktemp("uninformative")
    for split in ("train", "test"):
        data = dict(np.load(tiny / f"win_{split}.npz"))
        data["X"][:] = data["X"][0]
        np.savez(root / f"win_{split}.npz", **data)
    (root / "scalers.json").write_text((tiny / "scalers.json").read_text())
    return root


@pytest.mark.parametrize("run, params", [("none", {}), ("gru_none", GRU)], ids=["LSTM", "GRU"])
def test_the_collapse_flag_fires_on_a_constant_model_and_not_on_a_trained_one(
    informative, uninformative, tmp_path, caplog, run, params
):
    over = {**params, "epochs": 30, "lr": 0.01, "loss_balance": "chance"}
    with caplog.at_level("WARNING", logger="xmodal.phase2"):
        constant = phase2(uninformative, tmp_path / "constant", run, seeds=(0, 1), **over)
    assert [m["collapsed"] for m in constant] == [dict.fromkeys(("shape", "position", "orientation"), True)] * 2
    warnings = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert any(f"{run}, seed 1: constant validation predictions" in w for w in warnings), warnings
    trained = phase2(informative, tmp_path / "trained", run, **over)
    assert trained["collapsed"] == dict.fromkeys(("shape", "position", "orientation"), False), trained
    saved = json.loads((tmp_path / "trained/metrics").read_text())
    assert saved["collapsed"] == trained["collapsed"]


def test_the_trees_reference_flags_collapse_too(uninformative, tmp_path):
    from xmodal.learn.trees import train_trees

    windows = {s: str(uninformative / f"win_{s}.npz") for s in ("train", "test")}
    params = {"n_estimators": 5, "val_sequences_per_object": 1, "channels": "all"}
    metrics = train_trees(windows, META, params, [0], [outputs(tmp_path, ["metrics", "predictions"])])
    assert metrics[0]["collapsed"] == dict.fromkeys(("shape", "position", "orientation"), True)


def test_the_test_error_at_initialisation_is_recorded_per_seed(tiny, tmp_path):
    """Before any step each seed's model has its own test error; batching seeds does not change it, and
    the first epoch moves away from it."""
    import pandas as pd

    alone = phase2(tiny, tmp_path / "alone", epochs=2)
    together = phase2(tiny, tmp_path / "together", seeds=(1, 0), epochs=2)
    first = pd.read_csv(tmp_path / "alone/history")["test_prediction"].iloc[0]
    assert np.isfinite(alone["initial_test_prediction"]) and alone["initial_test_prediction"] != first
    assert together[1]["initial_test_prediction"] == pytest.approx(alone["initial_test_prediction"], rel=1e-5)
    assert together[0]["initial_test_prediction"] != together[1]["initial_test_prediction"]
