import json
import os
import shlex
import sys
from pathlib import Path

import yaml
from snakemake.utils import validate

sys.path.insert(0, str(Path(workflow.basedir) / "src"))  # the package, also without an install

from xmodal.config import robustness_configs, check_config, check_learnable, check_config_size, check_data_source, check_finite_config, check_integers, has_vision, no_vision_reason, selected_objects, typed_overrides  # noqa: E402
from xmodal.core.errors import InputError  # noqa: E402
from xmodal.core.numerics import cpu_kernel_pins  # noqa: E402
from xmodal.core.sources import package_sources, visible_files  # noqa: E402
from xmodal.evaluate.figures import FIGURES, ONLINE_FIGURES  # noqa: E402
from xmodal.evaluate.models import MODEL_NAMES  # noqa: E402
from xmodal.learn.experiments import data_efficiency_experiments, experiment_overrides, needs_pool, resolve, without_vision  # noqa: E402
from xmodal.learn.runs import parse_run  # noqa: E402
from xmodal.raw.objects import parse_objects  # noqa: E402
from xmodal.sharing import code_digests, manifest_problems  # noqa: E402


# every job computes with the same CPU kernels on any x86-64 CPU with AVX2 (xmodal.core.numerics);
# envvars passes them to jobs on a cluster too
CPU_KERNEL_PINS = cpu_kernel_pins()
for _name, _value in CPU_KERNEL_PINS.items():
    os.environ.setdefault(_name, _value)


envvars:
    *CPU_KERNEL_PINS,


with open(Path(workflow.basedir) / "workflow/schemas/config.schema.yaml") as handle:
    CONFIG_SCHEMA = yaml.safe_load(handle)
try:
    check_config_size(config)
except InputError as err:
    raise WorkflowError(f"invalid configuration: {err}") from None
# nested --config values arrive as strings: give them the types the schema asks for, then validate
config.update(typed_overrides(config, CONFIG_SCHEMA))
validate(config, "../schemas/config.schema.yaml")
try:
    check_finite_config(config)
    check_integers(config, CONFIG_SCHEMA)
except InputError as err:
    raise WorkflowError(f"invalid configuration: {err}") from None
with open(config["data"]["objects_file"]) as handle:
    OBJECTS_FILE = yaml.safe_load(handle)
validate(OBJECTS_FILE, "../schemas/objects.schema.yaml")
try:
    OBJECT_SET = parse_objects(OBJECTS_FILE, config["data"]["objects_file"])
    check_config(config, OBJECT_SET)
except InputError as err:
    raise WorkflowError(f"invalid configuration: {err}") from None

DS = config["dataset"]
SOURCE = config["data"]["source"]
RAW = os.path.normpath(config["data"]["path"]) if SOURCE == "path" else f"data/raw/{DS}"
INTERIM = f"data/interim/{DS}"
PROCESSED = f"data/processed/{DS}"
RESULTS = f"results/{DS}"
LOGS = f"logs/{DS}"
SIM = config["simulation"]
# what one recording depends on: not the number of recordings of each kind
SIM_RECORDING = {k: v for k, v in SIM.items() if k not in ("sequences_per_object", "snapshots_per_object")}
SIM_DESCRIPTION = {k: SIM[k] for k in ("rate_hz", "frame_rate_hz", "camera", "box")}
TRAIN_OBJECTS = selected_objects(config, OBJECT_SET, "train")
# the twin simulates the untrained objects only when asked for sequences of them
UNTRAINED_OBJECTS = selected_objects(config, OBJECT_SET, "untrained") if SIM["sequences_per_object"]["untrained"] or SOURCE == "path" else []
try:
    UNTRAINED_OBJECTS = check_data_source(SOURCE, RAW, TRAIN_OBJECTS, UNTRAINED_OBJECTS)
except InputError as err:
    raise WorkflowError(f"invalid data source: {err}") from None
# the label audit and the physics check compare against the pose only the simulator knows
HAS_TRUTH = SOURCE == "simulate"
SEQUENCE_SPLITS = ["train", "test"] + (["untrained"] if UNTRAINED_OBJECTS else [])
WINDOWS = f"L{config['windows']['length']}_S{config['windows']['stride']}"
ENV = "../../envs/xmodal.yaml"
EXPERIMENTS = {name: resolve(config, name) for name in experiment_overrides(config)}
if SOURCE == "path":
    # the experiments with all training sequences (not the data-efficiency axis's smaller sizes, which
    # run only with that target), the one `snakemake` runs named first when several have nothing to learn
    _CHECKED = {n: e for n, e in EXPERIMENTS.items() if n not in data_efficiency_experiments(config)}
    try:
        check_learnable(RAW, TRAIN_OBJECTS, dict(sorted(_CHECKED.items(), key=lambda item: item[0] != config["reproduce"])))
    except InputError as err:
        raise WorkflowError(f"invalid data source: {err}") from None
# phase 1 needs snapshots, and the transfer latents camera frames: a recorded dataset may have neither
HAS_VISION = has_vision(SOURCE, RAW)
if not HAS_VISION:
    left_out = sorted({s for e in EXPERIMENTS.values() for s in e["strategies"]} - {s for e in EXPERIMENTS.values() for s in without_vision(e)["strategies"]})
    print(f"{no_vision_reason(RAW)}: phase 1 and the runs {left_out} that start from it are left out", file=sys.stderr)
    EXPERIMENTS = {name: without_vision(e) for name, e in EXPERIMENTS.items()}
    if not EXPERIMENTS[config["reproduce"]]["strategies"]:
        raise WorkflowError(f"invalid configuration: the runs of experiment {config['reproduce']!r} all need phase 1; add none, gru_none or trees")
DATA_EFFICIENCY = data_efficiency_experiments(config)
# training sequences beyond the train split's, which the twin simulates (split "pool") only for the
# experiments that ask for them: the data-efficiency axis's larger sizes
POOL_SEQUENCES = max(
    [0] + [e["phase2"]["train_sequences"] - SIM["sequences_per_object"]["train"] for e in EXPERIMENTS.values() if needs_pool(config, e)]
)
PHASE1 = {exp["phase1_key"]: exp["phase1"] for exp in EXPERIMENTS.values()}
WINDOW_SETTINGS = {exp["windows_key"]: exp["windows"] for exp in EXPERIMENTS.values()}  # L<length>_S<stride> -> both



def objects_of(split):
    return UNTRAINED_OBJECTS if split == "untrained" else TRAIN_OBJECTS


def sequences_in(split):
    """How many sequences per object the twin records in a split's shards."""
    return POOL_SEQUENCES if split == "pool" else SIM["sequences_per_object"][split]


def experiment_splits(name):
    """The window sets an experiment trains and evaluates on: the pool too where it needs more training
    sequences than the train split holds (they join the training windows, learn.haptic.training_windows)."""
    return SEQUENCE_SPLITS + (["pool"] if needs_pool(config, EXPERIMENTS[name]) else [])


# (split, object) of every raw shard: sequences of all splits, snapshots of train and test
SEQUENCE_SHARDS = [(s, o) for s in SEQUENCE_SPLITS for o in objects_of(s)]
SNAPSHOT_SHARDS = [(s, o) for s in ("train", "test") for o in TRAIN_OBJECTS] if HAS_VISION else []


def sequence_folders(splits=SEQUENCE_SPLITS):
    """The raw sequence shards of some splits, in the one order every rule uses."""
    return [f"{RAW}/sequences/{s}/{o}" for s, o in SEQUENCE_SHARDS if s in splits]


SNAPSHOT_FOLDERS = [f"{RAW}/snapshots/{s}/{o}" for s, o in SNAPSHOT_SHARDS]


# The jobs that read shard_files list every file of a shard (thousands of frames) as inputs, and
# Snakemake stats every input of every waiting job each time it plans: they run as soon as their shard
# exists, so that few wait (benchmarks/results/scheduler_overhead.json).
SHARD_READER_PRIORITY = 2
# The snapshot sets, phase 1 and the transfer feed every transfer run's phase 2 (the longest chain of
# the DAG): they go before the phase-2 jobs that wait beside them, so the chain does not start last.
# Snakemake does not pass a priority on to a job's inputs, so each job of the chain carries it.
PHASE1_PRIORITY = 1


def shard_files(kind):
    """Input function: every file of one raw shard, so that editing a file in place reruns the jobs that
    read it (a folder's own time does not change when a file in it does). The shards the pipeline
    writes itself (the twin, a DVC pull) are checkpoints, listed once they exist."""

    def files(w):
        if SOURCE == "simulate":
            getattr(checkpoints, f"simulate_{kind}").get(split=w.split, object=w.object)
        elif SOURCE == "dvc":
            checkpoints.pull_dataset.get()
        return visible_files(Path(RAW) / kind / w.split / w.object)

    return files


def pulled_snapshots(w, objects):
    """The raw snapshot shards of the job's split. A DVC pull's are there only once it ran, and before it
    HAS_VISION could only assume them: a pulled dataset without them stops the run, keeping what was
    pulled, so that the next run, seeing the pulled data, plans without phase 1."""
    folders = [f"{RAW}/snapshots/{w.split}/{o}" for o in objects]
    if SOURCE == "dvc":
        checkpoints.pull_dataset.get()
        if not has_vision("path", RAW):
            raise WorkflowError(
                f"{RAW}, as pulled, has no snapshots or holds recordings labelled by tables, so phase 1 "
                "cannot run: run the same command again; the workflow then sees the pulled data and leaves "
                "phase 1 and the runs that start from it out"
            )
        missing = [f for f in folders if not Path(f).is_dir()]
        if missing:
            raise WorkflowError(f"{RAW}, as pulled, lacks the snapshot shard(s) {missing} of the objects the configuration uses")
    return folders


def code(rule):
    """The package files the rule's script imports (transitively), as inputs: editing one reruns its consumers."""
    return package_sources(Path(workflow.basedir) / "workflow" / "scripts" / f"{rule}.py", "src")


REPRODUCTION = config["reproduce"]
# online recognition runs the paper's LSTM: the proposed model, else the first LSTM run
ONLINE_STRATEGY = "head" if "head" in EXPERIMENTS[REPRODUCTION]["strategies"] else next(
    s for s in EXPERIMENTS[REPRODUCTION]["strategies"] + ["none"] if parse_run(s)[0] == "lstm"
)
PAPER = config["paper_dir"]
try:
    ROBUSTNESS_TWINS = robustness_configs(config)
except InputError as err:
    raise WorkflowError(f"invalid configuration: {err}") from None


def learning_products():
    # paper/ reports the twin reproduction, label audit included; other data get results/ and the report
    return [
        f"{RESULTS}/{REPRODUCTION}/summary.csv",
        f"{RESULTS}/{REPRODUCTION}/evaluation/summary.json",
    ] + ([f"{RESULTS}/{REPRODUCTION}/online/errors.csv"] if HAS_VISION else []) + ([f"{PAPER}/reproduction.md"] if HAS_TRUTH else [])


# the twin's content digests, and those of the twin behind the committed numbers (xmodal.sim.digests)
TWIN_DIGESTS = f"{RESULTS}/data_checks/twin_digests.json"
TWIN_REFERENCE = f"{PAPER}/twin-digests.json"


def report_twin_difference():
    """After a run: say so when this twin is not the one behind the committed numbers."""
    from xmodal.sim.digests import difference_message

    if HAS_TRUTH and Path(TWIN_DIGESTS).is_file():
        message = difference_message(json.loads(Path(TWIN_DIGESTS).read_text()))
        if message:
            print(f"NOTE: {message}", file=sys.stderr)


def data_products():
    truth_checks = [f"{RESULTS}/label_audit/summary.json", f"{RESULTS}/data_checks/twin_physics.json", TWIN_DIGESTS]
    return (truth_checks if HAS_TRUTH else []) + [
        f"{RESULTS}/data_checks/informativeness.json",
        expand(f"{PROCESSED}/windows/{WINDOWS}/{{split}}.npz", split=SEQUENCE_SPLITS),
        expand(f"{PROCESSED}/snapshots/{{split}}.npz", split=["train", "test"] if HAS_VISION else []),
    ]


def transfer_inputs(w):
    """The transfer artifact each seed of a phase-2 job starts from; the baseline needs none."""
    if parse_run(w.strategy)[1] == "none":
        return []
    exp = EXPERIMENTS[w.experiment]
    return [f"{RESULTS}/transfer/{exp['phase1_key']}/{exp['windows_key']}/seed{seed}/transfer.pt" for seed in exp["seeds"]]


def experiment_runs(w):
    exp = EXPERIMENTS[w.experiment]
    return [(s, seed) for s in exp["strategies"] for seed in exp["seeds"]]


def epoch_budgets(w):
    """Each trained run's epoch cap in the experiment (the trees reference has no epochs)."""
    exp = EXPERIMENTS[w.experiment]
    return {s: exp["runs"][s]["epochs"] for s in exp["strategies"] if parse_run(s)[0] != "trees"}


def phase2_folders(w):
    """The folders of an experiment's phase-2 jobs, one per strategy (rule train_haptic)."""
    return [f"{RESULTS}/{w.experiment}/phase2/{s}" for s in EXPERIMENTS[w.experiment]["strategies"]]


def phase2_files(w, name):
    """One file per (strategy, seed) inside those folders, in experiment_runs order; None where a run
    writes no such file (the trees reference has no history and no model file)."""
    return [
        None if parse_run(s)[0] == "trees" and name in ("history.csv", "model.pt") else f"{RESULTS}/{w.experiment}/phase2/{s}/seed{seed}/{name}"
        for s, seed in experiment_runs(w)
    ]


FIGURES, ONLINE_FIGURES = list(FIGURES), list(ONLINE_FIGURES)  # xmodal.evaluate.figures
EXPERIMENT_FIGURES = FIGURES if HAS_VISION else [name for name in FIGURES if name != "latent_pca"]


# an axis set to [] in a configuration is not run there (config files merge, so an axis is inherited otherwise)
ABLATIONS = {axis: [n for n in names if EXPERIMENTS[n]["strategies"]] for axis, names in config["ablations"].items()}
ABLATIONS = {axis: names for axis, names in ABLATIONS.items() if names}  # without phase 1, transfer-only experiments drop out
ABLATION_EXPERIMENTS = sorted({name for names in ABLATIONS.values() for name in names})
# the axes paper/ shows: include_ablations_in_paper is true (every axis), false, or a list of axes
_IN_PAPER = config["include_ablations_in_paper"]
PAPER_ABLATIONS = list(ABLATIONS) if _IN_PAPER is True else [a for a in ABLATIONS if a in (_IN_PAPER or [])]
_PAPER_CONFIG = ([] if not _IN_PAPER else ["include_ablations_in_paper=" + ("True" if _IN_PAPER is True else f"'[{', '.join(PAPER_ABLATIONS)}]'")]) + (
    ["include_data_efficiency_in_paper=True"] if config["include_data_efficiency_in_paper"] else []
) + (["include_robustness_in_paper=True"] if config.get("include_robustness_in_paper") else [])
PAPER_COMMAND = "snakemake --cores 2" + (" --config " + " ".join(_PAPER_CONFIG) if _PAPER_CONFIG else "")


# --- sharing through DVC (rules in dvc.smk) ---
DVC = f"{shlex.quote(sys.executable)} -m dvc"  # the DVC installed beside this Snakemake, activated or not
# the experiments whose models `all` needs, and the folders a colleague pulls instead of recomputing;
# a raw folder that came from DVC or from a user's own path is not republished
PUBLISHED_EXPERIMENTS = [REPRODUCTION] + (
    sorted({e for axis in PAPER_ABLATIONS for e in ABLATIONS[axis]} - {REPRODUCTION})
)
MANIFEST = f"{RESULTS}/published.json"
PUBLISHED = (
    ([RAW] if SOURCE == "simulate" else [])
    + [INTERIM, PROCESSED, f"{RESULTS}/phase1", f"{RESULTS}/transfer"]
    + [f"{RESULTS}/{e}/phase2" for e in PUBLISHED_EXPERIMENTS]
)


def published_models():
    """The trained models (phase-2 folders) of the published experiments: with their upstream, everything DVC shares."""
    models = []
    for name in PUBLISHED_EXPERIMENTS:
        exp = EXPERIMENTS[name]
        models += [f"{RESULTS}/phase1/{exp['phase1_key']}/seed{seed}/model.pt" for seed in exp["seeds"]]
        models += [f"{RESULTS}/{name}/phase2/{s}" for s in exp["strategies"]]
    return sorted(set(models))
