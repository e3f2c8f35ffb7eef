"""The paper's claims about transfer, decided on the twin from paired per-seed differences.

Each claim compares a transfer run with the run of the same model trained from scratch, seed by
seed (same seed, same data and split): the paper's LSTM (head, distill, init_state against none)
and the GRU reference (gru_head, gru_distill against gru_none). A claim is

  supported      the paired difference has the claimed sign and a paired t-test rejects "no
                 difference" at the 5 % level after Holm's correction over every row of the table
                 (identical differences on every seed give no test: inconclusive);
  not supported  the test rejects it with the opposite sign: transfer does worse;
  inconclusive   otherwise (too few seeds, or an effect inside the seeds' noise).

Beside each verdict: the mean difference with its 95 % t-interval, Cohen's d_z (mean over the
spread of the per-seed differences), the raw and Holm-adjusted p-values, and whether the paper's own
effect lies inside the interval (for head against none, the pair the paper reports).

"Starts training lower" reads the first epoch of the per-epoch test curve (every curve_every-th test
window, learning.phase2.curve_every); the other claims read the final test predictions, one answer
per test sequence.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats
from statsmodels.stats.multitest import multipletests

from xmodal.evaluate.models import MODEL_NAMES

ALPHA = 0.05
# claim -> (metric, the sign of treated - control the claim predicts)
CLAIMS = {
    "lowers position error": ("position_error_mm", -1),
    "lowers orientation error": ("orientation_error_deg", -1),
    "raises shape accuracy": ("shape_accuracy", +1),
    "starts training lower": ("first_epoch_test_error", -1),
}
# the paper's effect, proposed (head) minus baseline (none) on its test sequences (Results section);
# compared with the head - none pair only
PAPER_EFFECTS = {
    "position_error_mm": 23.80 - 42.08,
    "orientation_error_deg": 11.84 - 25.29,
    "shape_accuracy": 0.711 - 0.474,
    "first_epoch_test_error": None,  # shown as a curve only
}
# (transfer run, the same model from scratch)
PAIRS = [
    ("head", "none"),
    ("distill", "none"),
    ("init_state", "none"),
    ("gru_head", "gru_none"),
    ("gru_distill", "gru_none"),
]


def mean_ci(values: np.ndarray, bounds: tuple[float, float] | None = None) -> tuple[float, float, float]:
    """Mean and 95 % t-interval across seeds; an accuracy's interval is clipped to its bounds."""
    values = np.asarray(values, dtype=float)
    values = values[~np.isnan(values)]
    if len(values) == 0:
        return np.nan, np.nan, np.nan
    mean = float(values.mean())
    if len(values) < 2:
        return mean, np.nan, np.nan
    low, high = stats.t.interval(0.95, len(values) - 1, loc=mean, scale=stats.sem(values))
    if bounds is not None:
        low, high = max(low, bounds[0]), min(high, bounds[1])
    return mean, float(low), float(high)


def paired_test(differences: np.ndarray) -> dict:
    """Mean, 95 % t-interval, Cohen's d_z and the two-sided paired t-test p of per-seed differences."""
    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d)]
    mean, low, high = mean_ci(d)
    row = {"seeds": len(d), "mean": mean, "ci_low": low, "ci_high": high, "effect_size_dz": np.nan, "p": np.nan}
    if len(d) < 2:
        return row
    spread = d.std(ddof=1)
    if spread == 0:  # identical differences say nothing about the seeds' spread: no test, no verdict
        row.update(ci_low=mean, ci_high=mean)
        return row
    row.update(effect_size_dz=float(mean / spread), p=float(stats.ttest_1samp(d, 0.0).pvalue))
    return row


def verdict(mean: float, p_adjusted: float, direction: int) -> str:
    if np.isnan(p_adjusted) or p_adjusted >= ALPHA:
        return "inconclusive"
    return "supported" if np.sign(mean) == direction else "not supported"


def claims_table(
    per_seed: pd.DataFrame, split: str = "test", unit: str = "sequence", by: list[str] | None = None
) -> pd.DataFrame:
    """Every claim for every pair present in per_seed (columns model, split, unit, seed and the
    metrics; first_epoch_test_error where runs have a history), one set per value of the `by`
    columns (say, the training-set size), Holm-corrected over all rows together."""
    chosen = per_seed[(per_seed["split"] == split) & (per_seed["unit"] == unit)]
    groups = chosen.groupby(by) if by else [((), chosen)]
    rows = []
    for key, group in groups:
        where = dict(zip(by or [], key if isinstance(key, tuple) else (key,)))
        rows += [{**where, **row, "split": split, "unit": unit} for row in _pair_claims(group)]
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    tested = table["p"].notna()
    table["p_holm"] = np.nan
    if tested.any():
        table.loc[tested, "p_holm"] = multipletests(table.loc[tested, "p"], alpha=ALPHA, method="holm")[1]
    table["verdict"] = [verdict(r.mean, r.p_holm, r.direction) for r in table.itertuples()]
    return table.drop(columns="direction")


def _pair_claims(chosen: pd.DataFrame) -> list[dict]:
    rows = []
    for treated, control in PAIRS:
        a = chosen[chosen["model"] == MODEL_NAMES[treated]].set_index("seed")
        b = chosen[chosen["model"] == MODEL_NAMES[control]].set_index("seed")
        common = a.index.intersection(b.index)
        if len(common) == 0:
            continue
        for claim, (metric, direction) in CLAIMS.items():
            if metric not in chosen or a[metric].isna().all():
                continue
            test = paired_test((a.loc[common, metric] - b.loc[common, metric]).to_numpy())
            paper = PAPER_EFFECTS[metric] if (treated, control) == ("head", "none") else None
            rows.append(
                {
                    "claim": f"{treated} {claim}",
                    "treated": treated,
                    "control": control,
                    "metric": metric,
                    **test,
                    "paper_effect": paper,
                    "paper_effect_in_ci": None
                    if paper is None or np.isnan(test["ci_low"])
                    else bool(test["ci_low"] <= paper <= test["ci_high"]),
                    "direction": direction,
                }
            )
    return rows


def first_epoch_errors(runs: list[dict]) -> pd.DataFrame:
    """Per (model, seed): the test prediction error after the first epoch, from each run's history."""
    rows = []
    for run in runs:
        if run["history"] is None:
            continue
        history = pd.read_csv(run["history"])
        rows.append(
            {
                "model": MODEL_NAMES[run["strategy"]],
                "seed": run["seed"],
                "first_epoch_test_error": float(history["test_prediction"].iloc[0]),
            }
        )
    return pd.DataFrame(rows, columns=["model", "seed", "first_epoch_test_error"])


def claims_markdown(table: pd.DataFrame) -> str:
    if table.empty:
        return "No transfer run with its from-scratch partner in this experiment: no claim to decide.\n"
    extra = [c for c in table.columns if c == "train_sequences"]
    head = "| " + "".join(f"{c} | " for c in extra)
    rows = [
        head + "claim | verdict | treated − control (95 % CI) | d_z | p (Holm) | paper's effect | in CI | seeds |",
        "| --- " * (8 + len(extra)) + "|",
    ]
    for r in table.itertuples():
        lead = "| " + "".join(f"{getattr(r, c)} | " for c in extra)
        scale, fmt = (100, "{:+.1f} pts") if r.metric == "shape_accuracy" else (1, "{:+.3g}")
        cell = fmt.format(r.mean * scale)
        if not np.isnan(r.ci_low):
            cell += f" ({r.ci_low * scale:+.3g} … {r.ci_high * scale:+.3g})"
        paper = "–" if r.paper_effect is None or pd.isna(r.paper_effect) else fmt.format(r.paper_effect * scale)
        inside = (
            "–"
            if r.paper_effect_in_ci is None or pd.isna(r.paper_effect_in_ci)
            else ("yes" if r.paper_effect_in_ci else "no")
        )
        tested = "–" if np.isnan(r.p) else f"{r.p:.3g} ({r.p_holm:.3g})"
        size = "–" if np.isnan(r.effect_size_dz) else f"{r.effect_size_dz:.2f}"
        rows.append(
            f"{lead}{r.claim} | **{r.verdict}** | {cell} | {size} | {tested} | {paper} | {inside} | {r.seeds} |"
        )
    return "\n".join(rows) + "\n"
