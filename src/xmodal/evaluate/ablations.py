"""One table and one plot per ablation axis, from the evaluation of each experiment on it."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from xmodal.core.plotting import save_figure  # noqa: E402
from xmodal.evaluate.models import palette  # noqa: E402

SETTING = {
    "alpha": ("phase1", "alpha"),
    "beta": ("phase1", "beta"),
    "window": ("windows", "length"),
    "modality": ("phase2", "channels"),
}
VISION_UNCHANGED = ("strategy", "modality")  # axes that leave phase 1 as it is: its row would only repeat
METRICS = [
    ("position_error_mm", "position error [mm]"),
    ("orientation_error_deg", "orientation error [deg]"),
    ("shape_accuracy", "shape accuracy"),
]


def collect(
    overall_paths: list, axis: str, names: list, settings: dict, table_csv, table_md, plot_stem
) -> pd.DataFrame:
    """The table and the plot of one ablation axis: the test metrics of each experiment on it (`names`,
    with their overall.csv in `overall_paths` and resolved settings in `settings`)."""
    rows = []
    for name, path in zip(names, overall_paths):
        frame = pd.read_csv(path)
        frame = frame[(frame["split"] == "test") & (frame["unit"].isin(["sequence", "image"]))]
        value = setting(axis, settings[name], name)
        for r in frame.itertuples():
            if axis in VISION_UNCHANGED and r.model.startswith("vision"):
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
    save_figure(ablation_figure(table, axis), plot_stem)
    return table


def setting(axis: str, exp: dict, name: str):
    """An experiment's value on the axis: its setting there (channel lists joined by '+'), else its name."""
    if axis not in SETTING:
        return name
    value = exp[SETTING[axis][0]][SETTING[axis][1]]
    return "+".join(value) if isinstance(value, list) else value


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
        if max(len(s) for s in order) > 6:  # names, not numbers: tilted so that neighbours do not overlap
            ax.tick_params(axis="x", labelrotation=25)
        if ax is not axs[-1] and ax.get_legend():
            ax.get_legend().remove()
    if axs[-1].get_legend():
        axs[-1].legend(fontsize=6)
    fig.suptitle(f"Ablation over {axis} (test; mean over seeds)", fontsize=8)
    return fig
