"""Phase 2 and its baseline: the haptic-audio LSTM on sensor windows, under a transfer strategy;
and the GRU reference, trained by the same code on the same windows, splits and seeds."""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from xmodal.core import targets as tg
from xmodal.core.artifacts import load_tensors
from xmodal.core.errors import InputError
from xmodal.datasets.splits import sequence_keys, validation_sequences
from xmodal.learn.loop import configure_torch, fit
from xmodal.learn.metrics import collapse_flags, recognition_metrics
from xmodal.learn.model_file import HapticModelInfo, read_haptic, save_haptic
from xmodal.learn.models.haptic import HapticLSTM, StackedHapticLSTM
from xmodal.learn.models.outputs import (
    CHANCE_FLOOR,
    TERMS,
    balanced_loss,
    chance_losses,
    chance_scaled,
    loss_terms,
    prediction_error,
    recognition_loss,
)
from xmodal.learn.models.reference import FunctionalStack, GRUReference
from xmodal.learn.models.stack import LossWeighted
from xmodal.learn.runs import parse_run
from xmodal.learn.settings import Architecture, HapticSettings
from xmodal.learn.transfer import MATCHING_LAYERS, transferred_state
from xmodal.raw.metadata import DatasetMetadata, select_channels

log = logging.getLogger("xmodal.phase2")


def first_sequences(windows: dict, per_object: int, where: str) -> np.ndarray:
    """Mask of the windows whose sequence is among the first per_object of its object, by recording
    name (the twin numbers them; its pool continues the train split's numbering)."""
    keep = np.zeros(len(windows["object"]), dtype=bool)
    for obj in np.unique(windows["object"]):
        rows = windows["object"] == obj
        recordings = np.unique(windows["recording"][rows])
        if len(recordings) < per_object:
            raise InputError(
                where, f"{obj} has {len(recordings)} training sequences; train_sequences asks for {per_object}"
            )
        keep |= rows & np.isin(windows["recording"], recordings[:per_object])
    return keep


PER_WINDOW = ("X", "y", "recording", "object", "end_step")  # the other fields of a window set name its columns


def training_windows(sets: dict, per_object: int | None) -> tuple[dict, np.ndarray | None]:
    """The window sets with 'train' cut to the first per_object sequences of each object (None: all),
    drawn from the train split, then from the pool of extra sequences; the pool leaves the sets.

    Also returns which rows of the train split the training windows are (the transfer artifact's
    latents follow them), or None where some come from the pool, which has no latents."""
    sets = {split: {key: d[key] for key in d.files} if hasattr(d, "files") else d for split, d in sets.items()}
    pool = sets.pop("pool", None)
    train = sets["train"]
    if per_object is None:
        return sets, np.arange(len(train["y"]))
    joined = dict(train)
    if pool is not None:
        joined.update({key: np.concatenate([train[key], pool[key]]) for key in PER_WINDOW})
    keep = first_sequences(joined, per_object, "config: train_sequences")
    sets["train"] = {**joined, **{key: joined[key][keep] for key in PER_WINDOW}}
    from_train = not keep[len(train["y"]) :].any()
    return sets, (np.flatnonzero(keep) if from_train else None)


def training_sets(
    windows: dict, channels: str | list[str], train_sequences: int | None, meta: DatasetMetadata
) -> tuple[dict, np.ndarray | None]:
    """The window sets a run trains and is scored on: rows cut by training_windows (train_sequences
    per object, None: all), inputs cut to the channels it reads ('all', or channel and group names
    of the dataset)."""
    sets, train_rows = training_windows({split: np.load(path) for split, path in windows.items()}, train_sequences)
    names = [str(c) for c in sets["train"]["channels"]]  # the dataset's channels: windows are cut from them
    chosen = select_channels(meta.channel_groups, channels, "config: channels")
    if chosen != names:
        columns = [names.index(c) for c in chosen]
        sets = {split: {**d, "X": d["X"][:, :, columns], "channels": np.array(chosen)} for split, d in sets.items()}
    return sets, train_rows


def new_model(n_channels: int, arch: Architecture, shape_values: list[float]) -> torch.nn.Module:
    """An untrained model of arch.model: the paper's LSTM (under its shape loss) or the GRU."""
    if arch.model == "gru":
        return GRUReference(
            n_channels,
            arch.units,
            arch.hidden,
            shape_values,
            arch.patch_steps,
            arch.step_encoder,
            arch.summary_readout,
            arch.dropout,
        )
    values = shape_values if arch.shape_loss == "class" else None
    return HapticLSTM(n_channels, arch.encoder_hidden, arch.hidden, values)


def build_model(
    n_channels: int, arch: Architecture, strategy: str, transfer: dict | None, shape_values: list[float]
) -> torch.nn.Module:
    model = new_model(n_channels, arch, shape_values)
    if strategy == "none":
        return model
    if transfer is None:
        raise InputError("config: learning.strategies", f"strategy {strategy!r} needs the phase-1 transfer artifact")
    if transfer["latent_dim"] != arch.hidden:
        raise InputError(
            "config: learning.phase2.hidden",
            f"phase-1 latent size {transfer['latent_dim']} does not fit the phase-2 model ({arch.hidden} latent units)",
        )
    # the GRU has no layer of the phase-1 encoder's shape: only the head transfers
    layers = MATCHING_LAYERS if arch.model == "lstm" else {k: v for k, v in MATCHING_LAYERS.items() if "head" in k}
    own = model.state_dict()
    state = transferred_state(own, transfer["state"], layers)
    model.load_state_dict(state)
    log.info("%s: initialised %s from phase 1", strategy, sorted(k for k in own if state[k] is not own[k]))
    return model


def new_stack(arch: Architecture, states: list[dict]) -> torch.nn.Module:
    """K models of one architecture as one trainable stack."""
    if arch.model == "gru":
        return FunctionalStack(
            new_model(len(states[0]["input_mean"]), arch, states[0]["shape_values"].tolist()), states
        )
    return StackedHapticLSTM(states)


PREDICT_CHUNK = 128  # windows per model per forward pass in evaluation: bounds the memory of K models


def predict(stack: torch.nn.Module, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
    """The stack's outputs for windows x (A, N, T, C), or (N, T, C) shared by all A models; h0 (A, N, H)."""
    n = x.shape[-3]
    parts = []
    for start in range(0, n, PREDICT_CHUNK):
        rows = slice(start, start + PREDICT_CHUNK)
        xs = x[:, rows] if x.dim() == 4 else x[rows].expand(len(stack), -1, -1, -1)
        parts.append(stack(xs, None if h0 is None else h0[:, rows]))
    return {name: torch.cat([part[name] for part in parts], dim=1) for name in parts[0]}


def curve_windows(windows, every: int) -> np.ndarray:
    """Every `every`-th window of each test sequence, its last included: what the per-epoch test curve
    reads. Neighbouring windows overlap by length - stride steps, so a subset traces the same curve
    for a fraction of the cost; final metrics use every window."""
    keys = sequence_keys(windows["object"], windows["recording"])
    picked = []
    for key in np.unique(keys):
        rows = np.flatnonzero(keys == key)
        rows = rows[np.argsort(windows["end_step"][rows], kind="stable")]
        picked.extend(rows[::-1][::every])
    return np.sort(np.asarray(picked, dtype=np.int64))


def _per_model(values: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """values (A, N, ...) taken at each model's own positions idx (A, B) -> (A, B, ...)."""
    idx = idx.to(values.device)  # the loop's shuffled positions come from CPU generators
    return values[torch.arange(len(idx), device=idx.device)[:, None], idx]


SEED_FILES = {
    "model": "model.pt",
    "history": "history.csv",
    "metrics": "metrics.json",
    "predictions": "predictions.parquet",
}


def seed_outputs(folder: Path | str, seed: int) -> dict:
    """The files one seed of a phase-2 job writes: <folder>/seed<N>/{model.pt, history.csv, ...}."""
    return {key: str(Path(folder) / f"seed{seed}" / name) for key, name in SEED_FILES.items()}


@dataclass(frozen=True)
class RunData:
    """What every seed group of a run reads: the window sets, their tensors on the device, the rows of
    the train split they hold (None: some come from the pool), the files they came from (the
    checkpoint's digest) and the dataset's description."""

    sets: dict
    x: dict  # split -> windows (N, T, C)
    y: dict  # split -> targets in the model's scale (N, 5)
    classes: dict  # split -> shape class indices (N,)
    train_rows: np.ndarray | None
    files: list
    meta: DatasetMetadata
    device: torch.device


@dataclass(frozen=True)
class SeedGroup:
    """Seeds that train as one stack (same number of training windows): each seed's validation mask,
    transfer artifact (None for none) and output files, and the group's checkpoint."""

    seeds: list[int]
    masks: list[np.ndarray]
    transfers: list
    outs: list[dict]
    checkpoint: Path


def train_haptic(
    windows: dict,
    transfers: list,
    strategy: str,
    meta: DatasetMetadata,
    params: dict | HapticSettings,
    seeds: list[int],
    outs: list[dict],
    *,
    window: dict,
    scalers: Path | str,
    checkpoint: Path | str,
    stop_after: int | None = None,
) -> list[dict]:
    """Train one phase-2 model per seed under one run (strategy), the seeds as one batched computation.

    strategy: a run name of learn.runs.RUNS other than 'trees': the paper's LSTM under a transfer
    strategy, or the GRU reference (params' model says which, with its own settings).
    windows: {'train', 'test', optional 'untrained'} npz paths. transfers: the transfer artifact of
    each seed (None for the baseline). params: the run's settings (learn.settings.HapticSettings, or
    a mapping it checks). outs: each seed's model, history, metrics and predictions paths. window
    (length, stride) and the scalers file the windows were cut with are recorded in the model files
    (learn.model_file). Seeds whose validation split leaves the same number of training windows
    train together; other counts train as own groups.
    """
    settings = HapticSettings.parse(params)
    model, _ = parse_run(strategy)
    if model != settings.model:
        raise InputError(
            f"config: learning.strategies: {strategy}", f"is a {model} run, its settings are for {settings.model}"
        )
    device = configure_torch(seeds[0], settings.threads)
    channels = settings.channels if isinstance(settings.channels, str) else list(settings.channels)
    sets, train_rows = training_sets(windows, channels, settings.train_sequences, meta)
    train = sets["train"]
    masks = [
        validation_sequences(train["recording"], train["object"], settings.val_sequences_per_object, seed)
        for seed in seeds
    ]
    groups: dict[int, list[int]] = {}
    for k, mask in enumerate(masks):
        groups.setdefault(int((~mask).sum()), []).append(k)
    data = RunData(
        sets=sets,
        x={s: torch.from_numpy(d["X"]).to(device) for s, d in sets.items()},
        y={s: torch.from_numpy(tg.to_model(d["y"], meta.box_inner_mm)).to(device) for s, d in sets.items()},
        classes={
            s: torch.from_numpy(tg.shape_class(d["y"][:, 4], meta.shape_values)).to(device) for s, d in sets.items()
        },
        train_rows=train_rows,
        files=list(windows.values()),
        meta=meta,
        device=device,
    )
    info = HapticModelInfo.describe(strategy, window, meta, train["channels"], train["targets"], scalers)
    metrics = [None] * len(seeds)
    for number, members in enumerate(groups.values()):
        group = SeedGroup(
            seeds=[seeds[k] for k in members],
            masks=[masks[k] for k in members],
            transfers=[transfers[k] for k in members],
            outs=[outs[k] for k in members],
            checkpoint=Path(checkpoint) if len(groups) == 1 else Path(f"{checkpoint}.group{number}"),
        )
        for k, result in zip(members, _train_group(data, group, settings, info, stop_after)):
            metrics[k] = result
    return metrics


def _train_group(
    data: RunData, group: SeedGroup, settings: HapticSettings, info: HapticModelInfo, stop_after: int | None
) -> list[dict]:
    """Train one group's seeds as one stack and write each seed's files; info names the run."""
    run, sets, meta, device = info.strategy, data.sets, data.meta, data.device
    _, strategy = parse_run(run)
    x, y, cls, train_rows = data.x, data.y, data.classes, data.train_rows
    arch, seeds = settings.architecture, group.seeds
    transfers = [load_tensors(path, "transfer artifact") if path else None for path in group.transfers]
    fit_idx = torch.stack([torch.from_numpy(np.flatnonzero(~m)) for m in group.masks]).to(device)
    val_idx = torch.stack([torch.from_numpy(np.flatnonzero(m)) for m in group.masks]).to(device)
    curve_idx = torch.from_numpy(curve_windows(sets["test"], settings.curve_every)).to(device)
    if strategy in ("init_state", "distill") and train_rows is None:
        raise InputError(
            "config: train_sequences", f"{strategy} needs visual latents, which the pool's training sequences lack"
        )

    def latents(key: str, split: str) -> torch.Tensor:
        """Each model's visual latents of a split's windows, (A, N, latent); train: the rows it trains on."""
        values = torch.stack([t[key][split] for t in transfers])
        return (values[:, torch.from_numpy(train_rows)] if split == "train" else values).to(device)

    h0 = {s: latents("latent_start", s) for s in sets} if strategy == "init_state" else {}
    aim = latents("latent_end", "train") if strategy == "distill" else None

    def initial_state(k: int) -> dict:
        torch.manual_seed(seeds[k])  # each model starts as it would alone
        # class k of shape_class() is the k-th smallest label value
        model = build_model(sets["train"]["X"].shape[2], arch, strategy, transfers[k], sorted(meta.shape_values))
        model.set_input_scaling(x["train"][fit_idx[k]])
        return model.state_dict()

    stack = new_stack(arch, [initial_state(k) for k in range(len(seeds))])
    balance = settings.loss_balance
    if balance == "uncertainty":
        stack = LossWeighted(stack, len(TERMS))
    stack = stack.to(device)
    if balance != "none":
        # each model's constant-predictor loss per term, on its own training windows
        n_classes = len(meta.shape_values) if arch.shape_loss == "class" else None
        chance = chance_losses(y["train"][fit_idx], cls["train"][fit_idx], n_classes)
        if not (chance > CHANCE_FLOOR).any(-1).all():
            raise InputError(run, "no target varies over the training windows: there is nothing to learn")

    def objective(out, idx, models) -> dict:
        """The loss a model trains on: the plain sum (none), or a balanced one with its scaled terms."""
        if balance == "none":
            return {"loss": recognition_loss(out, y["train"][idx], cls["train"][idx])}
        terms = loss_terms(out, y["train"][idx], cls["train"][idx])
        log_var = stack.log_var if balance == "uncertainty" else None
        scaled = chance_scaled(terms, chance[models])  # 1: no better than a constant
        return {"loss": balanced_loss(terms, chance[models], log_var), **dict(zip(TERMS, scaled.unbind(-1)))}

    def step(batch, models):
        idx = _per_model(fit_idx[models], batch)
        start = _per_model(h0["train"][models], idx) if h0 else None
        out = stack(x["train"][idx], start)
        result = objective(out, idx, models)
        loss = result["loss"]
        # 'prediction': the paper's error of the five outputs, comparable across shape losses
        result["prediction"] = prediction_error(out["prediction"], y["train"][idx])
        if aim is not None:
            align = ((out["hidden"] - _per_model(aim[models], idx)) ** 2).sum(-1).mean(-1)
            result["loss"] = loss + settings.distill_weight * align
            result["distill"] = align
        return result

    def evaluate(models):
        idx = val_idx[models]
        val_start = _per_model(h0["train"][models], idx) if h0 else None
        val = predict(stack, x["train"][idx], val_start)
        test_start = h0["test"][models][:, curve_idx] if h0 else None
        test = predict(stack, x["test"][curve_idx], test_start)["prediction"]
        if balance == "none":
            scores = {"val_score": recognition_loss(val, y["train"][idx], cls["train"][idx])}
        else:
            # selection and stopping read the chance-scaled loss on the validation windows, scaled by
            # the training windows' constant predictor; under uncertainty too, since the learned
            # weights move from epoch to epoch and would make epochs incomparable
            terms = loss_terms(val, y["train"][idx], cls["train"][idx])
            scores = {"val_score": balanced_loss(terms, chance[models])}
        scores["val_prediction"] = prediction_error(val["prediction"], y["train"][idx])
        scores["test_prediction"] = prediction_error(test, y["test"][curve_idx])
        if balance != "none":
            scaled = chance_scaled(terms, chance[models])
            scores.update({f"val_{name}": value for name, value in zip(TERMS, scaled.unbind(-1))})
        if balance == "uncertainty":
            scores.update({f"weight_{name}": w for name, w in zip(TERMS, torch.exp(-stack.log_var).unbind(-1))})
        return scores

    # the per-epoch test curve's value before any training step: where "starts training lower" begins
    # (no randomness is drawn, so training goes on exactly as without it)
    stack.eval()
    with torch.no_grad():
        initial = evaluate(list(range(len(seeds))))["test_prediction"].double().cpu().tolist()
    states = fit(
        stack,
        lambda parameters: torch.optim.Adam(parameters, lr=settings.lr, fused=True),  # one kernel per tensor
        fit_idx.shape[1],
        settings.batch_size,
        step,
        evaluate,
        settings.epochs,
        settings.patience,
        seeds,
        group.checkpoint,
        {**settings.to_dict(), "strategy": run},
        stop_after=stop_after,
        inputs=[*data.files, *(p for p in group.transfers if p)],
        min_epochs=settings.min_epochs,
    )
    # a resumed run's earlier best states were read back on the CPU
    best = new_stack(arch, [{k: v.to(device) for k, v in state.best_model.items()} for state in states]).eval()
    with torch.no_grad():
        raw = {split: predict(best, x[split], h0.get(split))["prediction"].cpu().numpy() for split in sets}
    predictions = {split: [tg.from_model(p, meta.box_inner_mm) for p in raw[split]] for split in sets}

    results = []
    for k, (state, out) in enumerate(zip(states, group.outs)):
        Path(out["model"]).parent.mkdir(parents=True, exist_ok=True)
        metrics = {
            "strategy": run,
            "seed": state.seed,
            "best_epoch": state.best_epoch,
            "epochs_run": state.epoch,
            "resumed_at": state.resumed_at,
            "train_sequences_per_object": settings.train_sequences,
            "train_windows": int(fit_idx.shape[1]),
            "val_windows": int(val_idx.shape[1]),
            "initial_test_prediction": initial[k],
            **{
                split: recognition_metrics(d["y"], predictions[split][k], d["object"], meta)
                for split, d in sets.items()
            },
            "collapsed": flag_collapse(
                run, state.seed, sets["train"], predictions["train"][k], fit_idx[k].cpu(), val_idx[k].cpu(), meta
            ),
        }
        save_haptic(
            out["model"],
            state.best_model,
            {**settings.to_dict(), "seed": state.seed},
            int(sets["train"]["X"].shape[2]),
            info,
        )
        pd.DataFrame(state.history).to_csv(out["history"], index=False)
        prediction_table(sets, predictions, k).to_parquet(out["predictions"], index=False)
        Path(out["metrics"]).write_text(json.dumps(metrics, indent=2))
        log.info(
            "phase 2 (%s, seed %d) done: best epoch %d, test %s",
            run,
            state.seed,
            state.best_epoch,
            metrics["test"],
        )
        results.append(metrics)
    return results


def flag_collapse(run: str, seed: int, train: dict, pred: np.ndarray, fit, val, meta: DatasetMetadata) -> dict:
    """learn.metrics.collapse_flags of one seed's predictions on the train split (fit, val: row
    indices), with a warning naming the run, the seed and each target answered by a constant."""
    flags = collapse_flags(train["y"], pred, train["object"], np.asarray(fit), np.asarray(val), meta)
    which = [name for name, flag in flags.items() if flag]
    if which:
        log.warning("%s, seed %d: constant validation predictions for %s (collapsed)", run, seed, which)
    return flags


def prediction_table(sets: dict, predictions: dict, k: int) -> pd.DataFrame:
    """Model k's predictions with the truth, one row per window of every split."""
    tables = []
    for split, data in sets.items():
        pred = predictions[split][k]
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
    return pd.concat(tables, ignore_index=True)


def load_haptic(path) -> tuple[torch.nn.Module, HapticModelInfo]:
    """A trained phase-2 model (the paper's LSTM or the GRU reference) from its model.pt, with what it
    needs to be used."""
    saved = read_haptic(path)
    values = saved["model"].get("shape_values")
    try:
        arch = Architecture.of_saved(saved["params"])
        model = new_model(saved["n_channels"], arch, [] if values is None else values.tolist())
        model.load_state_dict(saved["model"])
    except (KeyError, RuntimeError) as err:
        raise InputError(path, f"its weights do not fit the model it describes ({err})") from err
    return model.eval(), saved["info"]
