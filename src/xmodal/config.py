"""Checks on the workflow config that a JSON schema cannot express; each names the key at fault."""

from __future__ import annotations

import re
from pathlib import Path

import jsonschema
import yaml

from xmodal.core.errors import InputError, check_finite
from xmodal.core.sources import visible_files
from xmodal.core.yamlfile import expanded_size
from xmodal.datasets.learnability import HoldOut, check_something_to_learn
from xmodal.learn.experiments import check_experiments, resolve
from xmodal.learn.runs import parse_run
from xmodal.raw.format import LABEL_TABLE, sequence_shard, snapshot_shard
from xmodal.raw.metadata import read_metadata
from xmodal.raw.objects import ObjectSet


def typed_overrides(value, schema: dict, root: dict | None = None):
    """`value` with the strings the schema wants as numbers, booleans or null given those types.

    `snakemake --config key='{a: 1}'` reads nested values with YAML's base loader, so every scalar
    inside arrives as a string (and a top-level `dataset=123` as an int). A value changes type only
    where the schema asks for another one and the text spells exactly that (decimal integers, floats
    as Python reads them, true/false, null/~); anything else is left for the schema to reject.
    """
    root = root or schema
    if "$ref" in schema:
        schema = {**_resolve(root, schema["$ref"]), **{k: v for k, v in schema.items() if k != "$ref"}}
    options = schema.get("oneOf", []) + schema.get("anyOf", [])
    for option in options:  # the first option the converted value satisfies
        candidate = typed_overrides(value, option, root)
        if jsonschema.Draft202012Validator({**option, "$defs": root.get("$defs", {})}).is_valid(candidate):
            return candidate
    if isinstance(value, dict):
        properties, extra = schema.get("properties", {}), schema.get("additionalProperties")
        return {
            k: typed_overrides(v, properties.get(k, extra if isinstance(extra, dict) else {}), root)
            for k, v in value.items()
        }
    if isinstance(value, list) and isinstance(schema.get("items"), dict):
        return [typed_overrides(v, schema["items"], root) for v in value]
    types = _types(schema)
    if isinstance(value, int | float) and not isinstance(value, bool) and types == {"string"}:
        return str(value)
    if isinstance(value, str) and "null" in types and value.strip() in ("null", "Null", "NULL", "~"):
        return None
    if isinstance(value, str) and types and "string" not in types:
        if types & {"array", "object"}:
            try:
                parsed = yaml.safe_load(value)
            except yaml.YAMLError:
                return value
            return typed_overrides(parsed, schema, root) if isinstance(parsed, list | dict) else value
        return _scalar(value, types)
    return value


def _scalar(text: str, types: set[str]):
    """`text` as the first scalar type of the schema it spells exactly; the text itself otherwise."""
    word = text.strip()
    if "null" in types and word in ("null", "Null", "NULL", "~"):
        return None
    if "boolean" in types and word in ("true", "True", "TRUE", "false", "False", "FALSE"):
        return word.lower() == "true"
    if types & {"integer", "number"} and re.fullmatch(r"[-+]?[0-9]+", word):
        return int(word)
    if "number" in types:
        try:
            return float(word)
        except ValueError:
            pass
    return text


MAX_CONFIG_VALUES = 100_000


def check_config_size(config: dict) -> None:
    """A config whose YAML aliases expand to an enormous tree would hang validation: refuse it first."""
    try:
        size = expanded_size(config, MAX_CONFIG_VALUES)
    except RecursionError as err:
        raise InputError("config", "refers to itself through a YAML alias") from err
    if size > MAX_CONFIG_VALUES:
        raise InputError("config", f"expands to more than {MAX_CONFIG_VALUES} values (YAML aliases?)")


def check_finite_config(config: dict) -> None:
    """NaN and infinity are never meant: JSON schema lets them through as numbers, so refuse them here."""
    check_finite(config, "config")


def _strict_integer(_checker, value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


# JSON schema counts 100.0 as an integer; the workflow would then name files L100.0_S50 and ask for
# inputs no rule makes. The config's integers must be written as integers.
STRICT_VALIDATOR = jsonschema.validators.extend(
    jsonschema.Draft202012Validator,
    type_checker=jsonschema.Draft202012Validator.TYPE_CHECKER.redefine("integer", _strict_integer),
)


def check_integers(config: dict, schema: dict) -> None:
    """Refuse a float (even a whole one) where the schema asks for an integer, naming the key."""
    for error in STRICT_VALIDATOR(schema).iter_errors(config):
        if error.validator == "type" and isinstance(error.instance, float):
            key = ".".join(map(str, error.absolute_path))
            raise InputError(
                f"config: {key}", f"{error.instance!r} is not an integer: write it without a decimal point"
            )


def _types(schema: dict) -> set[str]:
    kind = schema.get("type", [])
    return {kind} if isinstance(kind, str) else set(kind)


def _resolve(root: dict, ref: str) -> dict:
    node = root
    for part in ref.removeprefix("#/").split("/"):
        node = node[part]
    return node


def check_config(config: dict, objects: ObjectSet) -> None:
    sim, win = config["simulation"], config["windows"]
    if win["length"] > sim["sequence_steps"]:
        raise InputError(
            "config: windows.length",
            f"{win['length']} steps is longer than simulation.sequence_steps ({sim['sequence_steps']})",
        )
    substeps = 1.0 / (sim["rate_hz"] * sim["physics_timestep_s"])
    if abs(substeps - round(substeps)) > 1e-6:
        raise InputError("config: simulation.physics_timestep_s", f"must divide the sensor period 1/{sim['rate_hz']} s")
    frame_every = sim["rate_hz"] / sim["frame_rate_hz"]
    if abs(frame_every - round(frame_every)) > 1e-6 or frame_every < 1:
        raise InputError("config: simulation.frame_rate_hz", f"must divide simulation.rate_hz ({sim['rate_hz']})")
    for key in ("move_s", "pause_s"):
        lo, hi = sim["motion"][key]
        if lo > hi:
            raise InputError(f"config: simulation.motion.{key}", f"[{lo}, {hi}] is not an interval")
    if sim["motion"]["move_s"][0] <= 0:
        raise InputError("config: simulation.motion.move_s", "moves must last more than 0 s")
    norm = config["normalise"]
    if not norm["low"] < norm["high"]:
        raise InputError("config: normalise", f"low ({norm['low']}) must be below high ({norm['high']})")
    if any(a > b for a, b in zip(config["labelling"]["hsv_lower"], config["labelling"]["hsv_upper"])):
        raise InputError("config: labelling.hsv_lower", "every lower HSV bound must be at most the upper one")
    data = config["data"]
    if (data["source"] == "path") != bool(data["path"]):
        raise InputError("config: data.path", "must name the raw folder when data.source is path, and only then")
    chosen = data["objects"]
    if chosen != "all":
        known = {o.id for o in objects.objects}
        unknown = sorted(set(chosen) - known)
        if unknown:
            raise InputError("config: data.objects", f"unknown object id(s) {unknown}")
    if not selected_objects(config, objects, "train"):
        raise InputError("config: data.objects", "selects no training object")
    if data["source"] == "simulate":
        for oid in selected_objects(config, objects, "train") + selected_objects(config, objects, "untrained"):
            missing = objects.get(oid).missing_for_twin()
            if missing:
                raise InputError(
                    f"config: data.objects_file ({data['objects_file']})",
                    f"object {oid!r} lacks {missing}, which the twin needs to simulate it",
                )
    check_comparisons(config["claims"]["comparisons"])
    check_experiments(config)


def check_comparisons(comparisons: list) -> None:
    """Each declared comparison is a transfer run against the same model trained from scratch."""
    for treated, control in comparisons:
        (model, strategy), (control_model, control_strategy) = parse_run(treated), parse_run(control)
        if model != control_model or strategy == "none" or control_strategy != "none":
            raise InputError(
                "config: claims.comparisons",
                f"[{treated}, {control}] must be a transfer run and the same model from scratch (e.g. [head, none])",
            )


def selected_objects(config: dict, objects: ObjectSet, which: str) -> list[str]:
    """Ids of the chosen objects of one set ('train' or 'untrained'), in file order."""
    chosen = config["data"]["objects"]
    return [i for i in objects.ids(which) if chosen == "all" or i in chosen]


def check_raw_folder(root: Path | str, train_ids: list[str], untrained_ids: list[str]) -> list[str]:
    """Check that an existing raw folder holds the selected objects; return the untrained ids it has.

    The untrained split is optional as a whole (a lab may have recorded none); any other missing
    shard is an InputError naming the folder.
    """
    root = Path(root)
    if not root.is_dir():
        raise InputError(root, "data.path is not a folder")
    meta_path = root / "dataset.yaml"
    if not meta_path.is_file():
        raise InputError(meta_path, "the raw folder has no dataset.yaml (see docs/raw-format.md)")
    known = set(read_metadata(meta_path).object_ids)
    unknown = sorted(set(train_ids + untrained_ids) - known)
    if unknown:
        raise InputError(
            meta_path, f"does not describe the selected object(s) {unknown}; choose others with data.objects"
        )
    has_untrained = (root / "sequences" / "untrained").is_dir()
    shards = [sequence_shard(root, s, o) for s in ("train", "test") for o in train_ids]
    if (root / "snapshots").is_dir():  # optional as a whole: without snapshots there is no phase 1
        shards += [snapshot_shard(root, s, o) for s in ("train", "test") for o in train_ids]
    shards += [sequence_shard(root, "untrained", o) for o in untrained_ids if has_untrained]
    missing = [str(p) for p in shards if not p.is_dir()]
    if missing:
        raise InputError(root, f"{len(missing)} shard folder(s) missing, e.g. {missing[:3]}")
    for shard in shards:  # a link that leads nowhere, named before Snakemake takes it for a missing input
        visible_files(shard)
    check_training_sequences(root, train_ids)
    return untrained_ids if has_untrained else []


def check_training_sequences(root: Path, train_ids: list[str]) -> None:
    """Phase 2 holds one whole training sequence per object out for validation: each training object
    needs at least two recordings in sequences/train, checked before any job rather than after the
    data stages."""
    counts = {
        o: sum(1 for p in sequence_shard(root, "train", o).iterdir() if p.is_dir() and not p.name.startswith("."))
        for o in train_ids
    }
    short = {o: n for o, n in counts.items() if n < 2}
    if short:
        raise InputError(
            root / "sequences" / "train",
            f"phase 2 needs at least two training sequences per object (one is held out for validation); "
            f"recordings per object: {short}. Record more, move test recordings into train, or leave the "
            "object out with data.objects",
        )


def check_learnable(raw: Path | str, train_ids: list[str], experiments: dict[str, dict]) -> None:
    """Before any job: a recorded dataset must leave phase 2 a varying target after each experiment's
    validation hold-out, for every seed (datasets.learnability); every model holds the same sequences out."""
    plans = [
        HoldOut(
            experiment=name,
            seeds=tuple(exp["seeds"]),
            per_object=exp["phase2"]["val_sequences_per_object"],
            train_sequences=exp["phase2"]["train_sequences"],
        )
        for name, exp in experiments.items()
    ]
    raw = Path(raw)
    check_something_to_learn(raw, read_metadata(raw / "dataset.yaml"), train_ids, plans)


def has_vision(source: str, raw: Path | str) -> bool:
    """Whether phase 1 and the transfer strategies can run: snapshots to train on and camera frames
    for every recording (the transfer latents are the frames' encodings). A recorded dataset may
    lack both (labels from tables); the twin has them. A DVC dataset that is not pulled yet, or whose
    pointer is newer than the pulled copy (a `git pull` brought another version), is taken to have
    them: the workflow checks once the pull ran (`pulled_snapshots` in common.smk)."""
    raw = Path(raw)
    if source == "simulate" or (source == "dvc" and not pulled(raw)):
        return True
    return (raw / "snapshots").is_dir() and not any((raw / "sequences").glob(f"*/*/*/{LABEL_TABLE}"))


def pulled(raw: Path) -> bool:
    """Whether the DVC dataset `raw` is on disk in the version its pointer names, as far as times tell."""
    metadata, pointer = raw / "dataset.yaml", raw.with_name(raw.name + ".dvc")
    return metadata.is_file() and (not pointer.is_file() or pointer.stat().st_mtime <= metadata.stat().st_mtime)


def no_vision_reason(raw: Path | str) -> str:
    """Why `has_vision` finds no phase 1 in a recorded dataset, for the workflow to say when it starts:
    no snapshots folder, or recordings labelled by tables (how many, one named), or both."""
    raw = Path(raw)
    reasons = [] if (raw / "snapshots").is_dir() else ["has no snapshots folder"]
    recordings = sorted(p for p in (raw / "sequences").glob("*/*/*") if p.is_dir() and not p.name.startswith("."))
    labelled = [p for p in recordings if (p / LABEL_TABLE).is_file()]
    if labelled:
        reasons.append(
            f"has {len(labelled)} of {len(recordings)} recordings labelled by a table ({LABEL_TABLE}, "
            f"e.g. {labelled[0].relative_to(raw).as_posix()}) instead of camera frames"
        )
    return f"{raw} {' and '.join(reasons) or 'has neither snapshots nor camera frames'}"


def check_data_source(source: str, raw: Path | str, train_ids: list[str], untrained_ids: list[str]) -> list[str]:
    """Check the raw folder against data.source before any job; return the untrained ids to use.

    path: the folder must exist and hold the selected objects. simulate: the twin never writes into a
    folder whose dataset.yaml says it was recorded. dvc: the pointer that `dvc pull` needs must exist.
    """
    raw = Path(raw)
    if source == "path":
        return check_raw_folder(raw, train_ids, untrained_ids)
    if source == "simulate" and recorded_source(raw / "dataset.yaml") not in (None, "simulate"):
        raise InputError(raw, f"holds recorded data, not the twin's: read it with data.source path and data.path {raw}")
    if source == "dvc" and not raw.with_name(raw.name + ".dvc").is_file():
        raise InputError(
            "config: data.source",
            f"dvc pulls {raw}.dvc, but {raw}.dvc is missing: it comes from `snakemake publish` (docs/sharing.md)",
        )
    return untrained_ids


def recorded_source(meta_path: Path) -> str | None:
    """The `source` a dataset.yaml declares; None when there is none to read (the twin will rewrite it)."""
    try:
        meta = yaml.safe_load(meta_path.read_text())
    except (OSError, yaml.YAMLError):
        return None
    return meta.get("source") if isinstance(meta, dict) else None


def robustness_configs(config: dict) -> dict[str, dict]:
    """The configuration of each further twin of the robustness target (config `robustness`), by its
    dataset name: the same set-up with its own simulation seed, so its recordings are an independent
    draw; only the reproduction's experiment, with the robustness seeds and runs; its report under
    results/<name>/paper. Empty where the data are not simulated or no further twin is asked for."""
    chosen = config.get("robustness")
    if not chosen or config["data"]["source"] != "simulate":
        return {}
    if config["simulation"]["seed"] in chosen["dataset_seeds"]:
        raise InputError(
            "config: robustness.dataset_seeds",
            f"holds simulation.seed ({config['simulation']['seed']}): the default twin is already the first dataset",
        )
    reproduction = resolve(config, config["reproduce"])
    for key in ("seeds", "strategies"):
        own = reproduction[key]
        missing = [v for v in chosen[key] if v not in own]
        if missing:
            raise InputError(
                f"config: robustness.{key}",
                f"{missing} are not among the reproduction's {key} {own}: the default twin is the first dataset",
            )
    twins = {}
    for seed in chosen["dataset_seeds"]:
        name = robustness_dataset(config["dataset"], seed)
        twins[name] = {
            **config,
            "dataset": name,
            "simulation": {**config["simulation"], "seed": seed},
            "learning": {
                **config["learning"],
                "seeds": list(chosen["seeds"]),
                "strategies": list(chosen["strategies"]),
            },
            "experiments": {config["reproduce"]: config["experiments"][config["reproduce"]]},
            "ablations": {},
            "include_ablations_in_paper": False,
            "include_data_efficiency_in_paper": False,
            "include_robustness_in_paper": False,
            "paper_dir": f"results/{name}/paper",
            "robustness": None,
        }
    return twins


def robustness_dataset(dataset: str, simulation_seed: int) -> str:
    """The name of the twin simulated with another seed: results/<name>/, data/raw/<name>/."""
    return f"{dataset}_sim{simulation_seed}"
