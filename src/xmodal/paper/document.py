"""paper/reproduction.md: the document's sections and write_paper, which assembles them with the figures."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd

from xmodal.core.numerics import PINS
from xmodal.evaluate.models import CONSTANT
from xmodal.paper.tables import (
    difference_markdown,
    margins_markdown,
    models_markdown,
    reproduction_markdown,
    start_markdown,
)

# a caption per figure of the document, in its order
FIGURE_TEXT = {
    "latent_pca": "PCA of the phase-1 latent, coloured by shape, orientation and position.",
    "training_curves": "Phase-2 test prediction error per epoch, transfer against baseline (mean and band over seeds).",
    "error_boxplots": "Position and orientation errors on the test set: vision, proposed, baseline.",
    "shape_confusion": "Shape confusion tables (rows true, columns predicted), counts over seeds.",
    "untrained": "Untrained objects: position error and shape accuracy per object.",
    "tracking_trained": "Online recognition at 10 Hz of a trained object: truth, raw, low-pass, tracked.",
    "tracking_untrained": "Online recognition of each untrained object.",
    "online_snapshots": (
        "Tracked predictions drawn on camera frames (colour: shape; direction: orientation; tail: position)."
    ),
    "label_audit": "OpenCV labels against simulator truth.",
}
LABEL_AUDIT = "label_audit"


def orientation_sentence(labels: pd.DataFrame) -> str:
    """What the training windows' orientation labels look like, from their histogram."""
    if labels.empty or labels["windows"].sum() == 0:
        return "- No training window has an orientation label."
    top = labels.sort_values("windows", ascending=False).head(3)
    bins = ", ".join(f"{r.low_deg:.0f}–{r.high_deg:.0f}° ({100 * r.share:.0f} %)" for r in top.itertuples())
    return (
        f"- Orientation labels of the {int(labels['windows'].sum())} training windows with an orientation: "
        f"the most frequent {labels['high_deg'].iloc[0] - labels['low_deg'].iloc[0]:.0f}° bins are {bins} "
        f"(a uniform spread would put {100 / len(labels):.0f} % in each); "
        "evaluation/label_distribution.csv has the whole histogram."
    )


def ablation_sections(ablations: dict, figs: Path) -> list[str]:
    """axis -> (table markdown, plot): one section per axis, its plot copied next to the others."""
    if not ablations:
        return ["Not included: set `include_ablations_in_paper` to true, or to a list of axes (config.yaml)."]
    lines = []
    for axis, (table_md, plot) in ablations.items():
        shutil.copy(plot, figs / f"ablation_{axis}.png")
        lines += [
            f"### {axis}",
            "",
            f"![ablation over {axis}](figures/ablation_{axis}.png)",
            "",
            Path(table_md).read_text(),
        ]
    return lines


def efficiency_section(efficiency: dict | None, figs: Path) -> list[str]:
    """The data-efficiency axis (collect_data_efficiency's claims, table and figure), when included."""
    if not efficiency:
        return ["Not included: run `snakemake --cores 2 data_efficiency` and set `include_data_efficiency_in_paper`."]
    shutil.copy(efficiency["figure"], figs / "data_efficiency.png")
    table = Path(efficiency["table"]).with_suffix(".md")
    return [
        "Recognition against training sequences per object (one of them held out for validation), the",
        "paired transfer − scratch differences, and the claims at every size (each comparison at each size",
        "its own family).",
        "",
        "![data efficiency](figures/data_efficiency.png)",
        "",
        table.read_text(),
        "",
        Path(efficiency["claims"]).read_text(),
    ]


def pins_line(pins: dict | None) -> str:
    """What the run pinned of the numeric libraries' CPU code paths (xmodal.core.numerics), from the
    digest record's environment (None: a record written before it said)."""
    if pins is None:
        return "- The record does not say which CPU code paths were pinned (written by an older xmodal)."
    if not pins:
        return (
            "- The numeric libraries' CPU code paths were not pinned (no AVX2 and FMA, or not x86-64): expect "
            "the numbers to move against an AVX2 machine's by about a training seed's spread."
        )
    shown = ", ".join(f"`{k}={v}`" for k, v in pins.items())
    if pins == PINS:
        return (
            f"- Every job ran with the numeric libraries' CPU code paths pinned ({shown}; docs/twin.md, "
            '"Numbers across machines"): PyTorch, oneDNN, MKL and numpy compute on an AVX-512 CPU as on an '
            "AVX2 one; a CPU without AVX2, or other builds of the libraries, can still move the numbers by "
            "about a training seed's spread."
        )
    other = ", ".join(f"`{k}`" for k in PINS if pins.get(k) != PINS[k])
    return (
        f"- The jobs ran with {shown}, which leaves {other} other than the workflow's pins (a setting of the "
        "user's; docs/twin.md, \"Numbers across machines\"): the numbers can move against an AVX2 machine's by "
        "about a training seed's spread."
    )


def provenance_section(twin_digests_json) -> list[str]:
    """The twin's content digest, the CPU and versions it was built and trained with, and how it
    compares with the twin behind the committed numbers (digest_twin)."""
    record = json.loads(Path(twin_digests_json).read_text())
    m = record["machine"]
    versions = ", ".join(f"{k} {v}" for k, v in sorted(m["versions"].items()))
    lines = [
        f"- Twin: {record['recordings']} recordings and {record['snapshots']} snapshots, content digest "
        f"`{record['dataset_digest']}` (per-recording digests: `results/<dataset>/data_checks/twin_digests.json`).",
        f"- Machine: {m['cpu']}{', ' + m['cpu_id'] if m.get('cpu_id') else ''} "
        f"(AVX2 {'yes' if m['avx2'] else 'no'}, AVX-512 {'yes' if m['avx512f'] else 'no'}); "
        f"renderer {m['renderer']}; Python {m['python']}, {versions}.",
    ]
    comparison = record.get("comparison")
    if comparison is None:
        lines.append("- No reference twin to compare with (`make twin-reference` records this one).")
    elif comparison["identical"]:
        lines.append(
            f"- Identical, item for item, to the twin behind the committed numbers (`{record['reference']['file']}`, "
            f"digest `{record['reference']['dataset_digest']}`)."
        )
    else:
        kinds = ", ".join(f"{k} in {n}" for k, n in sorted(comparison["differing"].items()))
        lines.append(
            f"- Differs from the twin behind the committed numbers (`{record['reference']['file']}`): {kinds} "
            f"items; {comparison['recordings_differing']} items in all. The numbers then move by about the "
            "between-dataset spread of the robustness target."
        )
    lines.append(pins_line(m.get("pins")))
    return lines


def robustness_section(robustness: dict | None) -> list[str]:
    """The claims over independently simulated twins (decide_robustness), when included."""
    if not robustness:
        return ["Not included: run `snakemake --cores 2 robustness` and set `include_robustness_in_paper`."]
    return [
        "The claims decided again over further twins, each simulated under its own seed, with the dataset",
        'as the unit (methods.md, "Another draw of the twin"), beside each twin\'s own verdict:',
        "",
        Path(robustness["claims"]).read_text(),
    ]


def between_twins_sentence(spread: pd.DataFrame | None) -> str:
    """What the headline table's between-twin column means, or where to get it."""
    if spread is None:
        return (
            "The numbers hold for this twin; how far another draw of it, or another machine's, moves them "
            "is measured by `snakemake --cores 2 robustness` (with `include_robustness_in_paper`)."
        )
    twins = sum(c.startswith("mean_") for c in spread.columns)
    return (
        f"SD between twins: the standard deviation of a model's mean over seeds between {twins} independently "
        "simulated twins (the robustness target, below; vision was not compared). A run on another machine "
        "whose twin differs should land within about that of these numbers, not within their seed interval."
    )


def _read_optional(path: Path) -> pd.DataFrame:
    """A table the evaluation may leave empty (written as a header-less file)."""
    try:
        return pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return pd.DataFrame()


def _untrained_sentence(untrained: pd.DataFrame, shares: pd.DataFrame) -> str:
    """Untrained objects' shape accuracy against the most frequent shape's share of their sequences."""
    if untrained.empty or ("untrained", "sequence") not in shares.index:
        return ""
    majority = shares.loc[("untrained", "sequence"), "majority_share"]
    learned = untrained[untrained["model"] != CONSTANT]
    below = learned[learned["shape_accuracy"] < majority]["model"].tolist()
    text = (
        f"The most frequent shape holds {100 * majority:.1f} % of the untrained objects' sequences; "
        f"shape accuracy there ranges {100 * learned['shape_accuracy'].min():.1f}–"
        f"{100 * learned['shape_accuracy'].max():.1f} % over the models."
    )
    if below:
        text += (
            f" Below that share: {', '.join(below)}: on objects of the trained shapes but other sizes, masses "
            "and friction, these models name the shape less often than one answer for every sequence would."
        )
    return text


def write_paper(
    evaluation_dir,
    claims_md,
    figure_dir,
    audit_png,
    audit_json,
    informativeness_json,
    physics_json,
    methods_md,
    online_md,
    ablations: dict,
    efficiency: dict | None,
    robustness: dict | None,
    twin_digests_json,
    out_dir,
    command: str,
    settings: dict,
    online_run: dict,
) -> None:
    """online_run: {'model', 'seed'}: the run whose model the online table replays; robustness:
    {'claims', 'models'} of decide_robustness, or None when the robustness target is not included."""
    out, figs = Path(out_dir), Path(out_dir) / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    for stem in FIGURE_TEXT:
        src = Path(audit_png) if stem == LABEL_AUDIT else Path(figure_dir) / f"{stem}.png"
        shutil.copy(src, figs / f"{stem}.png")
    ev = Path(evaluation_dir)
    repro = pd.read_csv(ev / "reproduction.csv")
    diff = pd.read_csv(ev / "paired_difference.csv")
    overall = pd.read_csv(ev / "overall.csv")
    margins = pd.read_csv(ev / "constant_margins.csv")
    shares = pd.read_csv(ev / "majority_shares.csv").set_index(["split", "unit"])
    labels = pd.read_csv(ev / "label_distribution.csv")
    start = _read_optional(ev / "training_start.csv")
    spread = pd.read_csv(robustness["models"]) if robustness else None
    audit = json.loads(Path(audit_json).read_text())
    learn = json.loads(Path(informativeness_json).read_text())
    physics = json.loads(Path(physics_json).read_text())
    untrained = overall[(overall["split"] == "untrained") & (overall["unit"] == "sequence")]
    frames, snaps = audit["sequence frame"], audit["snapshot"]
    n_images = int(repro.loc[repro["model"].str.startswith("vision"), "n_per_seed"].iloc[0])
    # every phase-2 model answers the same test sequences: the first one's counts stand for all
    haptic = repro[~repro["model"].str.startswith("vision")].drop_duplicates("metric").set_index("metric")["n_per_seed"]
    n_sequences, n_oriented = int(haptic["position_error_mm"]), int(haptic["orientation_error_deg"])
    test_majority = shares.loc[("test", "sequence"), "majority_share"]
    p1, p2 = settings["phase1"], settings["phase2"]
    text = [
        "# Reproduction on the simulated twin",
        "",
        f"Generated by `{command}` from the pipeline's results; nothing here is typed by hand. "
        "How the method was implemented and how the paper's open points were read: [methods.md](methods.md).",
        "",
        "## Results beside the paper's",
        "",
        f"Test set: {n_images} snapshots for the vision module; "
        f"{n_sequences} test sequences for phase 2, one answer per "
        f"sequence (its last window), of which {n_oriented} hold an object with an orientation (spheres have "
        f"none). Mean over {len(settings['seeds'])} seeds, with a 95 % t-interval across seeds "
        "(accuracy intervals clipped to [0, 1]); these intervals treat the test set as fixed, the claims "
        "below also resample it. " + between_twins_sentence(spread),
        "",
        reproduction_markdown(repro, spread),
        "Paired difference, proposed (head) minus baseline (none), same seed and data (a negative error or a "
        "positive accuracy means transfer helps):",
        "",
        difference_markdown(diff),
        "## Every model, references included",
        "",
        "The paper's model beside two references trained on the same windows, validation splits and seeds: "
        "a GRU with a class loss for shape and ExtraTrees on window summary features (methods.md), and the "
        "constant guess: one answer for every window from the training labels alone (mean position, the "
        "angle with the least mean error, the majority shape), what a model that learned nothing scores. "
        f"The most frequent shape holds {100 * test_majority:.1f} % of the test sequences. "
        "Per sequence: one answer per test sequence (its last window); per window: every window. "
        "A seed has constant predictions when it predicts one shape class for every window, or its position "
        "or orientation outputs spread less than 5 % of the labels' spread (methods.md): counted on the "
        "validation windows by training, and on the test windows by the evaluation.",
        "",
        models_markdown(overall),
        "Best epochs (on the validation sequences) against each model's epoch cap; a best epoch at the cap "
        "says the budget may have cut the model short:",
        "",
        _read_optional(ev / "best_epochs.csv").to_markdown(index=False, floatfmt=".2f"),
        "",
        "Each model's margin over the constant guess, per seed, then mean and 95 % interval (test "
        "sequences; *beats it*: the interval lies wholly on the better side):",
        "",
        margins_markdown(margins),
        "## The paper's claims on the twin",
        "",
        "Each transfer run against the same model trained from scratch, paired by seed; each pair is its own "
        "family of four claims, declared in the config before the run (`claims`). Verdicts, in this order: "
        "*supported* when a paired t-test rejects no difference after Holm's correction within the family, "
        "with the claimed sign; *not supported* when it rejects it with the opposite sign; *equivalent* "
        "when a paired TOST (Holm within the family) places the difference inside the declared margin; "
        "*paper's effect excluded* when the family-adjusted (Bonferroni, simultaneous) interval excludes "
        "the paper's own effect (head − none only); *inconclusive* otherwise. The verdict treats the test "
        "set as fixed; *verdict with test sampling* applies the same rules to a bootstrap that resamples "
        "seeds and test sequences (within each object). d_z: mean over standard deviation of the "
        "per-seed differences. *Both arms beat the constant*: both runs' 95 % intervals lie on the better "
        'side of the constant guess. Test sequences, one answer each; "starts training lower": the '
        "prediction error after the first epoch on the per-epoch test curve (every `curve_every`-th test "
        "window), in the models' target units; its size is in the table after this one. Rules: methods.md.",
        "",
        Path(claims_md).read_text(),
        "How much lower the transfer runs start: the test prediction error (every `curve_every`-th test "
        "window, targets scaled to [0.2, 0.8]) before any training step and after the first epoch, the "
        "relative difference taken per seed; the curves meet at the first epoch where the transfer run's "
        "mean over seeds is no longer below the scratch run's:",
        "",
        start_markdown(start),
        "## Figures",
        "",
    ]
    for stem, caption in FIGURE_TEXT.items():
        text += [f"![{caption}](figures/{stem}.png)", "", f"*{caption}*", ""]
    untrained_table = (
        untrained[
            ["model", "position_error_mm", "orientation_error_deg", "shape_accuracy", "seeds", "n_per_seed"]
        ].to_markdown(index=False, floatfmt=".3f")
        if not untrained.empty
        else "No untrained objects in this configuration."
    )
    text += [
        "## Untrained objects",
        "",
        "One answer per sequence (last window), mean over seeds:",
        "",
        untrained_table,
        "",
        _untrained_sentence(untrained, shares),
        "",
        "## Online recognition (10 Hz, all test and untrained sequences)",
        "",
        f"One model: {online_run['model']}, seed {online_run['seed']} (the first of the experiment's seeds).",
        "",
        Path(online_md).read_text(),
        "## Data checks",
        "",
        f"- Label audit: sequence frames {frames['position_error_mm_mean']:.2f} "
        f"mm / {frames['orientation_error_deg_mean']:.2f}° "
        f"mean error (n = {frames['n']}); snapshots {snaps['position_error_mm_mean']:.2f} mm / "
        f"{snaps['orientation_error_deg_mean']:.2f}° (n = {snaps['n']}).",
        f"- Learnability (ExtraTrees on window summary features, test windows): shape "
        f"{100 * learn['shape_accuracy']:.1f} % (the most frequent shape holds "
        f"{100 * shares.loc[('test', 'window'), 'majority_share']:.1f} % of the test windows), position "
        f"{learn['position_error_mm']:.1f} mm (mean guess {learn['position_error_mm_mean_guess']:.1f} mm).",
        orientation_sentence(labels),
        f"- Twin physics: {physics['sequences']} sequences, "
        f"{physics['wall_hits_min']}–{physics['wall_hits_max']} wall hits per "
        f"sequence (median {physics['wall_hits_median']:.0f}), "
        f"deepest penetration {physics['max_penetration_mm']:.2f} mm.",
        "",
        "## Ablations",
        "",
        *ablation_sections(ablations, figs),
        "",
        "## Data efficiency",
        "",
        *efficiency_section(efficiency, figs),
        "",
        "## Another draw of the twin",
        "",
        *robustness_section(robustness),
        "",
        "## The twin and the machine behind these numbers",
        "",
        *provenance_section(twin_digests_json),
        "",
        "## What differs from the paper, and why",
        "",
        "- Data: a MuJoCo twin of the set-up (docs/twin.md), not the Nextage robot; "
        "the twin's grasp never slips and its microphones are force-derived.",
        f"- Epochs: at most {p1['epochs']} (phase 1) and {p2['epochs']} (phase 2), with early stopping after "
        f"{p1['patience']} / {p2['patience']} epochs without improvement "
        "on held-out training data, instead of the paper's "
        "5000 / 20000 (config/paper-budget.yaml restores them): a budget for 2 CPU cores.",
        "- Phase 2 standardises its inputs inside the model (methods.md); "
        "the stored windows keep the paper's [0.2, 0.8] scaling.",
        "",
    ]
    (out / "reproduction.md").write_text("\n".join(text))
    shutil.copy(methods_md, out / "methods.md")
    remove_unshown_figures(figs, "\n".join(text))


def remove_unshown_figures(figs: Path, document: str) -> None:
    """paper/ holds only the figures its document shows: a section left out of this run (data
    efficiency, an ablation axis) takes its figure from an earlier run with it."""
    for figure in sorted(figs.glob("*.png")):
        if f"](figures/{figure.name})" not in document:
            figure.unlink()
