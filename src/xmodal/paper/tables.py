"""The markdown tables of paper/reproduction.md, from the evaluation's tables."""

from __future__ import annotations

import pandas as pd

METRIC_NAMES = {
    "position_error_mm": "position error [mm]",
    "orientation_error_deg": "orientation error [deg]",
    "shape_accuracy": "shape accuracy",
}


def _fmt(value, metric: str) -> str:
    if value is None or pd.isna(value):
        return "–"
    return f"{100 * value:.1f} %" if metric == "shape_accuracy" else f"{value:.2f}"


def reproduction_markdown(repro: pd.DataFrame, spread: pd.DataFrame | None = None) -> str:
    """The reproduction table; the paper's column only where the evaluation wrote one (the twin).
    spread (robustness/models.csv), when given, adds each number's standard deviation between
    independently simulated twins: what another draw of the twin, or another machine's, moves it by."""
    paper = "paper" in repro
    between = {} if spread is None else spread.set_index(["model", "metric"])["sd_between_datasets"].to_dict()
    dataset = repro["dataset"].iloc[0] if not repro.empty else "dataset"
    rows = [
        "| model | metric | "
        + "paper | " * paper
        + f"{dataset} (mean over seeds) | 95 % CI | "
        + "SD between twins | " * (spread is not None)
        + "seeds × n |",
        "| --- " * (5 + paper + (spread is not None)) + "|",
    ]
    for r in repro.itertuples():
        ci = f"{_fmt(r.ci_low, r.metric)} – {_fmt(r.ci_high, r.metric)}" if not pd.isna(r.ci_low) else "–"
        theirs = f"{_fmt(r.paper, r.metric)} | " if paper else ""
        sd = f"{_fmt(between.get((r.model, r.metric)), r.metric)} | " if spread is not None else ""
        rows.append(
            f"| {r.model} | {METRIC_NAMES[r.metric]} | {theirs}{_fmt(r.value, r.metric)} | {ci} "
            f"| {sd}{r.seeds} × {r.n_per_seed} |"
        )
    return "\n".join(rows) + "\n"


def _metric_cells(row) -> str:
    """A row's three metrics as 'mean (low – high)' table cells."""
    cells = []
    for m in METRIC_NAMES:
        mean, low, high = getattr(row, m), getattr(row, f"{m}_ci_low"), getattr(row, f"{m}_ci_high")
        # a single value (the constant guess) has no interval
        cells.append(_fmt(mean, m) if pd.isna(low) else f"{_fmt(mean, m)} ({_fmt(low, m)} – {_fmt(high, m)})")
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
    """Every model of the experiment on the test set, per sequence and per window (mean and 95 % CI),
    the constant guess among them; n: answers per seed (orientation: those with an orientation)."""
    test = overall[(overall["split"] == "test") & (overall["unit"].isin(["sequence", "window", "image"]))]
    collapsed = "collapsed_seeds" in test
    rows = [
        "| model | unit | position [mm] (95 % CI) | orientation [deg] (95 % CI) | shape accuracy (95 % CI) "
        "| seeds × n (orientation n) |" + " seeds with constant predictions (validation / test) |" * collapsed,
        "| --- " * (6 + collapsed) + "|",
    ]
    for r in test.sort_values(["unit", "model"]).itertuples():
        flag = ""
        if collapsed:
            flag = (
                " – |"
                if pd.isna(r.collapsed_seeds)
                else f" {int(r.collapsed_validation_seeds)} / {int(r.collapsed_seeds)} |"
            )
        rows.append(
            f"| {r.model} | {r.unit} | {_metric_cells(r)} | {r.seeds} × {r.n_per_seed} "
            f"({r.n_orientation_error_deg}) |{flag}"
        )
    return "\n".join(rows) + "\n"


def margins_markdown(margins: pd.DataFrame) -> str:
    """Each model's margin over the constant guess on the test sequences (negative error: better)."""
    test = margins[(margins["split"] == "test") & (margins["unit"] == "sequence")]
    if test.empty:
        return "No constant-guess row in this experiment.\n"
    rows = ["| model | metric | constant guess | model − constant (95 % CI) | beats it |", "| --- " * 5 + "|"]
    for r in test.itertuples():
        beats = "–" if r.beats_constant is None or pd.isna(r.beats_constant) else ("yes" if r.beats_constant else "no")
        ci = f" ({_fmt(r.margin_ci_low, r.metric)} – {_fmt(r.margin_ci_high, r.metric)})"
        rows.append(
            f"| {r.model} | {METRIC_NAMES[r.metric]} | {_fmt(r.constant, r.metric)} "
            f"| {_fmt(r.margin, r.metric)}{'' if pd.isna(r.margin_ci_low) else ci} | {beats} |"
        )
    return "\n".join(rows) + "\n"


def start_markdown(start: pd.DataFrame) -> str:
    """How much lower each transfer run starts, at initialisation and after the first epoch
    (claims.training_start)."""
    if start.empty:
        return "No pair with training histories.\n"
    rows = [
        "| pair | at initialisation: transfer / scratch (relative difference, 95 % CI) "
        "| after epoch 1: transfer / scratch (relative difference, 95 % CI) | mean curves meet at epoch | seeds |",
        "| --- " * 5 + "|",
    ]

    def cell(r, when: str) -> str:
        treated, control = getattr(r, f"{when}_treated"), getattr(r, f"{when}_control")
        if pd.isna(treated):
            return "–"
        mean, low, high = (getattr(r, f"{when}_relative_{k}") for k in ("difference", "ci_low", "ci_high"))
        ci = "" if pd.isna(low) else f", {100 * low:+.1f} … {100 * high:+.1f} %"
        return f"{treated:.4f} / {control:.4f} ({100 * mean:+.1f} %{ci})"

    for r in start.itertuples():
        meet = "not within the shared epochs" if pd.isna(r.curves_meet_epoch) else f"{int(r.curves_meet_epoch)}"
        rows.append(
            f"| {r.family} | {cell(r, 'initial')} | {cell(r, 'first_epoch')} | {meet} (of {r.epochs_compared}) "
            f"| {r.seeds} |"
        )
    return "\n".join(rows) + "\n"
