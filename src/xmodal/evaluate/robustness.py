"""The robustness target: the reproduction's claims decided again over independently simulated twins.

One twin dataset is one draw of the recordings (its simulation seed); the seeds within it vary only
the training. A claim that holds on one draw may not hold on another, so the pooled verdict treats the
dataset as the unit: each dataset's mean paired difference over its seeds is one observation, and the
claims rules (evaluate.claims, the same families, Holm, TOST margins and paper's effects) run on
those K observations (a t-test with K - 1 degrees of freedom: the two-stage summary-statistics form
of a random-effects model, whose spread holds both the seed and the between-dataset variation).
Beside it, the verdict each dataset gives on its own seeds, so that a reader sees how a verdict moves
from one draw to the next, and the two spreads: the between-dataset standard deviation of the mean
difference and the within-dataset standard error over seeds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core.errors import InputError
from xmodal.evaluate.claims import ClaimRules, claims_table, interval_text, signed_text
from xmodal.evaluate.models import CONSTANT, METRIC_LABELS, MODEL_NAMES

KEYS = ["model", "split", "unit"]


def read_datasets(per_seed: dict[str, str | Path], seeds: list[int], strategies: list[str]) -> pd.DataFrame:
    """Every dataset's per-seed table (evaluation per_seed.csv), restricted to the robustness seeds
    and runs (and the constant guess), with a dataset column. A dataset lacking one of the seeds for
    a run is refused: a verdict pooled over unequal seeds would weigh the datasets unequally."""
    models = [MODEL_NAMES[s] for s in strategies]
    tables = []
    for dataset, path in per_seed.items():
        table = pd.read_csv(path)
        # the constant guess is one row per split (it has no training seed)
        table = table[(table["seed"].isin(seeds) & table["model"].isin(models)) | (table["model"] == CONSTANT)]
        for model in models:
            rows = table[table["model"] == model]
            missing = sorted(set(seeds) - set(rows["seed"].astype(int)))
            if missing:
                raise InputError(f"{path}", f"{model} lacks the robustness seed(s) {missing}")
        tables.append(table.assign(dataset=dataset))
    return pd.concat(tables, ignore_index=True)


def dataset_means(per_seed: pd.DataFrame) -> pd.DataFrame:
    """One row per (model, split, unit, dataset): the mean over seeds, with the dataset's position
    (0, 1, …) as its 'seed', so that evaluate.claims pairs the arms dataset by dataset."""
    metrics = [c for c in per_seed.columns if c not in KEYS + ["seed", "dataset"] and not c.startswith("collapsed")]
    numeric = per_seed[KEYS + ["dataset"] + metrics].copy()
    numeric[metrics] = numeric[metrics].apply(pd.to_numeric, errors="coerce")
    means = numeric.groupby(KEYS + ["dataset"], sort=False).mean().reset_index()
    order = {name: k for k, name in enumerate(dict.fromkeys(per_seed["dataset"]))}
    return means.assign(seed=means["dataset"].map(order)).drop(columns="dataset")


def model_spread(per_seed: pd.DataFrame) -> pd.DataFrame:
    """Per model and metric on the test sequences: each dataset's mean over its seeds, the mean over
    datasets and the standard deviation between them (the spread another draw of the twin adds to a
    headline number), beside the mean within-dataset standard deviation over seeds."""
    test = per_seed[(per_seed["split"] == "test") & (per_seed["unit"] == "sequence")]
    rows = []
    for model, group in test.groupby("model", sort=False):
        for metric in METRIC_LABELS:
            if metric not in group or group[metric].isna().all():
                continue
            by_dataset = group.groupby("dataset", sort=False)[metric]
            means = by_dataset.mean()
            rows.append(
                {
                    "model": model,
                    "metric": metric,
                    **{f"mean_{d}": float(v) for d, v in means.items()},
                    "mean": float(means.mean()),
                    "sd_between_datasets": float(means.std(ddof=1)) if len(means) > 1 else np.nan,
                    "sd_between_seeds": float(by_dataset.std(ddof=1).mean()),
                }
            )
    return pd.DataFrame(rows)


def spread_markdown(spread: pd.DataFrame) -> str:
    if spread.empty:
        return ""
    lines = [
        "| model | metric | mean over datasets | SD between datasets | SD between seeds (mean) |",
        "| --- " * 5 + "|",
    ]
    for r in spread.itertuples():
        scale, unit = (100, " %") if r.metric == "shape_accuracy" else (1, "")
        sd = "–" if pd.isna(r.sd_between_datasets) else f"{r.sd_between_datasets * scale:.2f}{unit}"
        seeds = f"{r.sd_between_seeds * scale:.2f}{unit}"
        lines.append(f"| {r.model} | {METRIC_LABELS[r.metric]} | {r.mean * scale:.2f}{unit} | {sd} | {seeds} |")
    return "\n".join(lines) + "\n"


def robustness_claims(per_seed: pd.DataFrame, rules: ClaimRules) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(pooled, per_dataset): the claims decided over the datasets' means, and per dataset over its
    seeds; pooled carries the between-dataset SD and the mean within-dataset SE of each claim."""
    per_dataset = claims_table(per_seed, rules, by=["dataset"])
    pooled = claims_table(dataset_means(per_seed), rules)
    summary = per_dataset.groupby("claim").agg(
        sd_between=("mean", "std"), se_within=("se", lambda se: float(np.sqrt((se**2).mean())))
    )
    pooled = pooled.merge(summary, left_on="claim", right_index=True, how="left")
    return pooled, per_dataset


def _spread(value: float, metric: str) -> str:
    scale, unit = (100, " pts") if metric == "shape_accuracy" else (1, "")
    return "–" if pd.isna(value) else f"{value * scale:.3g}{unit}"


def _yes_no(value) -> str:
    return "–" if value is None or pd.isna(value) else ("yes" if value else "no")


def robustness_markdown(pooled: pd.DataFrame, per_dataset: pd.DataFrame, seeds: list[int], rules: ClaimRules) -> str:
    if pooled.empty:
        return "No transfer run with its from-scratch partner among the robustness runs: no claim to decide.\n"
    datasets = list(dict.fromkeys(per_dataset["dataset"]))
    rows = [
        "| claim | verdict over datasets | mean over datasets (95 % CI) | family-adjusted CI | p (Holm) "
        "| TOST p (Holm), margin | paper's effect excluded | between-dataset SD | within-dataset SE | "
        + " | ".join(datasets)
        + " |",
        "| --- " * (9 + len(datasets)) + "|",
    ]
    for r in pooled.itertuples():
        unit = " pts" if r.metric == "shape_accuracy" else ""
        tested = "–" if pd.isna(r.p) else f"{r.p:.3g} ({r.p_holm:.3g})"
        margin = _spread(r.margin, r.metric)
        tost = "–" if pd.isna(r.p_tost) else f"{r.p_tost:.3g} ({r.p_tost_holm:.3g}), ±{margin}"
        own = per_dataset[per_dataset["claim"] == r.claim].set_index("dataset")
        cells = [
            f"{own.at[d, 'verdict']} ({signed_text(own.at[d, 'mean'], r.metric)})" if d in own.index else "–"
            for d in datasets
        ]
        rows.append(
            f"| {r.claim} | **{r.verdict}** | {signed_text(r.mean, r.metric)}{unit} "
            f"{interval_text(r.ci_low, r.ci_high, r.metric)} | {interval_text(r.adj_ci_low, r.adj_ci_high, r.metric)} "
            f"| {tested} | {tost} | {_yes_no(r.paper_effect_excluded)} | {_spread(r.sd_between, r.metric)} "
            f"| {_spread(r.se_within, r.metric)} | " + " | ".join(cells) + " |"
        )
    note = (
        f"\n{len(datasets)} independently simulated twins ({', '.join(datasets)}), seeds {seeds} on each. "
        "The verdict over datasets takes each dataset's mean paired difference over its seeds as one "
        f"observation (t-test with {len(datasets) - 1} degrees of freedom, Holm within each comparison's "
        f"family at level {rules.alpha:g}, TOST against the declared margins); its interval holds the seed "
        "and the between-dataset variation. The last columns give each dataset's own verdict over its "
        "seeds, with its mean difference.\n"
    )
    return "\n".join(rows) + "\n" + note


def decide_robustness(
    per_seed: dict[str, str | Path],
    seeds: list[int],
    strategies: list[str],
    rules: ClaimRules,
    table_out: str | Path,
    markdown_out: str | Path,
    per_dataset_out: str | Path,
    models_out: str | Path,
) -> pd.DataFrame:
    """Rule decide_robustness: per_seed maps each dataset's name (the default twin first) to its
    reproduction's per_seed.csv; writes the pooled claims (csv, markdown), the per-dataset ones and
    each model's spread over the datasets."""
    if len(per_seed) < 2:
        raise InputError("config: robustness.dataset_seeds", "needs at least one twin beside the default one")
    table = read_datasets(per_seed, seeds, strategies)
    pooled, per_dataset = robustness_claims(table, rules)
    spread = model_spread(table)
    pooled.to_csv(table_out, index=False)
    per_dataset.to_csv(per_dataset_out, index=False)
    spread.to_csv(models_out, index=False)
    text = robustness_markdown(pooled, per_dataset, seeds, rules)
    if not spread.empty:
        text += "\nEach model on the test sequences, over the datasets:\n\n" + spread_markdown(spread)
    Path(markdown_out).write_text(text)
    return pooled
