"""A small, deterministic epoch loop for K models trained as one computation: per-model shuffled
mini-batches, per-epoch evaluation, best-epoch selection on a validation split, early stopping
(a stopped model leaves the stack and stops costing), and resumable checkpoints."""

from __future__ import annotations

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
from xmodal.learn.models.stack import Stack

log = logging.getLogger("xmodal.training")


# Deterministic mode fills every new tensor with NaN so that a kernel reading memory it never wrote
# gives the same (NaN) answer each time. No kernel of these models reads such memory: the numbers are
# the same bits without the fill (tests/learn), so it is only work (the NaN-fill rows of
# benchmarks/results/phase1_levers.json and phase2_epoch.json: small, near this machine's noise).
FILL_UNINITIALIZED_MEMORY = False


class Interrupted(RuntimeError):
    """Raised by `stop_after` to simulate a job killed mid-training (tests)."""


def configure_torch(seed: int, threads: int) -> torch.device:
    """Same seed, same numbers: fixed threads, deterministic kernels, no slow denormals."""
    os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")  # deterministic cuBLAS, if a GPU is used
    torch.manual_seed(seed)
    np.random.seed(seed)
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)
    torch.utils.deterministic.fill_uninitialized_memory = FILL_UNINITIALIZED_MEMORY
    torch.set_flush_denormal(True)  # denormal gradients slow CPU matmuls several-fold
    return torch.device("cuda" if torch.cuda.is_available() else "cpu")


@dataclass
class FitState:
    """One model's progress."""

    seed: int = 0
    epoch: int = 0
    history: list = field(default_factory=list)
    best_score: float = math.inf
    best_epoch: int = 0
    best_model: dict | None = None
    resumed_at: int | None = None
    stopped: bool = False


def _save(path: Path, payload: dict) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(payload, tmp)
    os.replace(tmp, path)


def _narrow(stack: Stack, optimizer, make_optimizer, keep: list[int]):
    """Drop the models not in `keep` from the stack and from the optimiser's per-parameter state."""
    old = [optimizer.state.get(p, {}) for p in stack.parameters()]
    stack.select(keep)
    narrowed = make_optimizer(stack.parameters())
    for param, state in zip(stack.parameters(), old):
        narrowed.state[param] = {
            name: value[keep].clone() if torch.is_tensor(value) and value.dim() > 0 else value
            for name, value in state.items()
        }
    return narrowed


def fit(
    stack: Stack,
    make_optimizer: Callable,
    n_train: int,
    batch_size: int,
    train_step: Callable[[torch.Tensor, list[int]], dict],
    evaluate: Callable[[list[int]], dict],
    epochs: int,
    patience: int | None,
    seeds: list[int],
    checkpoint: Path | str,
    settings: dict,
    checkpoint_every: int = 1,
    stop_after: int | None = None,
    inputs: list | None = None,
    min_batch: int = 1,
    min_epochs: int = 0,
) -> list[FitState]:
    """Train the K = len(seeds) models of `stack` for up to `epochs`.

    Model k shuffles its n_train samples with a generator seeded by seeds[k]. `train_step(batch,
    models)` gets batch (A, B): positions into each active model's samples, and models: the indices
    (into seeds) of the A models still training; it returns per-model values (A,), among them the
    'loss' to minimise. The models' losses are summed for one backward pass: each model's gradient
    comes from its own loss alone. `evaluate(models)` returns per-model scores including
    'val_score' (lower is better). Patience may stop a model only once it has trained `min_epochs`:
    a model that sits at the constant-predictor level for a while before it learns is not stopped there.

    The checkpoint holds the stack, the optimiser, shuffling and torch RNG states and each model's
    progress. A job killed mid-training and restarted with the same settings and input files
    continues from it and ends with the same numbers; a finished job removes it. Batches smaller
    than `min_batch` are skipped (batch norm cannot train on a single sample).
    """
    checkpoint = Path(checkpoint)
    checkpoint.parent.mkdir(parents=True, exist_ok=True)
    shuffles = [torch.Generator().manual_seed(seed) for seed in seeds]
    states = [FitState(seed=seed) for seed in seeds]
    active = list(range(len(seeds)))
    optimizer = make_optimizer(stack.parameters())
    key = digest({"settings": settings, "seeds": list(seeds), "inputs": file_digest(inputs or [])})
    if checkpoint.exists():
        saved = load_tensors(checkpoint, "training checkpoint")
        if saved["settings_digest"] == key:
            active = saved["active"]
            stack.select(active)
            stack.load_state_dict(saved["stack"])
            optimizer = make_optimizer(stack.parameters())
            optimizer.load_state_dict(saved["optimizer"])
            for gen, state in zip(shuffles, saved["shuffle"]):
                gen.set_state(state)
            torch.set_rng_state(saved["torch_rng"])
            states = [FitState(**s) for s in saved["states"]]
            for state in states:
                state.resumed_at = None if state.stopped else state.epoch
            log.info("resumed from %s at epoch %d", checkpoint, states[active[0]].epoch)
        else:
            log.info("ignoring %s: it was written with other settings", checkpoint)
    epoch = states[active[0]].epoch
    while active and epoch < epochs:
        start = time.perf_counter()
        stack.train()
        order = torch.stack([torch.randperm(n_train, generator=shuffles[k]) for k in active])
        sums: dict[str, torch.Tensor] = {}
        batches = 0
        for batch in order.split(batch_size, dim=1):
            if batch.shape[1] < min_batch:
                continue
            batches += 1
            values = train_step(batch, active)
            optimizer.zero_grad()
            values["loss"].sum().backward()
            optimizer.step()
            for name, value in values.items():
                sums[name] = sums.get(name, 0.0) + value.detach().double() * batch.shape[1]
        if batches == 0:
            raise RuntimeError("no training batch: too few training samples for the batch size")
        stack.eval()
        with torch.no_grad():
            scores = {name: torch.as_tensor(value).double() for name, value in evaluate(active).items()}
        epoch += 1
        seconds = time.perf_counter() - start
        for j, k in enumerate(active):
            state = states[k]
            state.epoch = epoch
            row = {
                "epoch": epoch,
                **{f"train_{name}": float(total[j]) / n_train for name, total in sums.items()},
                **{name: float(value[j]) for name, value in scores.items()},
                "seconds": seconds / len(active),  # this model's share of the epoch
            }
            state.history.append(row)
            if row["val_score"] < state.best_score:
                state.best_score, state.best_epoch = row["val_score"], epoch
                state.best_model = stack.model_state(j)
            state.stopped = patience is not None and epoch >= min_epochs and epoch - state.best_epoch >= patience
            if state.stopped:
                log.info(
                    "seed %d: early stop, no better validation score for %d epochs (best epoch %d)",
                    state.seed,
                    patience,
                    state.best_epoch,
                )
        log.info(
            "epoch %d/%d, %d model(s) (%.2f s, %.0f samples/s): val_score %s",
            epoch,
            epochs,
            len(active),
            seconds,
            n_train * len(active) / seconds,
            " ".join(f"{float(v):.4f}" for v in scores["val_score"]),
        )
        keep = [j for j, k in enumerate(active) if not states[k].stopped]
        if not keep:
            break
        some_stopped = len(keep) < len(active)
        if some_stopped:
            optimizer = _narrow(stack, optimizer, make_optimizer, keep)
            active = [active[j] for j in keep]
        if epoch % checkpoint_every == 0 or some_stopped or epoch == epochs:
            _save(
                checkpoint,
                {
                    "settings_digest": key,
                    "active": active,
                    "stack": stack.state_dict(),
                    "optimizer": optimizer.state_dict(),
                    "shuffle": [gen.get_state() for gen in shuffles],
                    "torch_rng": torch.get_rng_state(),
                    "states": [dataclasses.asdict(s) for s in states],  # plain values: read back with weights_only
                },
            )
        if stop_after is not None and epoch >= stop_after:
            raise Interrupted(f"stopped after epoch {epoch}")
    for state in states:
        if state.best_model is None:
            raise RuntimeError(f"seed {state.seed}: no epoch produced a finite validation score")
    checkpoint.unlink(missing_ok=True)
    return states
