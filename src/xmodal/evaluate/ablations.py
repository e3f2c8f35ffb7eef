"""One table and one plot per ablation axis, from each experiment's evaluation."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from xmodal.core.plotting import save_figure  # noqa: E402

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
    sns.set_theme(style="whitegrid", context="paper", font_scale=0.9)
    for axis, grp in table.groupby("axis"):
        fig, axs = plt.subplots(1, 3, figsize=(8.4, 2.6), constrained_layout=True)
        for ax, (metric, label) in zip(axs, METRICS):
            sns.pointplot(data=grp, x="setting", y=metric, hue="model", ax=ax, errorbar=None, markersize=4)
            ax.set_xlabel(axis)
            ax.set_ylabel(label)
            if ax is not axs[-1] and ax.get_legend():
                ax.get_legend().remove()
        if axs[-1].get_legend():
            axs[-1].legend(fontsize=6)
        fig.suptitle(f"Ablation over {axis} (test; mean over seeds)", fontsize=8)
        save_figure(fig, plot_dir / axis)
    return table
