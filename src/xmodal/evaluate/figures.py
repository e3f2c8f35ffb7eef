"""The paper's figures from an experiment's results: latent PCA, training curves, error box plots,
shape confusion tables and untrained-object results. Each is written as PNG and SVG."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402
from sklearn.decomposition import PCA  # noqa: E402
from sklearn.metrics import confusion_matrix  # noqa: E402

from xmodal.core import targets as tg  # noqa: E402
from xmodal.core.plotting import save_figure  # noqa: E402
from xmodal.evaluate.models import CONSTANT, palette  # noqa: E402

sns.set_theme(style="whitegrid", context="paper", font_scale=0.9)
# the experiment figures (evaluate_experiment) and the online ones (evaluate_online), by file stem
FIGURES = ("latent_pca", "training_curves", "error_boxplots", "shape_confusion", "untrained")
ONLINE_FIGURES = ("tracking_trained", "tracking_untrained", "online_snapshots")
PAIRS = [(0, 1), (2, 3), (0, 5), (3, 4)]  # PC1-PC2, PC3-PC4, PC1-PC6, PC4-PC5 (the paper discusses these)


def latent_pca(latent_npz: Path | str, shape_classes: dict[str, float], stem) -> None:
    """PCA of phase 1's sigmoid-layer latent over the training and test snapshots."""
    data = np.load(latent_npz)
    features = np.concatenate([data["train_features"], data["test_features"]])
    y = np.concatenate([data["train_y"], data["test_y"]])
    n_comp = min(6, features.shape[1], len(features))
    pcs = PCA(n_components=n_comp, random_state=0).fit_transform(features)
    shape_names = tg.shape_names(shape_classes)
    shape = np.array(shape_names)[tg.shape_class(y[:, 4], list(shape_classes.values()))]
    theta = tg.theta_deg(y[:, 2], y[:, 3])
    sphere = np.isclose(y[:, 2], 0) & np.isclose(y[:, 3], 0)
    pairs = [p for p in PAIRS if max(p) < n_comp]
    colourings = [
        ("shape", None),
        ("orientation [deg]", "twilight"),
        ("x position [mm]", "viridis"),
        ("y position [mm]", "viridis"),
    ]
    fig, axes = plt.subplots(
        len(colourings),
        len(pairs),
        figsize=(2.2 * len(pairs), 2.1 * len(colourings)),
        constrained_layout=True,
        squeeze=False,
    )
    for row, (label, cmap) in enumerate(colourings):
        for col, (i, j) in enumerate(pairs):
            ax = axes[row, col]
            if cmap is None:
                sns.scatterplot(
                    x=pcs[:, i],
                    y=pcs[:, j],
                    hue=shape,
                    hue_order=shape_names,
                    s=8,
                    ax=ax,
                    legend=(col == len(pairs) - 1),
                    linewidth=0,
                )
                if col == len(pairs) - 1:
                    ax.legend(fontsize=6, markerscale=0.8, loc="center left", bbox_to_anchor=(1, 0.5))
            else:
                c = {"orientation [deg]": theta, "x position [mm]": y[:, 0], "y position [mm]": y[:, 1]}[label]
                mask = ~sphere if label.startswith("orientation") else np.ones(len(c), bool)
                ax.scatter(pcs[~mask, i], pcs[~mask, j], s=6, c="lightgrey", linewidths=0)
                sc = ax.scatter(pcs[mask, i], pcs[mask, j], s=6, c=c[mask], cmap=cmap, linewidths=0)
                if col == len(pairs) - 1:
                    fig.colorbar(sc, ax=ax, label=label, shrink=0.8)
            ax.set_xlabel(f"PC{i + 1}")
            ax.set_ylabel(f"PC{j + 1}")
            ax.tick_params(labelsize=6)
    fig.suptitle(
        "Phase-1 latent (15-unit sigmoid layer), PCA over all snapshots; grey: spheres (no orientation)", fontsize=8
    )
    save_figure(fig, stem)


def training_curves(histories: dict[str, list[Path]], stem, constant: float | None = None) -> None:
    """Test prediction error per epoch: mean over seeds with a min-max band, per strategy; `constant`:
    the same error of one constant answer (evaluation.constant_curve_level), drawn as a line."""
    fig, ax = plt.subplots(figsize=(3.6, 2.6), constrained_layout=True)
    if constant is not None:
        ax.axhline(constant, color="grey", lw=0.9, ls="--", label="constant guess (training means)")
    for name, paths in histories.items():
        frames = [pd.read_csv(p)[["epoch", "test_prediction"]] for p in paths]
        table = pd.concat(frames).groupby("epoch")["test_prediction"]
        mean, low, high = table.mean(), table.min(), table.max()
        colour = palette([name])[name]
        ax.plot(mean.index, mean.values, label=name, lw=1.2, color=colour)
        ax.fill_between(mean.index, low.values, high.values, alpha=0.25, color=colour)
    ax.set_xlabel("epoch")
    ax.set_ylabel("test prediction error")
    ax.set_title("targets scaled to [0.2, 0.8]; band: seed min-max", fontsize=7)
    ax.legend(fontsize=7)
    save_figure(fig, stem)


def error_boxplots(errors: pd.DataFrame, order: list[str], stem) -> None:
    """Position and orientation errors on the test set: vision images, phase-2 sequences."""
    test = errors[(errors["split"] == "test") & (errors["unit"].isin(["image", "sequence"]))]
    test = test[test["model"].isin(order)]
    fig, axes = plt.subplots(1, 2, figsize=(6.4, 2.8), constrained_layout=True)
    for ax, col, label in zip(
        axes, ("position_error_mm", "orientation_error_deg"), ("position error [mm]", "orientation error [deg]")
    ):
        if test[col].isna().all():
            # no test answer scores this target (every test object a sphere, for orientation)
            ax.text(0.5, 0.5, "no test answer has one", ha="center", va="center", transform=ax.transAxes, fontsize=8)
            ax.set_xticks([])
            ax.set_ylabel(label)
            continue
        sns.boxplot(
            data=test,
            x="model",
            y=col,
            order=order,
            hue="model",
            hue_order=order,
            palette=palette(order),
            legend=False,
            ax=ax,
            showmeans=True,
            fliersize=1.5,
            linewidth=0.8,
            meanprops={"marker": "x", "markeredgecolor": "black"},
        )
        ax.set_xlabel("")
        ax.set_ylabel(label)
        ax.tick_params(axis="x", labelrotation=20, labelsize=7)
    fig.suptitle("Test errors, all seeds (x: mean; spheres excluded from orientation)", fontsize=8)
    save_figure(fig, stem)


def confusion_tables(errors: pd.DataFrame, order: list[str], shape_names: list[str], stem) -> dict[str, np.ndarray]:
    """Rows: true shape; columns: predicted; counts summed over seeds."""
    test = errors[(errors["split"] == "test") & (errors["unit"].isin(["image", "sequence"]))]
    fig, axes = plt.subplots(1, len(order), figsize=(3.0 * len(order), 2.9), constrained_layout=True, squeeze=False)
    tables = {}
    k = len(shape_names)
    for ax, model in zip(axes[0], order):
        sub = test[test["model"] == model]
        table = confusion(sub, k)
        tables[model] = table
        acc = np.trace(table) / max(1, table.sum())
        sns.heatmap(
            table,
            annot=True,
            fmt="d",
            cbar=False,
            cmap="Blues",
            ax=ax,
            xticklabels=shape_names,
            yticklabels=shape_names,
            annot_kws={"size": 7},
        )
        ax.set_title(f"{model}: {acc:.1%} ({np.trace(table)}/{table.sum()})", fontsize=8)
        ax.set_xlabel("predicted")
        ax.set_ylabel("true")
        ax.tick_params(labelsize=6)
    majority = test[test["model"] == CONSTANT]["shape_correct"].mean()
    if np.isfinite(majority):  # the constant guess answers the training set's majority shape
        fig.suptitle(
            f"Test shape, all seeds; the constant guess (the training majority) scores {majority:.1%}", fontsize=8
        )
    save_figure(fig, stem)
    return tables


def untrained_results(errors: pd.DataFrame, order: list[str], stem) -> None:
    """Per untrained object: position error and shape accuracy per sequence, by model."""
    data = errors[(errors["split"] == "untrained") & (errors["unit"] == "sequence") & errors["model"].isin(order)]
    fig, axes = plt.subplots(1, 2, figsize=(7.0, 2.9), constrained_layout=True)
    if data.empty:
        for ax in axes:
            ax.text(0.5, 0.5, "no untrained objects in this configuration", ha="center", va="center")
    else:
        sns.barplot(
            data=data,
            y="object",
            x="position_error_mm",
            hue="model",
            hue_order=order,
            palette=palette(order),
            ax=axes[0],
            errorbar=None,
        )
        sns.barplot(
            data=data,
            y="object",
            x="shape_correct",
            hue="model",
            hue_order=order,
            palette=palette(order),
            ax=axes[1],
            errorbar=None,
        )
        axes[0].set_xlabel("position error [mm]")
        axes[1].set_xlabel("shape accuracy")
        axes[1].set_ylabel("")
        axes[1].get_legend().remove()
        axes[0].legend(fontsize=6)
    fig.suptitle("Untrained objects (last window of each sequence, all seeds)", fontsize=8)
    save_figure(fig, stem)


def confusion(errors: pd.DataFrame, n_classes: int) -> np.ndarray:
    return confusion_matrix(errors["shape_true"], errors["shape_pred"], labels=list(range(n_classes)))
