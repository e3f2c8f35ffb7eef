"""A small, deterministic epoch loop: shuffled mini-batches, per-epoch evaluation, best-epoch
selection on a validation split, early stopping, and resumable checkpoints."""

from __future__ import annotations

import copy
import dataclasses
import logging
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from xmodal.core.artifacts import load_tensors
from xmodal.core.digests import digest, file_digest

log = logging.getLogger("xmodal.training")


class Interrupted(RuntimeError):
    """Raised by `stop_after` to simulate a job killed mid-training (tests)."""


def configure_torch(seed: int, threads: int) -> torch.device:
    """Same seed, same numbers: fixed threads, deterministic kernels, no slow denormals."""
    os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")  # deterministic cuBLAS, if a GPU is used
    torch.manual_seed(seed)
    np.random.seed(seed)
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)
    torch.set_flush_denormal(True)  # denormal gradients slow CPU matmuls several-fold
    return torch.device("cuda" if torch.cuda.is_available() else "cpu")


@dataclass
class FitState:
    epoch: int = 0
    history: list = field(default_factory=list)
    best_score: float = math.inf
    best_epoch: int = 0
    best_model: dict | None = None
    resumed_at: int | None = None


def _save(path: Path, payload: dict) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(payload, tmp)
    os.replace(tmp, path)


def fit(
    model: torch.nn.Module,
    optimizer: torch.optim.Optimizer,
    n_train: int,
    batch_size: int,
    train_step: Callable[[torch.Tensor], dict],
    evaluate: Callable[[], dict],
    epochs: int,
    patience: int | None,
    seed: int,
    checkpoint: Path | str,
    settings: dict,
    checkpoint_every: int = 1,
    stop_after: int | None = None,
    inputs: list | None = None,
    min_batch: int = 1,
) -> FitState:
    """Train for up to `epochs`; `evaluate()` must return 'val_score' (lower is better).

    The checkpoint holds model, optimiser, shuffling and sampling RNG states, history and the best
    model. A job killed mid-training and restarted with the same settings and input files continues
    from it and ends with the same numbers; a finished job removes it. Batches smaller than
    `min_batch` are skipped (batch norm cannot train on a single sample).
    """
    checkpoint = Path(checkpoint)
    checkpoint.parent.mkdir(parents=True, exist_ok=True)
    shuffle = torch.Generator().manual_seed(seed)
    state = FitState()
    key = digest({"settings": settings, "inputs": file_digest(inputs or [])})
    if checkpoint.exists():
        saved = load_tensors(checkpoint, "training checkpoint")
        if saved["settings_digest"] == key:
            model.load_state_dict(saved["model"])
            optimizer.load_state_dict(saved["optimizer"])
            shuffle.set_state(saved["shuffle"])
            torch.set_rng_state(saved["torch_rng"])
            state = FitState(**saved["state"])
            log.info("resumed from %s at epoch %d", checkpoint, state.epoch)
            state.resumed_at = state.epoch
        else:
            log.info("ignoring %s: it was written with other settings", checkpoint)
    while state.epoch < epochs:
        start = time.perf_counter()
        model.train()
        order = torch.randperm(n_train, generator=shuffle)
        sums: dict[str, float] = {}
        batches = 0
        for batch in order.split(batch_size):
            if len(batch) < min_batch:
                continue
            batches += 1
            for name, value in train_step(batch).items():
                sums[name] = sums.get(name, 0.0) + float(value) * len(batch)
        model.eval()
        with torch.no_grad():
            scores = evaluate()
        state.epoch += 1
        seconds = time.perf_counter() - start
        row = {
            "epoch": state.epoch,
            **{f"train_{k}": v / n_train for k, v in sums.items()},
            **scores,
            "seconds": seconds,
        }
        state.history.append(row)
        if batches == 0:
            raise RuntimeError("no training batch: too few training samples for the batch size")
        if scores["val_score"] < state.best_score:
            state.best_score, state.best_epoch = scores["val_score"], state.epoch
            state.best_model = copy.deepcopy(model.state_dict())
        log.info(
            "epoch %d/%d %s (%.2f s, %.0f samples/s)",
            state.epoch,
            epochs,
            " ".join(f"{k}={v:.4f}" for k, v in row.items() if k not in ("epoch", "seconds")),
            seconds,
            n_train / seconds,
        )
        stopping = patience is not None and state.epoch - state.best_epoch >= patience
        if state.epoch % checkpoint_every == 0 or stopping or state.epoch == epochs:
            _save(
                checkpoint,
                {
                    "settings_digest": key,
                    "model": model.state_dict(),
                    "optimizer": optimizer.state_dict(),
                    "shuffle": shuffle.get_state(),
                    "torch_rng": torch.get_rng_state(),
                    "state": dataclasses.asdict(state),  # plain values: read back with weights_only
                },
            )
        if stopping:
            log.info("early stop: no better validation score for %d epochs (best epoch %d)", patience, state.best_epoch)
            break
        if stop_after is not None and state.epoch >= stop_after:
            raise Interrupted(f"stopped after epoch {state.epoch}")
    if state.best_model is None:
        raise RuntimeError("no epoch produced a finite validation score")
    model.load_state_dict(state.best_model)
    checkpoint.unlink(missing_ok=True)
    return state
