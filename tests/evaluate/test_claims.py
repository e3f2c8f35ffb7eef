"""The claims table decides from paired per-seed differences under declared rules: hand-made wins,
losses, overlaps, equivalences and excluded paper effects; families that do not depend on other runs;
a bootstrap whose spread is known."""

import numpy as np
import pandas as pd
import pytest

from xmodal.evaluate.claims import (
    ClaimRules,
    claims_markdown,
    claims_table,
    paired_bootstrap,
    paired_test,
    training_start,
)
from xmodal.evaluate.models import CONSTANT, MODEL_NAMES

RULES = ClaimRules(bootstrap_resamples=500)


def per_seed(control: dict, shift: dict, seeds=10, noise=0.5, pair=("head", "none"), rng_seed=0) -> pd.DataFrame:
    """Per-seed metrics of a pair on the test sequences; treated = control + shift + noise."""
    rng = np.random.default_rng(rng_seed)
    rows = []
    for seed in range(seeds):
        base = {metric: value + rng.normal(0, noise * abs(value) / 10) for metric, value in control.items()}
        rows.append({"model": MODEL_NAMES[pair[1]], "seed": seed, **base})
        treated = {m: v + shift.get(m, 0.0) + rng.normal(0, noise * abs(shift.get(m, 1.0))) for m, v in base.items()}
        rows.append({"model": MODEL_NAMES[pair[0]], "seed": seed, **treated})
    frame = pd.DataFrame(rows)
    frame["split"], frame["unit"] = "test", "sequence"
    return frame


CONTROL = {
    "position_error_mm": 12.0,
    "orientation_error_deg": 35.0,
    "shape_accuracy": 0.33,
    "first_epoch_test_error": 0.2,
}


def verdicts(table):
    return dict(zip(table["metric"], table["verdict"]))


def test_a_clear_win_is_supported():
    shift = {
        "position_error_mm": -3.0,
        "orientation_error_deg": -8.0,
        "shape_accuracy": 0.2,
        "first_epoch_test_error": -0.05,
    }
    table = claims_table(per_seed(CONTROL, shift, noise=0.2), RULES)
    assert set(verdicts(table).values()) == {"supported"}
    assert (table["p_holm"] >= table["p"]).all() and (table["p_holm"] < 0.05).all()
    row = table.set_index("metric").loc["shape_accuracy"]
    assert row["ci_low"] > 0 and row["effect_size_dz"] > 2
    # the family-adjusted interval is wider than the unadjusted one and holds it
    assert (table["adj_ci_low"] <= table["ci_low"]).all() and (table["adj_ci_high"] >= table["ci_high"]).all()
    assert (table["family_size"] == 4).all()


def test_a_clear_loss_is_not_supported():
    shift = {
        "position_error_mm": 3.0,
        "orientation_error_deg": 8.0,
        "shape_accuracy": -0.2,
        "first_epoch_test_error": 0.05,
    }
    table = claims_table(per_seed(CONTROL, shift, noise=0.2), RULES)
    assert set(verdicts(table).values()) == {"not supported"}


def _no_effect(noise_of_difference: float, seeds=10) -> pd.DataFrame:
    """head = none + zero-mean noise of the given spread on position: differences of both signs."""
    frame = per_seed(CONTROL, {}, noise=0.0, seeds=seeds)
    head = frame["model"] == MODEL_NAMES["head"]
    d = np.random.default_rng(1).normal(0, noise_of_difference, head.sum())
    frame.loc[head, "position_error_mm"] += d - d.mean() + 0.05  # a mean of +0.05 mm, no real effect
    return frame


def test_an_overlap_with_wide_noise_is_inconclusive():
    """Seeds that disagree by ±30 mm neither show an effect, nor exclude one of the paper's size."""
    row = claims_table(_no_effect(30.0), RULES).set_index("metric").loc["position_error_mm"]
    assert row["ci_low"] < 0 < row["ci_high"] and row["adj_ci_low"] < -18.3
    assert row["verdict"] == "inconclusive" and not row["paper_effect_excluded"]


def test_a_tight_null_is_equivalent_within_the_margin():
    """Differences within ±0.3 mm of zero on every seed: inside the declared ±2 mm."""
    row = claims_table(_no_effect(0.3), RULES).set_index("metric").loc["position_error_mm"]
    assert row["p_tost_holm"] < 0.05 and row["verdict"] == "equivalent"
    assert row["paper_effect_excluded"]  # -18.3 mm lies far outside the interval too


def test_the_paper_effect_excluded_where_equivalence_cannot_be_shown():
    """±8 mm of seed noise: too wide for the ±2 mm margin, narrow enough to exclude the paper's -18.3 mm."""
    row = claims_table(_no_effect(8.0), RULES).set_index("metric").loc["position_error_mm"]
    assert row["p_tost_holm"] >= 0.05 and row["adj_ci_low"] > -18.3
    assert row["verdict"] == "paper's effect excluded"
    # without a margin there is no equivalence test; the verdict is the same here
    no_margin = ClaimRules(bootstrap_resamples=200, margins={**RULES.margins, "position_error_mm": None})
    row = claims_table(_no_effect(0.3), no_margin).set_index("metric").loc["position_error_mm"]
    assert np.isnan(row["p_tost"]) and row["verdict"] == "paper's effect excluded"


def test_the_paper_effect_is_only_set_beside_head_against_none():
    frame = per_seed(CONTROL, {}, noise=0.2, pair=("gru_head", "gru_none"))
    table = claims_table(frame, RULES)
    assert table["paper_effect"].isna().all() and table["paper_effect_excluded"].isna().all()
    assert "paper's effect excluded" not in set(table["verdict"])


def test_holm_corrects_within_the_family_only():
    """One p just under 5 % among the four claims of its pair is not enough once corrected for the four;
    adding another pair's runs (their own family) changes nothing about it."""
    d = np.array([1.0, 0.2, 0.9, -0.1, 0.8, 0.5, -0.3, 0.7, 0.1, 0.6]) - 0.05
    p = paired_test(d)["p"]
    assert 0.01 < p < 0.05
    frame = per_seed(CONTROL, {}, noise=0.2)  # the other three claims: no effect, but tested
    head = frame["model"] == MODEL_NAMES["head"]
    frame.loc[head, "shape_accuracy"] = frame.loc[~head, "shape_accuracy"].to_numpy() + d / 10
    alone = claims_table(frame, RULES)
    row = alone.set_index("metric").loc["shape_accuracy"]
    assert row["p"] == pytest.approx(p) and row["p_holm"] >= 0.05
    # not a win; but +4 points with this spread does exclude the paper's +23.7 points
    assert row["verdict"] == "paper's effect excluded"
    strong = {"position_error_mm": -3.0, "orientation_error_deg": -8.0, "shape_accuracy": 0.2}
    others = per_seed(CONTROL, strong, noise=0.2, pair=("gru_head", "gru_none"), rng_seed=5)
    both = claims_table(pd.concat([frame, others]), RULES)
    same = both[both["treated"] == "head"].reset_index(drop=True)
    columns = ["claim", "verdict", "p_holm", "adj_ci_low", "adj_ci_high", "verdict_with_test_sampling"]
    pd.testing.assert_frame_equal(same[columns], alone[columns])
    assert set(both.loc[both["treated"] == "gru_head", "verdict"]) == {"supported"}


def test_the_same_difference_on_every_seed_gives_no_verdict():
    """Two seeds that agree exactly say nothing about the spread: no test, inconclusive."""
    frame = per_seed(CONTROL, {"position_error_mm": -3.0}, seeds=2, noise=0.0)
    row = claims_table(frame, RULES).set_index("metric").loc["position_error_mm"]
    assert row["mean"] == pytest.approx(-3.0) and np.isnan(row["p"]) and row["verdict"] == "inconclusive"


def test_the_bootstrap_recovers_a_known_spread():
    """Per-answer differences: a seed effect of sd 1 and an answer effect of sd 2 over 10 seeds and 200
    answers in 4 objects: the mean's standard error is sqrt(1/10 + 4/200) = 0.346, so the 95 % interval is
    about ± 0.68 wide around the mean; seeds alone (answers fixed) would give about ± 0.62."""
    rng = np.random.default_rng(3)
    n_seeds, n_answers = 10, 200
    seed_effect = rng.normal(0, 1, (n_seeds, 1))
    answer_effect = rng.normal(0, 2, (1, n_answers))
    d = 0.5 + seed_effect + answer_effect
    strata = np.repeat(np.arange(4), n_answers // 4)
    widths = []
    for seed in range(5):
        low, high = paired_bootstrap(d, strata, {"ci": 0.95}, 4000, seed)["ci"]
        assert low < d.mean() < high
        widths.append((high - low) / 2)
    expected = 1.96 * np.sqrt(seed_effect.var(ddof=0) / n_seeds + answer_effect.var(ddof=0) / n_answers)
    assert np.mean(widths) == pytest.approx(expected, rel=0.12)
    # the same seed gives the same interval
    assert paired_bootstrap(d, strata, {"ci": 0.95}, 500, 7) == paired_bootstrap(d, strata, {"ci": 0.95}, 500, 7)
    # unscored answers (a sphere's orientation) are left out, not counted as zero
    with_nan = np.column_stack([d, np.full((n_seeds, 5), np.nan)])
    strata_nan = np.concatenate([strata, np.full(5, 9)])
    assert paired_bootstrap(with_nan, strata_nan, {"ci": 0.95}, 500, 7) == paired_bootstrap(
        d, strata, {"ci": 0.95}, 500, 7
    )


def _answers(frame: pd.DataFrame, answer_noise: float) -> pd.DataFrame:
    """Per-answer errors whose per-seed means are the frame's: 3 objects × 4 sequences."""
    rng = np.random.default_rng(4)
    rows = []
    for r in frame.itertuples():
        noise = rng.normal(0, answer_noise, 12)
        for k in range(12):
            rows.append(
                {
                    "model": r.model,
                    "seed": r.seed,
                    "split": "test",
                    "unit": "sequence",
                    "object": f"o{k // 4}",
                    "recording": f"o{k // 4}-{k % 4}",
                    "position_error_mm": r.position_error_mm + noise[k] - noise.mean(),
                    "orientation_error_deg": r.orientation_error_deg,
                    "shape_correct": float(k < round(12 * r.shape_accuracy)),
                }
            )
    return pd.DataFrame(rows)


def test_test_sampling_widens_the_interval_and_can_undo_a_verdict():
    """A 1 mm win, tight over seeds, on answers that scatter by ±30 mm: the seeds alone support it, the
    bootstrap over test sequences does not."""
    frame = per_seed(CONTROL, {"position_error_mm": -1.0}, noise=0.1, pair=("gru_head", "gru_none"))
    table = claims_table(frame, RULES, _answers(frame, 30.0)).set_index("metric")
    row = table.loc["position_error_mm"]
    assert row["verdict"] == "supported"
    assert row["boot_ci_high"] - row["boot_ci_low"] > 2 * (row["ci_high"] - row["ci_low"])
    assert row["verdict_with_test_sampling"] == "inconclusive"
    # the per-seed claim (first epoch) has no answers: its bootstrap resamples seeds only
    start = table.loc["first_epoch_test_error"]
    assert start["boot_ci_low"] < start["mean"] < start["boot_ci_high"]


def test_each_claim_says_whether_both_arms_beat_the_constant_guess():
    frame = per_seed(CONTROL, {"position_error_mm": -3.0}, noise=0.2)
    constant = {"model": CONSTANT, "seed": 0, "split": "test", "unit": "sequence"}
    guess = {"position_error_mm": 11.0, "orientation_error_deg": 40.0, "shape_accuracy": 0.05}
    table = claims_table(pd.concat([frame, pd.DataFrame([{**constant, **guess}])]), RULES).set_index("metric")
    # position: the scratch run (12 mm) is worse than the constant's 11 mm; orientation and shape: both beat it
    assert not table.loc["position_error_mm", "arms_beat_constant"]
    assert table.loc["orientation_error_deg", "arms_beat_constant"]
    assert table.loc["shape_accuracy", "arms_beat_constant"]
    assert pd.isna(table.loc["first_epoch_test_error", "arms_beat_constant"])


def test_only_declared_pairs_present_are_decided_and_the_table_renders():
    frame = per_seed(CONTROL, {"position_error_mm": -3.0}, noise=0.2)
    frame = frame.drop(columns="first_epoch_test_error")  # runs without histories: no "starts lower" row
    table = claims_table(frame, RULES)
    assert set(table["treated"]) == {"head"} and "first_epoch_test_error" not in set(table["metric"])
    text = claims_markdown(table, RULES)
    assert "head lowers position error | **supported**" in text and "one per comparison" in text
    none_only = claims_table(frame[frame["model"] == MODEL_NAMES["none"]], RULES)
    assert claims_markdown(none_only, RULES).startswith("No transfer run")
    undeclared = ClaimRules(comparisons=(("gru_head", "gru_none"),))
    assert claims_table(frame, undeclared).empty


def test_rules_come_from_the_config_section_and_refuse_unknown_metrics():
    section = {
        "alpha": 0.01,
        "comparisons": [["head", "none"]],
        "equivalence_margins": {"position_error_mm": 1.0, "shape_accuracy": None},
        "bootstrap": {"resamples": 300, "seed": 2},
    }
    rules = ClaimRules.from_config(section)
    assert rules.alpha == 0.01 and rules.comparisons == (("head", "none"),) and rules.bootstrap_seed == 2
    assert rules.margins["position_error_mm"] == 1.0 and rules.margins["orientation_error_deg"] is None
    with pytest.raises(ValueError, match="position_err"):
        ClaimRules.from_config({**section, "equivalence_margins": {"position_err": 1.0}})


def test_the_data_efficiency_axis_decides_each_pair_at_each_size_as_its_own_family(tmp_path):
    from xmodal.evaluate.efficiency import collect_data_efficiency

    win = {
        "position_error_mm": -3.0,
        "orientation_error_deg": -8.0,
        "shape_accuracy": 0.2,
        "first_epoch_test_error": -0.05,
    }
    paths = []
    for size, shift in ((2, win), (8, {})):
        frame = per_seed(CONTROL, shift, noise=0.2 if shift else 0.0)
        if not shift:  # no effect at 8: differences of both signs
            head = frame["model"] == MODEL_NAMES["head"]
            frame.loc[head, "position_error_mm"] += np.random.default_rng(2).normal(0, 1, head.sum())
        gru = frame.replace(
            {"model": {MODEL_NAMES["head"]: MODEL_NAMES["gru_head"], MODEL_NAMES["none"]: MODEL_NAMES["gru_none"]}}
        )
        paths.append(tmp_path / f"per_seed_{size}.csv")
        pd.concat([frame, gru]).to_csv(paths[-1], index=False)
    claims = collect_data_efficiency(paths, [2, 8], tmp_path / "out", RULES)
    at = claims.set_index(["treated", "train_sequences", "metric"])["verdict"]
    for treated in ("head", "gru_head"):
        assert at[(treated, 2, "position_error_mm")] == "supported"
        assert at[(treated, 8, "position_error_mm")] != "supported"
    tested = claims.dropna(subset=["p"])
    assert len(claims) == 16 and len(tested) >= 10 and (tested["p_holm"] >= tested["p"]).all()
    assert (claims["family_size"] == 4).all()
    # one size decided alone gives the same verdicts as with the other size beside it
    alone = collect_data_efficiency(paths[:1], [2], tmp_path / "alone", RULES)
    pd.testing.assert_series_equal(
        alone.set_index(["treated", "metric"])["verdict"],
        claims[claims["train_sequences"] == 2].set_index(["treated", "metric"])["verdict"],
    )
    assert (tmp_path / "out/data_efficiency.png").stat().st_size > 0
    by_size = pd.read_csv(tmp_path / "out/by_size.csv")
    assert set(by_size["train_sequences"]) == {2, 8} and len(set(by_size["model"])) == 4
    assert "| 2 | head lowers position error | **supported**" in (tmp_path / "out/claims.md").read_text()
    differences = pd.read_csv(tmp_path / "out/differences.csv")
    # only the pairs that exist, not every treated x control combination
    assert set(differences["difference"]) == {"head - none", "gru_head - gru_none"} and len(differences) == 4


def test_the_start_is_measured_at_initialisation_after_one_epoch_and_where_the_curves_meet(tmp_path):
    """head starts 20 % lower than none at initialisation, 10 % after epoch 1, and the mean curves meet
    at epoch 3; a pair whose scratch run is missing is not measured."""
    runs = []
    for seed in range(3):
        for strategy, initial, curve in (
            ("head", 0.8, [0.45, 0.30, 0.21, 0.20]),
            ("none", 1.0, [0.50, 0.33, 0.20, 0.19]),
            ("gru_head", 0.5, [0.4, 0.3]),
        ):
            folder = tmp_path / f"{strategy}{seed}"
            folder.mkdir()
            noise = 1 + 0.01 * seed
            pd.DataFrame({"epoch": range(1, len(curve) + 1), "test_prediction": np.array(curve) * noise}).to_csv(
                folder / "history.csv", index=False
            )
            (folder / "metrics.json").write_text(f'{{"initial_test_prediction": {initial * noise}}}')
            runs.append(
                {
                    "strategy": strategy,
                    "seed": seed,
                    "history": folder / "history.csv",
                    "metrics": folder / "metrics.json",
                }
            )
    runs.append({"strategy": "trees", "seed": 0, "history": None, "metrics": tmp_path / "none"})
    table = training_start(runs, RULES)
    assert list(table["family"]) == ["head - none"]
    row = table.iloc[0]
    assert row["initial_relative_difference"] == pytest.approx(-0.2)
    assert row["first_epoch_relative_difference"] == pytest.approx(-0.1)
    assert row["curves_meet_epoch"] == 3 and row["epochs_compared"] == 4 and row["seeds"] == 3
