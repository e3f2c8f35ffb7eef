"""Experiments are config entries: each overrides a few learning or window settings.

Phase-1 jobs are keyed by their own settings (not by experiment), so experiments that differ only
in phase-2 or window settings share one phase-1 model per seed.
"""

from __future__ import annotations

import copy

from xmodal.core.channels import CHANNELS
from xmodal.core.digests import digest
from xmodal.core.errors import InputError
from xmodal.learn.runs import TRANSFER_STRATEGIES, parse_run
from xmodal.raw.metadata import select_channels

PHASE1_OVERRIDES = {"alpha": "alpha", "beta": "beta", "latent_dim": "latent_dim", "phase1_epochs": "epochs"}
PHASE2_OVERRIDES = {
    "hidden": "hidden",
    "phase2_epochs": "epochs",
    "shape_loss": "shape_loss",
    "loss_balance": "loss_balance",
    "train_sequences": "train_sequences",
    "channels": "channels",
}
# phase-2 settings the references share with the paper's model: same data, split, curve and latent size
SHARED_WITH_REFERENCES = (
    "train_sequences",
    "val_sequences_per_object",
    "curve_every",
    "distill_weight",
    "hidden",
    "channels",
)
# transfer strategies that read the visual latent of every training window (transfer artifact)
LATENT_STRATEGIES = ("distill", "init_state")
DATA_EFFICIENCY_PREFIX = "train_seq_"
TWIN_CHANNELS = [(c["name"], c["group"]) for c in CHANNELS]  # (name, group): the twin records all 30


def experiment_overrides(config: dict) -> dict:
    """config.experiments plus one experiment per size of the data-efficiency axis (train_seq_<n>)."""
    axis = config["data_efficiency"]
    generated = {
        f"{DATA_EFFICIENCY_PREFIX}{size}": {
            "train_sequences": size,
            "strategies": axis["strategies"],
            "seeds": axis["seeds"],
        }
        for size in axis["sizes"]
    }
    clash = sorted(set(generated) & set(config["experiments"]))
    if clash:
        raise InputError("config: experiments", f"{clash} are the data-efficiency axis's own names: rename them")
    return {**config["experiments"], **generated}


def needs_pool(config: dict, exp: dict) -> bool:
    """Whether an experiment trains on more sequences than the twin's train split holds: the twin then
    records the rest on demand (the pool split); a recorded dataset has the ones it has, which training checks."""
    wanted = exp["phase2"]["train_sequences"]
    simulated = config["simulation"]["sequences_per_object"]["train"]
    return config["data"]["source"] == "simulate" and wanted is not None and wanted > simulated


def data_efficiency_experiments(config: dict) -> list[str]:
    return [f"{DATA_EFFICIENCY_PREFIX}{size}" for size in config["data_efficiency"]["sizes"]]


def resolve(config: dict, name: str) -> dict:
    """The full settings of one experiment: phase1, phase2, references, windows, strategies, seeds,
    phase1_key, and runs: the training settings of each strategy (run_settings).

    Seeds: the experiment's own, else learning.seeds for the reproduction and learning.ablation_seeds
    for every other experiment."""
    over = experiment_overrides(config)[name] or {}
    learning = config["learning"]
    phase1 = copy.deepcopy(learning["phase1"])
    phase2 = {**copy.deepcopy(learning["phase2"]), "train_sequences": None}  # None: every training sequence
    for key, target in PHASE1_OVERRIDES.items():
        if key in over:
            phase1[target] = over[key]
    for key, target in PHASE2_OVERRIDES.items():
        if key in over:
            phase2[target] = over[key]
    if "latent_dim" in over and "hidden" not in over:
        phase2["hidden"] = over["latent_dim"]  # keep the LSTM in the latent's space
    windows = {
        "length": over.get("window_length", config["windows"]["length"]),
        "stride": over.get("stride", config["windows"]["stride"]),
    }
    strategies = list(over.get("strategies", learning["strategies"]))
    references = copy.deepcopy(learning["references"])
    return {
        "name": name,
        "phase1": phase1,
        "phase2": phase2,
        "references": references,
        "runs": {run: run_settings(run, phase2, references) for run in strategies},
        "windows": windows,
        "windows_key": f"L{windows['length']}_S{windows['stride']}",
        "strategies": strategies,
        "seeds": list(over.get("seeds", learning["seeds" if name == config["reproduce"] else "ablation_seeds"])),
        "phase1_key": phase1_key(phase1),
    }


def without_vision(exp: dict) -> dict:
    """The experiment on a dataset without phase 1 (no snapshots, or recordings labelled by tables):
    the runs that start from the visual latent are left out; the baseline and the references stay
    (an experiment of transfer runs only is left with none)."""
    kept = [run for run in exp["strategies"] if parse_run(run)[1] not in TRANSFER_STRATEGIES]
    return {**exp, "strategies": kept, "runs": {run: exp["runs"][run] for run in kept}}


def run_settings(run: str, phase2: dict, references: dict) -> dict:
    """What one run trains with (the params of its job, so that only what changed reruns): the paper's
    model takes learning.phase2; a reference takes its own section plus the settings it shares."""
    model, _ = parse_run(run)
    if model == "lstm":
        return {"model": model, **phase2}
    shared = {key: phase2[key] for key in SHARED_WITH_REFERENCES}
    if model == "trees":
        split = {key: shared[key] for key in ("train_sequences", "val_sequences_per_object", "channels")}
        return {"model": model, **split, **references[model]}
    return {"model": model, **shared, **references[model], "shape_loss": "class"}


def phase1_key(phase1: dict) -> str:
    return f"a{phase1['alpha']}_b{phase1['beta']}_z{phase1['latent_dim']}_{digest(phase1)[:6]}"


def check_experiments(config: dict) -> None:
    steps = config["simulation"]["sequence_steps"]
    known = set(experiment_overrides(config))
    if config["reproduce"] not in known:
        raise InputError("config: reproduce", f"{config['reproduce']!r} is not an entry of experiments")
    for axis, names in config["ablations"].items():
        unknown = sorted(set(names) - known)
        if unknown:
            raise InputError(f"config: ablations.{axis}", f"unknown experiment(s) {unknown}")
    used = (
        {config["reproduce"]}
        | {n for names in config["ablations"].values() for n in names}
        | set(data_efficiency_experiments(config))
    )
    for name in sorted(used):
        exp = resolve(config, name)
        where = f"config: experiments.{name}"
        if exp["windows"]["length"] > steps:
            raise InputError(
                f"{where}.window_length",
                f"{exp['windows']['length']} steps is longer than simulation.sequence_steps ({steps})",
            )
        if config["data"]["source"] == "simulate":  # a recorded dataset's channels are known once it is read
            own = "channels" in (experiment_overrides(config)[name] or {})
            setting = f"{where}.channels" if own else "config: learning.phase2.channels"
            select_channels(TWIN_CHANNELS, exp["phase2"]["channels"], setting)
        uses_transfer = any(parse_run(run)[1] in TRANSFER_STRATEGIES for run in exp["strategies"])
        patch = config["learning"]["references"]["gru"]["patch_steps"]
        if any(parse_run(run)[0] == "gru" for run in exp["strategies"]) and patch > exp["windows"]["length"]:
            raise InputError(
                "config: learning.references.gru.patch_steps",
                f"patches of {patch} steps do not fit the {exp['windows']['length']}-step windows of "
                f"experiment {name}: the GRU reads at least one whole patch",
            )
        if needs_pool(config, exp):
            simulated = config["simulation"]["sequences_per_object"]["train"]
            latent = sorted(r for r in exp["strategies"] if parse_run(r)[1] in LATENT_STRATEGIES)
            if latent:
                raise InputError(
                    f"{where}.strategies",
                    f"{latent} read the visual latent of every training window, which exists for the "
                    f"{simulated} sequences of the train split only; use them up to train_sequences: {simulated}",
                )
        if uses_transfer and exp["phase2"]["hidden"] != exp["phase1"]["latent_dim"]:
            raise InputError(
                f"{where}",
                f"phase-2 hidden size {exp['phase2']['hidden']} does not fit the phase-1 latent "
                f"({exp['phase1']['latent_dim']}): transfer strategies {exp['strategies']} need them equal",
            )
