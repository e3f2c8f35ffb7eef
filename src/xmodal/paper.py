"""Write paper/: the reproduction document, generated from the pipeline's results only."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd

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
METRIC_NAMES = {
    "position_error_mm": "position error [mm]",
    "orientation_error_deg": "orientation error [deg]",
    "shape_accuracy": "shape accuracy",
}


def _fmt(value, metric: str) -> str:
    if value is None or pd.isna(value):
        return "–"
    return f"{100 * value:.1f} %" if metric == "shape_accuracy" else f"{value:.2f}"


def reproduction_markdown(repro: pd.DataFrame) -> str:
    rows = [
        "| model | metric | paper | twin (mean over seeds) | 95 % CI | seeds × n |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in repro.itertuples():
        ci = (
            f"{_fmt(r.twin_ci_low, r.metric)} – {_fmt(r.twin_ci_high, r.metric)}" if not pd.isna(r.twin_ci_low) else "–"
        )
        rows.append(
            f"| {r.model} | {METRIC_NAMES[r.metric]} | {_fmt(r.paper, r.metric)} "
            f"| {_fmt(r.twin, r.metric)} | {ci} | {r.seeds} × {r.n_per_seed} |"
        )
    return "\n".join(rows) + "\n"


def _metric_cells(row) -> str:
    """A row's three metrics as 'mean (low – high)' table cells."""
    cells = []
    for m in METRIC_NAMES:
        mean, low, high = getattr(row, m), getattr(row, f"{m}_ci_low"), getattr(row, f"{m}_ci_high")
        cells.append(f"{_fmt(mean, m)} ({_fmt(low, m)} – {_fmt(high, m)})")
    return " | ".join(cells)


def difference_markdown(diff: pd.DataFrame) -> str:
    rows = [
        "| split | unit | position [mm] (95 % CI) | orientation [deg] (95 % CI) | shape accuracy (95 % CI) | seeds |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in diff.itertuples():
        rows.append(f"| {r.split} | {r.unit} | {_metric_cells(r)} | {r.seeds} |")
    return "\n".join(rows) + "\n"


def models_markdown(overall: pd.DataFrame) -> str:
    """Every model of the experiment on the test set, per sequence and per window (mean and 95 % CI)."""
    test = overall[(overall["split"] == "test") & (overall["unit"].isin(["sequence", "window", "image"]))]
    rows = [
        "| model | unit | position [mm] (95 % CI) | orientation [deg] (95 % CI) | shape accuracy (95 % CI) "
        "| seeds × n |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in test.sort_values(["unit", "model"]).itertuples():
        rows.append(f"| {r.model} | {r.unit} | {_metric_cells(r)} | {r.seeds} × {r.n_per_seed} |")
    return "\n".join(rows) + "\n"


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
        "paired transfer − scratch differences, and the claims at every size under one Holm correction.",
        "",
        "![data efficiency](figures/data_efficiency.png)",
        "",
        table.read_text(),
        "",
        Path(efficiency["claims"]).read_text(),
    ]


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
    out_dir,
    command: str,
    settings: dict,
) -> None:
    out, figs = Path(out_dir), Path(out_dir) / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    for stem in FIGURE_TEXT:
        src = Path(audit_png) if stem == LABEL_AUDIT else Path(figure_dir) / f"{stem}.png"
        shutil.copy(src, figs / f"{stem}.png")
    ev = Path(evaluation_dir)
    repro = pd.read_csv(ev / "reproduction.csv")
    diff = pd.read_csv(ev / "paired_difference.csv")
    overall = pd.read_csv(ev / "overall.csv")
    audit = json.loads(Path(audit_json).read_text())
    learn = json.loads(Path(informativeness_json).read_text())
    physics = json.loads(Path(physics_json).read_text())
    untrained = overall[(overall["split"] == "untrained") & (overall["unit"] == "sequence")]
    frames, snaps = audit["sequence frame"], audit["snapshot"]
    n_images = int(repro.loc[repro["model"].str.startswith("vision"), "n_per_seed"].iloc[0])
    n_sequences = int(repro.loc[~repro["model"].str.startswith("vision"), "n_per_seed"].iloc[0])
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
        f"sequence (its last window). Mean over {len(settings['seeds'])} seeds, with a 95 % t-interval across seeds "
        "(accuracy intervals clipped to [0, 1]).",
        "",
        reproduction_markdown(repro),
        "Paired difference, proposed (head) minus baseline (none), same seed and data (a negative error or a "
        "positive accuracy means transfer helps):",
        "",
        difference_markdown(diff),
        "## Every model, references included",
        "",
        "The paper's model beside two references trained on the same windows, validation splits and seeds: "
        "a GRU with a class loss for shape and ExtraTrees on window summary features (methods.md). "
        "Per sequence: one answer per test sequence (its last window); per window: every window.",
        "",
        models_markdown(overall),
        "## The paper's claims on the twin",
        "",
        "Each transfer run against the same model trained from scratch, paired by seed. Verdicts: *supported* "
        "when a paired t-test rejects no difference at 5 % after Holm's correction over every row, with the "
        "claimed sign; *not supported* when it rejects it with the opposite sign; *inconclusive* otherwise. "
        "d_z: mean over standard deviation of the per-seed differences. Test sequences, one answer each; "
        '"starts training lower": the prediction error after the first epoch on the per-epoch test curve '
        "(every `curve_every`-th test window). The paper's effect: its proposed minus its baseline, set "
        "beside head − none only.",
        "",
        Path(claims_md).read_text(),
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
        "## Online recognition (10 Hz, all test and untrained sequences)",
        "",
        Path(online_md).read_text(),
        "## Data checks",
        "",
        f"- Label audit: sequence frames {frames['position_error_mm_mean']:.2f} "
        f"mm / {frames['orientation_error_deg_mean']:.2f}° "
        f"mean error (n = {frames['n']}); snapshots {snaps['position_error_mm_mean']:.2f} mm / "
        f"{snaps['orientation_error_deg_mean']:.2f}° (n = {snaps['n']}).",
        f"- Learnability (ExtraTrees on window summary features): shape {100 * learn['shape_accuracy']:.1f} % "
        f"(chance {100 * learn['shape_accuracy_chance']:.0f} %), position {learn['position_error_mm']:.1f} mm "
        f"(mean guess {learn['position_error_mm_mean_guess']:.1f} mm).",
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
        "- Orientation labels on the twin cluster near 0° and 90°: objects that lie against a wall align with it.",
        "",
    ]
    (out / "reproduction.md").write_text("\n".join(text))
    shutil.copy(methods_md, out / "methods.md")
