"""The claims table decides from paired per-seed differences: hand-made wins, losses and overlaps."""

import numpy as np
import pandas as pd
import pytest

from xmodal.evaluate.claims import claims_markdown, claims_table, paired_test
from xmodal.evaluate.models import MODEL_NAMES


def per_seed(control: dict, shift: dict, seeds=10, noise=0.5) -> pd.DataFrame:
    """Per-seed metrics of head and none on the test sequences; head = none + shift + noise."""
    rng = np.random.default_rng(0)
    rows = []
    for seed in range(seeds):
        base = {metric: value + rng.normal(0, noise * abs(value) / 10) for metric, value in control.items()}
        rows.append({"model": MODEL_NAMES["none"], "seed": seed, **base})
        treated = {m: v + shift.get(m, 0.0) + rng.normal(0, noise * abs(shift.get(m, 1.0))) for m, v in base.items()}
        rows.append({"model": MODEL_NAMES["head"], "seed": seed, **treated})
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
    table = claims_table(per_seed(CONTROL, shift, noise=0.2))
    assert set(verdicts(table).values()) == {"supported"}
    assert (table["p_holm"] >= table["p"]).all() and (table["p_holm"] < 0.05).all()
    row = table.set_index("metric").loc["shape_accuracy"]
    assert row["ci_low"] > 0 and row["effect_size_dz"] > 2


def test_a_clear_loss_is_not_supported():
    shift = {
        "position_error_mm": 3.0,
        "orientation_error_deg": 8.0,
        "shape_accuracy": -0.2,
        "first_epoch_test_error": 0.05,
    }
    table = claims_table(per_seed(CONTROL, shift, noise=0.2))
    assert set(verdicts(table).values()) == {"not supported"}


def test_an_effect_inside_the_noise_is_inconclusive():
    shift = {
        "position_error_mm": 0.0,
        "orientation_error_deg": 0.0,
        "shape_accuracy": 0.0,
        "first_epoch_test_error": 0.0,
    }
    frame = per_seed(CONTROL, shift, noise=0.2)
    rng = np.random.default_rng(1)
    head = frame["model"] == MODEL_NAMES["head"]
    frame.loc[head, "shape_accuracy"] += rng.normal(0, 0.1, head.sum())  # differences of both signs
    table = claims_table(frame)
    row = table.set_index("metric").loc["shape_accuracy"]
    assert row["verdict"] == "inconclusive" and row["ci_low"] < 0 < row["ci_high"]
    # the paper's +23.7 points lies far outside an interval around zero
    assert not row["paper_effect_in_ci"]


def test_holm_correction_can_turn_a_marginal_win_inconclusive():
    """One p just under 5 % among four rows is not enough once corrected for the four comparisons."""
    d = np.array([1.0, 0.2, 0.9, -0.1, 0.8, 0.5, -0.3, 0.7, 0.1, 0.6]) - 0.05
    p = paired_test(d)["p"]
    assert 0.01 < p < 0.05
    frame = per_seed(CONTROL, {}, noise=0.2)  # the other three claims: no effect, but tested
    head = frame["model"] == MODEL_NAMES["head"]
    frame.loc[head, "shape_accuracy"] = frame.loc[~head, "shape_accuracy"].to_numpy() + d / 10
    table = claims_table(frame).set_index("metric")
    assert table.loc["shape_accuracy", "p"] == pytest.approx(p)
    assert table["p"].notna().all() and table.loc["shape_accuracy", "verdict"] == "inconclusive"


def test_the_same_difference_on_every_seed_gives_no_verdict():
    """Two seeds that agree exactly say nothing about the spread: no test, inconclusive."""
    frame = per_seed(CONTROL, {"position_error_mm": -3.0}, seeds=2, noise=0.0)
    row = claims_table(frame).set_index("metric").loc["position_error_mm"]
    assert row["mean"] == pytest.approx(-3.0) and np.isnan(row["p"]) and row["verdict"] == "inconclusive"


def test_only_pairs_present_are_decided_and_the_table_renders():
    frame = per_seed(CONTROL, {"position_error_mm": -3.0}, noise=0.2)
    frame = frame.drop(columns="first_epoch_test_error")  # runs without histories: no "starts lower" row
    table = claims_table(frame)
    assert set(table["treated"]) == {"head"} and "first_epoch_test_error" not in set(table["metric"])
    text = claims_markdown(table)
    assert "head lowers position error | **supported**" in text
    assert claims_markdown(claims_table(frame[frame["model"] == MODEL_NAMES["none"]])).startswith("No transfer run")


def test_the_data_efficiency_axis_decides_each_size_with_one_correction(tmp_path):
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
    claims = collect_data_efficiency(paths, [2, 8], tmp_path / "out")
    at = claims.set_index(["treated", "train_sequences", "metric"])["verdict"]
    for treated in ("head", "gru_head"):
        assert at[(treated, 2, "position_error_mm")] == "supported"
        assert at[(treated, 8, "position_error_mm")] == "inconclusive"
    tested = claims.dropna(subset=["p"])
    assert len(claims) == 16 and len(tested) >= 10 and (tested["p_holm"] >= tested["p"]).all()
    assert (tmp_path / "out/data_efficiency.png").stat().st_size > 0
    by_size = pd.read_csv(tmp_path / "out/by_size.csv")
    assert set(by_size["train_sequences"]) == {2, 8} and len(set(by_size["model"])) == 4
    assert "| 2 | head lowers position error | **supported**" in (tmp_path / "out/claims.md").read_text()
    differences = pd.read_csv(tmp_path / "out/differences.csv")
    # only the pairs that exist, not every treated x control combination
    assert set(differences["difference"]) == {"head - none", "gru_head - gru_none"} and len(differences) == 4
