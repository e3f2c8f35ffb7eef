"""Phase 1, transfer and phase 2 on tiny synthetic data: learning, transfer, determinism, resume."""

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
from xmodal.learn.models.haptic import HapticLSTM, SigmoidLSTMRecurrence
from xmodal.learn.models.vision import VisionVAE, vae_loss
from xmodal.learn.transfer import MATCHING_LAYERS, check_strategy
from xmodal.learn.vision import load_vision, train_vision

META = small_metadata({"a": "box", "b": "sphere"})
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
    "epochs": 6,
    "patience": None,
    "batch_size": 8,
    "lr": 3e-3,
    "encoder_hidden": 128,
    "hidden": 15,
    "val_sequences_per_object": 1,
    "distill_weight": 1.0,
    "seed": 0,
    "threads": 1,
}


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


def phase2(tiny, out_dir, strategy="none", transfer=None, **over):
    windows = {s: str(tiny / f"win_{s}.npz") for s in ("train", "test")}
    return train_haptic(windows, transfer, strategy, META, {**P2, **over}, outputs(out_dir, P2_OUT), **described(tiny))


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


def test_fast_recurrence_matches_autograd_and_the_plain_loop():
    torch.manual_seed(0)
    args = (
        torch.randn(6, 3, 8, dtype=torch.double, requires_grad=True),
        torch.randn(8, 2, dtype=torch.double, requires_grad=True),
        torch.rand(3, 2, dtype=torch.double, requires_grad=True),
        torch.zeros(3, 2, dtype=torch.double, requires_grad=True),
    )
    assert torch.autograd.gradcheck(SigmoidLSTMRecurrence.apply, args)
    model = HapticLSTM().double()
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


def test_head_transfer_copies_the_intended_tensors(tiny, tmp_path):
    transfer, vision = fake_transfer(tiny, tmp_path)
    artifact = torch.load(transfer, weights_only=True)
    torch.manual_seed(0)
    proposed = build_model(30, P2, "head", artifact)
    torch.manual_seed(0)
    baseline = build_model(30, P2, "none", artifact)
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
    out = outputs(tmp_path / "killed", P2_OUT)
    windows = {s: str(tiny / f"win_{s}.npz") for s in ("train", "test")}
    with pytest.raises(Interrupted):
        train_haptic(windows, None, "none", META, P2, out, stop_after=3, **described(tiny))
    resumed = train_haptic(windows, None, "none", META, P2, out, **described(tiny))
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
    with pytest.raises(InputError, match="unknown transfer strategy 'warm'"):
        check_strategy("warm")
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
