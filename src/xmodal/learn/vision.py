"""Phase 1: train the vision VAE on the snapshots; save model, curves, test metrics and latents."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from xmodal import __version__
from xmodal.core import targets as tg
from xmodal.core.artifacts import load_tensors
from xmodal.learn.loop import configure_torch, fit
from xmodal.learn.metrics import recognition_metrics
from xmodal.learn.models.stack import SingleModel
from xmodal.learn.models.vision import VisionVAE, vae_loss
from xmodal.raw.metadata import DatasetMetadata

log = logging.getLogger("xmodal.phase1")


def images_tensor(images: np.ndarray) -> torch.Tensor:
    """uint8 (N, H, W, 3) in [0, 255] -> float (N, 3, H, W) in [0, 1]."""
    return torch.from_numpy(np.ascontiguousarray(images.transpose(0, 3, 1, 2))).float() / 255.0


def held_out(objects: np.ndarray, fraction: float, seed: int) -> np.ndarray:
    """Validation mask: the same share of every object's images, at least one each."""
    rng = np.random.default_rng(seed)
    mask = np.zeros(len(objects), bool)
    for obj in np.unique(objects):
        idx = np.flatnonzero(objects == obj)
        take = min(len(idx) - 1, max(1, round(fraction * len(idx))))
        mask[rng.choice(idx, size=take, replace=False)] = True
    return mask


def train_vision(
    train_npz, test_npz, meta: DatasetMetadata, params: dict, out: dict, stop_after: int | None = None
) -> dict:
    """params: alpha, beta, latent_dim, epochs, patience, batch_size, lr, val_fraction, seed, threads."""
    device = configure_torch(params["seed"], params["threads"])
    inner = meta.box_inner_mm
    train, test = np.load(train_npz), np.load(test_npz)
    val_mask = held_out(train["object"], params["val_fraction"], params["seed"])
    fit_idx, val_idx = np.flatnonzero(~val_mask), np.flatnonzero(val_mask)
    x_all = images_tensor(train["images"]).to(device)
    y_all = torch.from_numpy(tg.to_model(train["y"], inner)).to(device)
    x_test = images_tensor(test["images"]).to(device)
    y_test = torch.from_numpy(tg.to_model(test["y"], inner)).to(device)
    fit_idx_t, val_idx_t = torch.from_numpy(fit_idx), torch.from_numpy(val_idx)

    model = VisionVAE(image_size=train["images"].shape[1], latent_dim=params["latent_dim"]).to(device)
    single = SingleModel(model)

    def step(batch, models):
        idx = fit_idx_t[batch[0]]
        losses = vae_loss(model(x_all[idx]), x_all[idx], y_all[idx], params["alpha"], params["beta"])
        return {k: v[None] for k, v in losses.items()}

    def evaluate(models):
        val = vae_loss(
            model(x_all[val_idx_t], sample=False), x_all[val_idx_t], y_all[val_idx_t], params["alpha"], params["beta"]
        )
        test_out = model(x_test, sample=False)
        test_pred = ((test_out["prediction"] - y_test) ** 2).sum(1).mean()
        return {
            "val_score": val["loss"][None],
            "val_prediction": val["prediction"][None],
            "test_prediction": test_pred[None],
        }

    (state,) = fit(
        single,
        # fused: one kernel per tensor; the unfused update makes a step of the 10 M-parameter VAE 1.3x slower
        # (benchmarks/results/phase1_levers.json)
        lambda parameters: torch.optim.Adam(parameters, lr=params["lr"], fused=True),
        len(fit_idx),
        params["batch_size"],
        step,
        evaluate,
        params["epochs"],
        params["patience"],
        [params["seed"]],
        out["checkpoint"],
        params,
        checkpoint_every=params.get("checkpoint_every", 10),
        stop_after=stop_after,
        inputs=[train_npz, test_npz],
        min_batch=2,
    )
    model.load_state_dict(state.best_model)
    model.eval()
    with torch.no_grad():
        test_out = model(x_test, sample=False)
        train_feat = model(x_all, sample=False)["features"].cpu().numpy()
    pred = tg.from_model(test_out["prediction"].cpu().numpy(), inner)
    metrics = {
        "best_epoch": state.best_epoch,
        "epochs_run": state.epoch,
        "resumed_at": state.resumed_at,
        "test": recognition_metrics(test["y"], pred, test["object"], meta),
    }
    # what using the model needs: image size, latent size, and the target layout its head predicts
    info = {
        "image_size": int(train["images"].shape[1]),
        "latent_dim": int(params["latent_dim"]),
        "targets": [str(t) for t in train["targets"]] if "targets" in train else list(tg.TARGETS),
        "shape_classes": dict(meta.shape_classes),
        "box_inner_mm": list(meta.box_inner_mm),
        "xmodal_version": __version__,
    }
    torch.save(
        {"model": model.state_dict(), "params": params, "image_size": info["image_size"], "info": info}, out["model"]
    )
    pd.DataFrame(state.history).to_csv(out["history"], index=False)
    Path(out["metrics"]).write_text(json.dumps(metrics, indent=2))
    np.savez_compressed(
        out["latents"],
        train_features=train_feat,
        train_y=train["y"],
        train_object=train["object"],
        test_features=test_out["features"].cpu().numpy(),
        test_mean=test_out["mean"].cpu().numpy(),
        test_y=test["y"],
        test_pred=pred,
        test_object=test["object"],
    )
    log.info("phase 1 done: best epoch %d, test %s", state.best_epoch, metrics["test"])
    return metrics


def load_vision(path) -> VisionVAE:
    saved = load_tensors(path, "phase-1 model file")
    model = VisionVAE(image_size=saved["image_size"], latent_dim=saved["params"]["latent_dim"])
    model.load_state_dict(saved["model"])
    return model.eval()
