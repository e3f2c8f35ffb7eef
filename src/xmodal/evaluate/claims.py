"""The paper's claims about transfer, decided from paired per-seed differences under declared rules.

Each claim compares a transfer run with the run of the same model trained from scratch, seed by
seed (same seed, same data and split). The comparisons and the rules are declared in the config
(`claims`, read into ClaimRules) before a run; each comparison (and, on the data-efficiency axis,
each comparison at each size) is its own family of claims for the multiple-comparison correction, so
that adding an unrelated run to an experiment never changes a pair's verdict. A claim is

  supported        a paired t-test rejects "no difference" at level alpha after Holm's correction
                   within its family, with the claimed sign;
  not supported    the same test rejects it with the opposite sign: transfer does worse;
  equivalent       a paired TOST (two one-sided tests against the metric's declared margin,
                   Holm-corrected within the family) shows the difference lies inside ± margin;
  paper's effect excluded
                   none of the above, but the family-adjusted interval excludes the paper's own
                   effect (only where the paper reports one: head against none);
  inconclusive     otherwise (identical differences on every seed give no test).

Beside each verdict: the mean difference with its unadjusted 95 % t-interval and its
family-adjusted (Bonferroni, simultaneous over the family) interval, both over seeds; a 95 %
bootstrap interval that also resamples the test sequences (within each object) and the verdict the
same rules give on the bootstrap's intervals; Cohen's d_z; raw and Holm-adjusted p of both tests;
and, where a constant-guess row is present, whether both arms beat the constant guess.

"Starts training lower" reads the first epoch of the per-epoch test curve (every curve_every-th test
window, learning.phase2.curve_every); the other claims read the final test predictions, one answer
per test sequence.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats
from statsmodels.stats.multitest import multipletests
from statsmodels.stats.weightstats import ttost_paired

from xmodal.evaluate.models import CONSTANT, MODEL_NAMES

# claim -> (metric, the sign of treated - control the claim predicts)
CLAIMS = {
    "lowers position error": ("position_error_mm", -1),
    "lowers orientation error": ("orientation_error_deg", -1),
    "raises shape accuracy": ("shape_accuracy", +1),
    "starts training lower": ("first_epoch_test_error", -1),
}
# the per-answer column of the errors table behind each per-seed metric (None: one value per seed)
ANSWER_COLUMN = {
    "position_error_mm": "position_error_mm",
    "orientation_error_deg": "orientation_error_deg",
    "shape_accuracy": "shape_correct",
    "first_epoch_test_error": None,
}
# the paper's effect, proposed (head) minus baseline (none) on its test sequences (Results section);
# compared with the head - none pair only
PAPER_EFFECTS = {
    "position_error_mm": 23.80 - 42.08,
    "orientation_error_deg": 11.84 - 25.29,
    "shape_accuracy": 0.711 - 0.474,
    "first_epoch_test_error": None,  # shown as a curve only
}
PAPER_PAIR = ("head", "none")
VERDICTS = ("supported", "not supported", "equivalent", "paper's effect excluded", "inconclusive")


@dataclass(frozen=True)
class ClaimRules:
    """How claims are decided (config `claims`): declared before a run, one object for every table."""

    alpha: float = 0.05
    # (transfer run, the same model from scratch): each pair is its own family
    comparisons: tuple[tuple[str, str], ...] = (
        ("head", "none"),
        ("distill", "none"),
        ("init_state", "none"),
        ("gru_head", "gru_none"),
        ("gru_distill", "gru_none"),
    )
    # metric -> the difference that counts as none (paired TOST); None: no equivalence test
    margins: dict = field(
        default_factory=lambda: {
            "position_error_mm": 2.0,
            "orientation_error_deg": 3.0,
            "shape_accuracy": 0.03,
            "first_epoch_test_error": None,
        }
    )
    bootstrap_resamples: int = 2000
    bootstrap_seed: int = 0

    @classmethod
    def from_config(cls, claims: dict) -> ClaimRules:
        """From the validated config section `claims` (workflow/schemas/config.schema.yaml)."""
        expected = {"alpha", "comparisons", "equivalence_margins", "bootstrap"}
        if set(claims) != expected:
            raise ValueError(f"config claims: expected the keys {sorted(expected)}, got {sorted(claims)}")
        unknown = set(claims["equivalence_margins"]) - set(ANSWER_COLUMN)
        if unknown:
            raise ValueError(f"config claims.equivalence_margins: unknown metric(s) {sorted(unknown)}")
        return cls(
            alpha=float(claims["alpha"]),
            comparisons=tuple((str(t), str(c)) for t, c in claims["comparisons"]),
            margins={m: claims["equivalence_margins"].get(m) for m in ANSWER_COLUMN},
            bootstrap_resamples=int(claims["bootstrap"]["resamples"]),
            bootstrap_seed=int(claims["bootstrap"]["seed"]),
        )


def mean_ci(
    values: np.ndarray, bounds: tuple[float, float] | None = None, level: float = 0.95
) -> tuple[float, float, float]:
    """Mean and t-interval across seeds; an accuracy's interval is clipped to its bounds. Values that
    agree exactly say nothing about the spread: no interval."""
    values = np.asarray(values, dtype=float)
    values = values[~np.isnan(values)]
    if len(values) == 0:
        return np.nan, np.nan, np.nan
    mean = float(values.mean())
    if len(values) < 2:
        return mean, np.nan, np.nan
    if np.all(values == values[0]):
        return mean, np.nan, np.nan
    low, high = stats.t.interval(level, len(values) - 1, loc=mean, scale=stats.sem(values))
    if bounds is not None:
        low, high = max(low, bounds[0]), min(high, bounds[1])
    return mean, float(low), float(high)


def paired_test(differences: np.ndarray, margin: float | None = None) -> dict:
    """Mean, its standard error and 95 % t-interval, Cohen's d_z, the two-sided paired t-test p and,
    with a margin, the paired TOST p (difference inside ± margin) of per-seed differences."""
    d = np.asarray(differences, dtype=float)
    d = d[~np.isnan(d)]
    mean, low, high = mean_ci(d)
    row = {
        "seeds": len(d),
        "mean": mean,
        "se": float(stats.sem(d)) if len(d) > 1 else np.nan,
        "ci_low": low,
        "ci_high": high,
        "effect_size_dz": np.nan,
        "p": np.nan,
        "p_tost": np.nan,
    }
    if len(d) < 2 or d.std(ddof=1) == 0:  # identical differences say nothing about the seeds' spread: no test
        return row if len(d) < 2 else {**row, "ci_low": mean, "ci_high": mean}
    row.update(effect_size_dz=float(mean / d.std(ddof=1)), p=float(stats.ttest_1samp(d, 0.0).pvalue))
    if margin is not None:
        row["p_tost"] = float(ttost_paired(d, np.zeros_like(d), -margin, margin)[0])
    return row


def paired_bootstrap(
    differences: np.ndarray, strata: np.ndarray, levels: dict[str, float], resamples: int, seed: int
) -> dict[str, tuple[float, float]]:
    """Percentile intervals of the mean paired difference when both the seeds and the test answers vary.

    differences: (seeds, answers), treated - control per seed and test answer (NaN: not scored, e.g. a
    sphere's orientation). Each resample draws the seeds with replacement and, independently, the
    answers with replacement within each stratum (object), the same answers for every seed: the test
    set is shared by the seeds, and its objects are fixed (the trained objects), so each keeps its
    share. levels: name -> two-sided coverage. Returns name -> (low, high)."""
    d = np.asarray(differences, dtype=float)
    scored = ~np.isnan(d).any(axis=0)
    d, strata = d[:, scored], np.asarray(strata)[scored]
    if d.size == 0:
        return {name: (np.nan, np.nan) for name in levels}
    rng = np.random.default_rng(seed)
    n_seeds, n_answers = d.shape
    seed_counts = np.stack(
        [np.bincount(row, minlength=n_seeds) for row in rng.integers(0, n_seeds, (resamples, n_seeds))]
    )
    answer_counts = np.zeros((resamples, n_answers))
    for stratum in np.unique(strata):
        members = np.flatnonzero(strata == stratum)
        draws = members[rng.integers(0, len(members), (resamples, len(members)))]
        np.add.at(answer_counts, (np.arange(resamples)[:, None], draws), 1.0)
    # mean over the drawn seeds of the mean over the drawn answers, as weighted sums
    means = np.einsum("bs,sa,ba->b", seed_counts, d, answer_counts) / (n_seeds * n_answers)
    return {
        name: tuple(float(q) for q in np.quantile(means, [(1 - level) / 2, (1 + level) / 2]))
        for name, level in levels.items()
    }


def decide(
    mean: float,
    direction: int,
    significant: bool,
    equivalent: bool,
    adjusted: tuple[float, float],
    paper_effect: float | None,
) -> str:
    """The verdict scale, in this order of precedence (module docstring)."""
    if significant:
        return "supported" if np.sign(mean) == direction else "not supported"
    if equivalent:
        return "equivalent"
    if paper_effect is not None and not np.isnan(adjusted[0]) and not adjusted[0] <= paper_effect <= adjusted[1]:
        return "paper's effect excluded"
    return "inconclusive"


def claims_table(
    per_seed: pd.DataFrame,
    rules: ClaimRules,
    errors: pd.DataFrame | None = None,
    split: str = "test",
    unit: str = "sequence",
    by: list[str] | None = None,
) -> pd.DataFrame:
    """Every claim for every declared pair present in per_seed (columns model, split, unit, seed and the
    metrics; first_epoch_test_error where runs have a history), one set per value of the `by` columns
    (say, the training-set size). errors: the per-answer table (evaluation.haptic_errors) for the
    bootstrap over test sequences; without it the bootstrap resamples seeds only. Each (by, pair) is
    one family."""
    chosen = per_seed[(per_seed["split"] == split) & (per_seed["unit"] == unit)]
    answers = None if errors is None else errors[(errors["split"] == split) & (errors["unit"] == unit)]
    groups = chosen.groupby(by) if by else [((), chosen)]
    families = []
    for key, group in groups:
        where = dict(zip(by or [], key if isinstance(key, tuple) else (key,)))
        group_answers = answers
        if answers is not None and where:
            group_answers = answers.loc[(answers[list(where)] == pd.Series(where)).all(axis=1)]
        for treated, control in rules.comparisons:
            rows = _pair_claims(group, group_answers, treated, control, rules)
            if rows:
                families.append(_decide_family([{**where, **row, "split": split, "unit": unit} for row in rows], rules))
    return pd.concat(families, ignore_index=True) if families else pd.DataFrame()


def _pair_claims(
    chosen: pd.DataFrame, answers: pd.DataFrame | None, treated: str, control: str, rules: ClaimRules
) -> list[dict]:
    a = chosen[chosen["model"] == MODEL_NAMES[treated]].set_index("seed")
    b = chosen[chosen["model"] == MODEL_NAMES[control]].set_index("seed")
    common = a.index.intersection(b.index)
    if len(common) == 0:
        return []
    constant = chosen[chosen["model"] == CONSTANT]
    rows = []
    for claim, (metric, direction) in CLAIMS.items():
        if metric not in chosen or a[metric].isna().all():
            continue
        difference = (a.loc[common, metric] - b.loc[common, metric]).to_numpy()
        test = paired_test(difference, rules.margins.get(metric))
        paper = PAPER_EFFECTS[metric] if (treated, control) == PAPER_PAIR else None
        n = f"n_{metric}"
        rows.append(
            {
                "claim": f"{treated} {claim}",
                "family": f"{treated} - {control}",
                "treated": treated,
                "control": control,
                "metric": metric,
                **test,
                "n_per_seed": int(a[n].iloc[0]) if n in a else np.nan,
                "margin": rules.margins.get(metric),
                "paper_effect": paper,
                "arms_beat_constant": _arms_beat_constant(
                    a.loc[common, metric], b.loc[common, metric], constant, metric, direction
                ),
                "differences": difference,
                "answers": _answer_differences(answers, treated, control, list(common), metric),
                "direction": direction,
            }
        )
    return rows


def _arms_beat_constant(treated: pd.Series, control: pd.Series, constant: pd.DataFrame, metric: str, direction: int):
    """Whether both arms' 95 % intervals lie on the better side of the constant guess (None: no guess)."""
    if constant.empty or metric not in constant or constant[metric].isna().all():
        return None
    guess = float(constant[metric].iloc[0])
    better = []
    for arm in (treated, control):
        _, low, high = mean_ci(arm.to_numpy())
        better.append(bool(high < guess) if direction < 0 else bool(low > guess))
    return all(better)


def _answer_differences(answers, treated: str, control: str, seeds: list, metric: str):
    """(seeds × answers) treated - control per test answer, with each answer's object; None where the
    metric has one value per seed or no per-answer table is given."""
    column = ANSWER_COLUMN[metric]
    if answers is None or column is None:
        return None
    arms = []
    for run in (treated, control):
        rows = answers[(answers["model"] == MODEL_NAMES[run]) & answers["seed"].isin(seeds)]
        arms.append(rows.pivot_table(index=["object", "recording"], columns="seed", values=column, dropna=False))
    a, b = arms
    if a.empty or not a.index.equals(b.index):
        return None
    return (a[seeds] - b[seeds]).to_numpy().T, a.index.get_level_values("object").to_numpy()


def _decide_family(rows: list[dict], rules: ClaimRules) -> pd.DataFrame:
    """Holm within the family's rows, family-adjusted intervals, bootstrap intervals, verdicts."""
    table = pd.DataFrame(rows)
    m = len(table)
    table["family_size"] = m
    for p, adjusted in (("p", "p_holm"), ("p_tost", "p_tost_holm")):
        table[adjusted] = np.nan
        tested = table[p].notna()
        if tested.any():
            table.loc[tested, adjusted] = multipletests(table.loc[tested, p], alpha=rules.alpha, method="holm")[1]
    # Bonferroni levels: simultaneous over the family's m claims (two-sided, and TOST's 1 - 2 alpha)
    levels = {"ci": 0.95, "adj": 1 - rules.alpha / m, "tost": 1 - 2 * rules.alpha / m}
    decided = []
    for r in table.to_dict(orient="records"):
        paper = None if r["paper_effect"] is None or pd.isna(r["paper_effect"]) else float(r["paper_effect"])
        margin = None if r["margin"] is None or pd.isna(r["margin"]) else float(r["margin"])
        adjusted = mean_ci(r["differences"], level=levels["adj"])[1:]
        # without per-answer errors (or for a per-seed metric) the bootstrap resamples seeds only
        answers = r["answers"] or (np.asarray(r["differences"], dtype=float)[:, None], np.zeros(1))
        boot = paired_bootstrap(*answers, levels, rules.bootstrap_resamples, rules.bootstrap_seed)
        verdict = decide(
            r["mean"], r["direction"], r["p_holm"] < rules.alpha, r["p_tost_holm"] < rules.alpha, adjusted, paper
        )
        # the same rules on the bootstrap's intervals: does the verdict survive test-set sampling?
        low, high = boot["adj"]
        inside = margin is not None and -margin < boot["tost"][0] and boot["tost"][1] < margin
        with_sampling = decide(r["mean"], r["direction"], low > 0 or high < 0, inside, boot["adj"], paper)
        decided.append(
            {
                "adj_ci_low": adjusted[0],
                "adj_ci_high": adjusted[1],
                "boot_ci_low": boot["ci"][0],
                "boot_ci_high": boot["ci"][1],
                "boot_adj_ci_low": boot["adj"][0],
                "boot_adj_ci_high": boot["adj"][1],
                "paper_effect_excluded": None
                if paper is None or np.isnan(adjusted[0])
                else not adjusted[0] <= paper <= adjusted[1],
                "verdict": verdict,
                "verdict_with_test_sampling": with_sampling,
            }
        )
    table = pd.concat([table, pd.DataFrame(decided)], axis=1)
    return table.drop(columns=["direction", "answers", "differences"])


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


def training_start(runs: list[dict], rules: ClaimRules) -> pd.DataFrame:
    """How much lower a transfer run starts, per declared pair with histories: both arms' test
    prediction error at initialisation (metrics.json's initial_test_prediction, before any step) and
    after the first epoch, each as a relative difference per seed (mean and 95 % interval), and the
    first epoch at which the transfer run's mean curve (over seeds) is no longer below the scratch
    run's, over the epochs every seed of both ran."""
    curves: dict[str, dict[int, pd.Series]] = {}
    initial: dict[str, dict[int, float]] = {}
    for run in runs:
        if run["history"] is None:
            continue
        history = pd.read_csv(run["history"]).set_index("epoch")["test_prediction"]
        curves.setdefault(run["strategy"], {})[run["seed"]] = history
        start = json.loads(Path(run["metrics"]).read_text())["initial_test_prediction"]
        initial.setdefault(run["strategy"], {})[run["seed"]] = float(start)
    rows = []
    for treated, control in rules.comparisons:
        if treated not in curves or control not in curves:
            continue
        seeds = sorted(set(curves[treated]) & set(curves[control]))
        if not seeds:
            continue
        a = pd.DataFrame({s: curves[treated][s] for s in seeds}).dropna()
        b = pd.DataFrame({s: curves[control][s] for s in seeds}).dropna()
        shared = a.index.intersection(b.index)
        row = {"family": f"{treated} - {control}", "seeds": len(seeds)}
        starts = {
            "initial": (
                np.array([initial[treated][s] for s in seeds]),
                np.array([initial[control][s] for s in seeds]),
            ),
            "first_epoch": (a.iloc[0].to_numpy(), b.iloc[0].to_numpy()),
        }
        for when, (treated_error, control_error) in starts.items():
            mean, low, high = mean_ci((treated_error - control_error) / control_error)
            row.update(
                {
                    f"{when}_treated": float(np.mean(treated_error)),
                    f"{when}_control": float(np.mean(control_error)),
                    f"{when}_relative_difference": mean,
                    f"{when}_relative_ci_low": low,
                    f"{when}_relative_ci_high": high,
                }
            )
        not_below = shared[(a.loc[shared].mean(axis=1) >= b.loc[shared].mean(axis=1)).to_numpy()]
        row["curves_meet_epoch"] = int(not_below[0]) if len(not_below) else None
        row["epochs_compared"] = int(len(shared))
        rows.append(row)
    return pd.DataFrame(rows)


def signed_text(value: float, metric: str) -> str:
    """A difference in the tables' units: points for accuracy."""
    return f"{value * 100:+.1f}" if metric == "shape_accuracy" else f"{value:+.3g}"


def interval_text(low: float, high: float, metric: str) -> str:
    """'(low … high)' in the tables' units (points for accuracy); '–' without an interval."""
    if pd.isna(low):
        return "–"
    return f"({signed_text(low, metric)} … {signed_text(high, metric)})"


def claims_markdown(table: pd.DataFrame, rules: ClaimRules) -> str:
    if table.empty:
        return "No transfer run with its from-scratch partner in this experiment: no claim to decide.\n"
    extra = [c for c in table.columns if c == "train_sequences"]
    head = "| " + "".join(f"{c} | " for c in extra)
    rows = [
        head + "claim | verdict | treated − control (95 % CI) | family-adjusted CI | bootstrap 95 % CI "
        "(seeds and test sequences) | verdict with test sampling | d_z | p (Holm) | TOST p (Holm), margin "
        "| paper's effect | excluded | both arms beat the constant | seeds × n |",
        "| --- " * (14 + len(extra)) + "|",
    ]
    for r in table.itertuples():
        lead = "| " + "".join(f"{getattr(r, c)} | " for c in extra)
        unit = " pts" if r.metric == "shape_accuracy" else ""
        scale = 100 if r.metric == "shape_accuracy" else 1
        cell = f"{signed_text(r.mean, r.metric)}{unit} {interval_text(r.ci_low, r.ci_high, r.metric)}"
        adjusted = interval_text(r.adj_ci_low, r.adj_ci_high, r.metric)
        boot = interval_text(r.boot_ci_low, r.boot_ci_high, r.metric)
        paper = "–" if r.paper_effect is None or pd.isna(r.paper_effect) else f"{r.paper_effect * scale:+.3g}{unit}"
        flags = [
            "–" if v is None or pd.isna(v) else ("yes" if v else "no")
            for v in (r.paper_effect_excluded, r.arms_beat_constant)
        ]
        tested = "–" if np.isnan(r.p) else f"{r.p:.3g} ({r.p_holm:.3g})"
        tost = "–" if np.isnan(r.p_tost) else f"{r.p_tost:.3g} ({r.p_tost_holm:.3g}), ±{r.margin * scale:.3g}{unit}"
        size = "–" if np.isnan(r.effect_size_dz) else f"{r.effect_size_dz:.2f}"
        n = "" if pd.isna(r.n_per_seed) else f" × {int(r.n_per_seed)}"
        rows.append(
            f"{lead}{r.claim} | **{r.verdict}** | {cell} | {adjusted} | {boot} | {r.verdict_with_test_sampling} "
            f"| {size} | {tested} | {tost} | {paper} | {flags[0]} | {flags[1]} | {r.seeds}{n} |"
        )
    families = ", ".join(f"{t} − {c}" for t, c in rules.comparisons)
    note = (
        f"\nFamilies (Holm and the adjusted intervals, level {rules.alpha:g} each): one per comparison "
        f"({families}){' and size' if extra else ''}; the family-adjusted interval is Bonferroni's, "
        f"simultaneous over the family's claims. Bootstrap: {rules.bootstrap_resamples} resamples, seed "
        f"{rules.bootstrap_seed}.\n"
    )
    return "\n".join(rows) + "\n" + note
