"""The data-efficiency axis: recognition against the number of training sequences per object, for
every run, and the paired transfer − scratch difference at each size, with the claims decided at
each size (each declared comparison at each size is its own family, evaluate.claims)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from xmodal.core.plotting import save_figure  # noqa: E402
from xmodal.evaluate.claims import ClaimRules, claims_markdown, claims_table, mean_ci  # noqa: E402
from xmodal.evaluate.models import METRIC_LABELS as METRICS  # noqa: E402
from xmodal.evaluate.models import MODEL_NAMES, palette  # noqa: E402

SIZE = "train_sequences"


def size_table(per_seed: pd.DataFrame) -> pd.DataFrame:
    """Mean and 95 % t-interval over seeds per (model, size), test sequences."""
    rows = []
    test = per_seed[(per_seed["split"] == "test") & (per_seed["unit"] == "sequence")]
    for (model, size), grp in test.groupby(["model", SIZE]):
        row = {"model": model, SIZE: size, "seeds": grp["seed"].nunique()}
        for metric in METRICS:
            bounds = (0.0, 1.0) if metric == "shape_accuracy" else None
            row[metric], row[f"{metric}_ci_low"], row[f"{metric}_ci_high"] = mean_ci(grp[metric].to_numpy(), bounds)
        rows.append(row)
    return pd.DataFrame(rows)


def difference_table(claims: pd.DataFrame) -> pd.DataFrame:
    """The paired transfer − scratch difference per size and pair, from the claims table's rows."""
    rows = claims[claims["metric"].isin(METRICS)]
    # dropna: only the (treated, control) pairs that exist, not every combination of the two
    table = rows.pivot_table(index=["treated", "control", SIZE], columns="metric", values=["mean", "ci_low", "ci_high"])
    table.columns = [metric if stat == "mean" else f"{metric}_{stat}" for stat, metric in table.columns]
    table = table.reset_index()
    table.insert(0, "difference", table["treated"] + " - " + table["control"])
    return table


def efficiency_figure(sizes: pd.DataFrame, differences: pd.DataFrame) -> plt.Figure:
    """Top: each metric against training-set size, per model with its 95 % band. Bottom: the paired
    transfer − scratch difference, with its band and the zero line."""
    fig, axes = plt.subplots(2, len(METRICS), figsize=(4.0 * len(METRICS), 6.2), constrained_layout=True, squeeze=False)
    colours = palette(sorted(set(sizes["model"])))
    for col, (metric, label) in enumerate(METRICS.items()):
        ax = axes[0, col]
        for model, grp in sizes.groupby("model"):
            grp = grp.sort_values(SIZE)
            ax.plot(grp[SIZE], grp[metric], marker="o", ms=3, color=colours[model], label=model)
            ax.fill_between(
                grp[SIZE], grp[f"{metric}_ci_low"], grp[f"{metric}_ci_high"], color=colours[model], alpha=0.15
            )
        ax.set_xscale("log", base=2)
        ax.set_xlabel("training sequences per object")
        ax.set_ylabel(label)
        ax = axes[1, col]
        for name, grp in differences.groupby("difference"):
            grp = grp.sort_values(SIZE)
            colour = colours.get(MODEL_NAMES[grp["treated"].iloc[0]], "black")
            ax.plot(grp[SIZE], grp[metric], marker="o", ms=3, color=colour, label=name)
            ax.fill_between(grp[SIZE], grp[f"{metric}_ci_low"], grp[f"{metric}_ci_high"], color=colour, alpha=0.15)
        ax.axhline(0, color="grey", lw=0.8)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("training sequences per object")
        ax.set_ylabel(f"Δ {label} (transfer − scratch)")
    axes[0, -1].legend(fontsize=6, loc="center left", bbox_to_anchor=(1, 0.5))
    if not differences.empty:
        axes[1, -1].legend(fontsize=6, loc="center left", bbox_to_anchor=(1, 0.5))
    for ax in axes.flat:
        ticks = sorted(set(sizes[SIZE]))
        ax.set_xticks(ticks, [str(t) for t in ticks])
    return fig


def collect_data_efficiency(
    per_seed_paths: list, sizes: list[int], out_dir: Path | str, rules: ClaimRules, error_paths: list | None = None
) -> pd.DataFrame:
    """Tables, claims and the figure of the axis from each size's evaluation (per_seed.csv, and
    errors.parquet for the bootstrap over test sequences)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    per_seed = pd.concat(
        [pd.read_csv(path).assign(**{SIZE: size}) for path, size in zip(per_seed_paths, sizes)], ignore_index=True
    )
    errors = None
    if error_paths:
        errors = pd.concat(
            [pd.read_parquet(path).assign(**{SIZE: size}) for path, size in zip(error_paths, sizes)], ignore_index=True
        )
    by_size = size_table(per_seed)
    claims = claims_table(per_seed, rules, errors, by=[SIZE])
    differences = difference_table(claims)
    for name, frame in (("by_size", by_size), ("differences", differences), ("claims", claims)):
        frame.to_csv(out / f"{name}.csv", index=False)
    (out / "by_size.md").write_text(by_size.to_markdown(index=False, floatfmt=".3f") + "\n")
    (out / "differences.md").write_text(differences.to_markdown(index=False, floatfmt=".3f") + "\n")
    (out / "claims.md").write_text(claims_markdown(claims, rules))
    sns.set_theme(style="whitegrid", context="paper", font_scale=0.9)
    save_figure(efficiency_figure(by_size, differences), out / "data_efficiency")
    return claims
