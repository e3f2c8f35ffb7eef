"""Phase 2 and its baseline: the haptic-audio LSTM on sensor windows, under a transfer strategy."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from xmodal.core import targets as tg
from xmodal.core.artifacts import load_tensors
from xmodal.core.errors import InputError
from xmodal.learn.loop import configure_torch, fit
from xmodal.learn.metrics import recognition_metrics
from xmodal.learn.model_file import HapticModelInfo, read_haptic, save_haptic
from xmodal.learn.models.haptic import HapticLSTM, prediction_error
from xmodal.learn.transfer import MATCHING_LAYERS, check_strategy
from xmodal.raw.metadata import DatasetMetadata

log = logging.getLogger("xmodal.phase2")


def validation_sequences(recordings: np.ndarray, objects: np.ndarray, per_object: int, seed: int) -> np.ndarray:
    """Mask of the windows whose whole sequence is held out for validation (per_object per object)."""
    rng = np.random.default_rng(seed)
    keys = np.char.add(np.char.add(objects.astype(str), "/"), recordings.astype(str))  # names are per object
    held = set()
    for obj in np.unique(objects):
        recs = np.unique(keys[objects == obj])
        if len(recs) < 2:
            raise InputError(
                f"{obj}", "phase 2 needs at least two training sequences per object (one is held out for validation)"
            )
        held.update(rng.choice(recs, size=min(per_object, len(recs) - 1), replace=False))
    return np.isin(keys, list(held))


def build_model(n_channels: int, params: dict, strategy: str, transfer: dict | None) -> HapticLSTM:
    model = HapticLSTM(n_channels, params["encoder_hidden"], params["hidden"])
    if strategy == "none":
        return model
    if transfer is None:
        raise InputError("config: learning.strategies", f"strategy {strategy!r} needs the phase-1 transfer artifact")
    if transfer["latent_dim"] != params["hidden"]:
        raise InputError(
            "config: learning.phase2.hidden",
            f"phase-1 latent size {transfer['latent_dim']} does not fit the "
            f"phase-2 LSTM ({params['hidden']} hidden units)",
        )
    own = model.state_dict()
    copied = {
        dst: transfer["state"][src]
        for dst, src in MATCHING_LAYERS.items()
        if src in transfer["state"] and transfer["state"][src].shape == own[dst].shape
    }
    model.load_state_dict({**own, **copied})
    log.info("%s: initialised %s from phase 1", strategy, sorted(copied))
    return model


def train_haptic(
    windows: dict,
    transfer_path,
    strategy: str,
    meta: DatasetMetadata,
    params: dict,
    out: dict,
    *,
    window: dict,
    scalers: Path | str,
    stop_after: int | None = None,
) -> dict:
    """windows: {'train', 'test', optional 'untrained'} npz paths. params: epochs, patience, batch_size, lr,
    encoder_hidden, hidden, val_sequences_per_object, distill_weight, seed, threads. window (length, stride)
    and the scalers file the windows were cut with are recorded in the model file (learn.model_file)."""
    check_strategy(strategy)
    device = configure_torch(params["seed"], params["threads"])
    inner = meta.box_inner_mm
    transfer = load_tensors(transfer_path, "transfer artifact") if transfer_path else None
    sets = {split: np.load(path) for split, path in windows.items()}
    train = sets["train"]
    val_mask = validation_sequences(
        train["recording"], train["object"], params["val_sequences_per_object"], params["seed"]
    )
    x = {s: torch.from_numpy(d["X"]).to(device) for s, d in sets.items()}
    y = {s: torch.from_numpy(tg.to_model(d["y"], inner)).to(device) for s, d in sets.items()}
    h0 = {s: transfer["latent_start"][s].to(device) for s in sets} if strategy == "init_state" else {}
    aim = transfer["latent_end"]["train"].to(device) if strategy == "distill" else None
    fit_idx = torch.from_numpy(np.flatnonzero(~val_mask))
    val_idx = torch.from_numpy(np.flatnonzero(val_mask))

    torch.manual_seed(params["seed"])
    model = build_model(train["X"].shape[2], params, strategy, transfer).to(device)
    model.set_input_scaling(x["train"][fit_idx])
    optimizer = torch.optim.Adam(model.parameters(), lr=params["lr"])

    def run(split, idx=None):
        xs = x[split] if idx is None else x[split][idx]
        start = h0.get(split)
        return model(xs, None if start is None else (start if idx is None else start[idx]))

    def step(batch):
        idx = fit_idx[batch]
        out = run("train", idx)
        pred_err = prediction_error(out["prediction"], y["train"][idx])
        loss = pred_err
        result = {"prediction": pred_err.detach()}
        if aim is not None:
            align = ((out["hidden"] - aim[idx]) ** 2).sum(1).mean()
            loss = loss + params["distill_weight"] * align
            result["distill"] = align.detach()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        return result

    def evaluate():
        val = prediction_error(run("train", val_idx)["prediction"], y["train"][val_idx])
        test = prediction_error(run("test")["prediction"], y["test"])
        return {"val_score": float(val), "val_prediction": float(val), "test_prediction": float(test)}

    state = fit(
        model,
        optimizer,
        len(fit_idx),
        params["batch_size"],
        step,
        evaluate,
        params["epochs"],
        params["patience"],
        params["seed"],
        out["checkpoint"],
        {**params, "strategy": strategy},
        stop_after=stop_after,
        inputs=[*windows.values(), *([transfer_path] if transfer_path else [])],
    )
    metrics = {
        "strategy": strategy,
        "seed": params["seed"],
        "best_epoch": state.best_epoch,
        "epochs_run": state.epoch,
        "resumed_at": state.resumed_at,
        "train_windows": int(len(fit_idx)),
        "val_windows": int(len(val_idx)),
    }
    tables = []
    with torch.no_grad():
        for split, data in sets.items():
            pred = tg.from_model(run(split)["prediction"].cpu().numpy(), inner)
            metrics[split] = recognition_metrics(data["y"], pred, data["object"], meta)
            tables.append(
                pd.DataFrame(
                    {
                        "split": split,
                        "recording": data["recording"],
                        "object": data["object"],
                        "end_step": data["end_step"],
                        **{f"true_{c}": data["y"][:, i] for i, c in enumerate(data["targets"])},
                        **{f"pred_{c}": pred[:, i] for i, c in enumerate(data["targets"])},
                    }
                )
            )
    info = HapticModelInfo.describe(strategy, window, meta, train["channels"], train["targets"], scalers)
    save_haptic(out["model"], model.state_dict(), params, int(train["X"].shape[2]), info)
    pd.DataFrame(state.history).to_csv(out["history"], index=False)
    pd.concat(tables, ignore_index=True).to_parquet(out["predictions"], index=False)
    Path(out["metrics"]).write_text(json.dumps(metrics, indent=2))
    log.info(
        "phase 2 (%s, seed %d) done: best epoch %d, test %s",
        strategy,
        params["seed"],
        state.best_epoch,
        metrics["test"],
    )
    return metrics


def load_haptic(path) -> tuple[HapticLSTM, HapticModelInfo]:
    """A trained phase-2 model from its model.pt, with what it needs to be used."""
    saved = read_haptic(path)
    params = saved["params"]
    model = HapticLSTM(saved["n_channels"], params["encoder_hidden"], params["hidden"])
    model.load_state_dict(saved["model"])
    return model.eval(), saved["info"]
