"""One table and one plot per ablation axis, from each experiment's evaluation."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from xmodal.core.plotting import save_figure  # noqa: E402
from xmodal.evaluate.models import palette  # noqa: E402

SETTING = {"alpha": ("phase1", "alpha"), "beta": ("phase1", "beta"), "window": ("windows", "length")}
METRICS = [
    ("position_error_mm", "position error [mm]"),
    ("orientation_error_deg", "orientation error [deg]"),
    ("shape_accuracy", "shape accuracy"),
]


def collect(
    overall_paths: list, experiments: list, axes: dict, settings: dict, table_csv, table_md, plot_dir
) -> pd.DataFrame:
    frames = {name: pd.read_csv(path) for name, path in zip(experiments, overall_paths)}
    rows = []
    for axis, names in axes.items():
        for name in names:
            frame = frames[name]
            frame = frame[(frame["split"] == "test") & (frame["unit"].isin(["sequence", "image"]))]
            exp = settings[name]
            value = exp[SETTING[axis][0]][SETTING[axis][1]] if axis in SETTING else name
            for r in frame.itertuples():
                if axis == "strategy" and r.model.startswith("vision"):
                    continue
                rows.append(
                    {
                        "axis": axis,
                        "setting": value,
                        "experiment": name,
                        "model": r.model,
                        "seeds": r.seeds,
                        **{m: getattr(r, m) for m, _ in METRICS},
                    }
                )
    table = pd.DataFrame(rows)
    table.to_csv(table_csv, index=False)
    Path(table_md).write_text(table.to_markdown(index=False, floatfmt=".3f") + "\n")
    plot_dir = Path(plot_dir)
    plot_dir.mkdir(parents=True, exist_ok=True)
    for axis, grp in table.groupby("axis"):
        save_figure(ablation_figure(grp, axis), plot_dir / axis)
    return table


def setting_order(settings) -> list[str]:
    """Settings as category labels: numbers in increasing order (0 and 0.25 on one axis), names as listed."""
    unique = list(dict.fromkeys(settings))
    numeric = all(isinstance(s, int | float) and not isinstance(s, bool) for s in unique)
    return [str(s) for s in (sorted(unique) if numeric else unique)]


def ablation_figure(rows: pd.DataFrame, axis: str):
    """One panel per metric: each model's mean over seeds at every setting of the axis, one point per row."""
    data = rows.assign(setting=rows["setting"].map(str))
    order = setting_order(rows["setting"])
    models = list(dict.fromkeys(data["model"]))
    sns.set_theme(style="whitegrid", context="paper", font_scale=0.9)
    fig, axs = plt.subplots(1, 3, figsize=(8.4, 2.6), constrained_layout=True)
    for ax, (metric, label) in zip(axs, METRICS):
        sns.pointplot(
            data=data,
            x="setting",
            y=metric,
            hue="model",
            order=order,
            hue_order=models,
            palette=palette(models),
            ax=ax,
            errorbar=None,
            markersize=4,
        )
        ax.set_xlabel(axis)
        ax.set_ylabel(label)
        if ax is not axs[-1] and ax.get_legend():
            ax.get_legend().remove()
    if axs[-1].get_legend():
        axs[-1].legend(fontsize=6)
    fig.suptitle(f"Ablation over {axis} (test; mean over seeds)", fontsize=8)
    return fig
