"""The robustness target decides the claims with the dataset as the unit: an effect that every twin
shows holds over datasets; one that flips between twins does not, however tight each twin's seeds."""

import copy

import numpy as np
import pandas as pd
import pytest

from xmodal.config import robustness_configs
from xmodal.core.errors import InputError
from xmodal.evaluate.claims import ClaimRules
from xmodal.evaluate.models import CONSTANT, MODEL_NAMES
from xmodal.evaluate.robustness import dataset_means, decide_robustness, read_datasets, robustness_claims

RULES = ClaimRules(bootstrap_resamples=200)
SEEDS = [0, 1, 2, 3, 4]
PAIR = ["head", "none"]


def twin_table(position_shift: float, seeds=SEEDS, rng_seed=0, noise=0.1) -> pd.DataFrame:
    """One dataset's per_seed rows: head and none on the test sequences, and the constant guess."""
    rng = np.random.default_rng(rng_seed)
    rows = []
    for seed in seeds:
        base = 12.0 + rng.normal(0, 0.5)
        for model, value in (("none", base), ("head", base + position_shift + rng.normal(0, noise))):
            rows.append(
                {
                    "model": MODEL_NAMES[model],
                    "seed": seed,
                    "position_error_mm": value,
                    "shape_accuracy": 0.35 + rng.normal(0, 0.01),
                    "collapsed": False,
                }
            )
    rows.append({"model": CONSTANT, "seed": 0, "position_error_mm": 40.0, "shape_accuracy": 0.22, "collapsed": None})
    frame = pd.DataFrame(rows)
    frame["split"], frame["unit"] = "test", "sequence"
    return frame


def write(tmp_path, tables: dict) -> dict:
    files = {}
    for name, table in tables.items():
        files[name] = tmp_path / f"{name}.csv"
        table.to_csv(files[name], index=False)
    return files


def position_claim(table):
    return table.set_index("claim").loc["head lowers position error"]


def test_an_effect_every_twin_shows_holds_over_datasets(tmp_path):
    files = write(tmp_path, {f"twin{k}": twin_table(-3.0 + 0.2 * k, rng_seed=k) for k in range(3)})
    outs = [tmp_path / name for name in ("c.csv", "c.md", "d.csv", "models.csv")]
    pooled = decide_robustness(files, SEEDS, PAIR, RULES, *outs)
    row = position_claim(pooled)
    assert row["verdict"] == "supported" and row["seeds"] == 3  # three datasets, not 15 seeds
    assert row["mean"] == pytest.approx(-2.8, abs=0.1)
    per_dataset = pd.read_csv(tmp_path / "d.csv")
    assert set(per_dataset.loc[per_dataset["metric"] == "position_error_mm", "verdict"]) == {"supported"}
    spread = pd.read_csv(tmp_path / "models.csv").set_index(["model", "metric"])
    head = spread.loc[(MODEL_NAMES["head"], "position_error_mm")]
    # the datasets' means of head differ by their seeds' draws and the shifts -3.0, -2.8, -2.6
    assert 0 < head["sd_between_datasets"] < 1.5 and 0.2 < head["sd_between_seeds"] < 1.0
    assert {"mean_twin0", "mean_twin2", "sd_between_seeds"} <= set(spread.columns)
    text = (tmp_path / "c.md").read_text()
    assert "twin0" in text and "3 independently simulated twins" in text and "2 degrees of freedom" in text


def test_an_effect_that_flips_between_twins_is_not_supported_over_datasets(tmp_path):
    # each twin's seeds agree tightly, but the twins disagree: only the dataset as unit sees it
    tables = {"a": twin_table(-3.0, rng_seed=0), "b": twin_table(+2.5, rng_seed=1), "c": twin_table(-0.5, rng_seed=2)}
    pooled, per_dataset = robustness_claims(read_datasets(write(tmp_path, tables), SEEDS, PAIR), RULES)
    own = per_dataset[per_dataset["metric"] == "position_error_mm"].set_index("dataset")["verdict"]
    assert own["a"] == "supported" and own["b"] == "not supported"
    row = position_claim(pooled)
    assert row["verdict"] not in ("supported", "not supported", "equivalent")
    # the between-dataset spread dwarfs the seeds' standard error inside each twin
    assert row["sd_between"] > 5 * row["se_within"]


def test_dataset_means_pair_the_arms_dataset_by_dataset(tmp_path):
    table = read_datasets(write(tmp_path, {"a": twin_table(-1.0), "b": twin_table(-2.0, rng_seed=3)}), SEEDS, PAIR)
    means = dataset_means(table)
    head = means[means["model"] == MODEL_NAMES["head"]].set_index("seed")["position_error_mm"]
    none = means[means["model"] == MODEL_NAMES["none"]].set_index("seed")["position_error_mm"]
    assert list(head.index) == [0, 1]
    assert (head - none).to_numpy() == pytest.approx([-1.0, -2.0], abs=0.15)
    assert CONSTANT in set(means["model"]) and "collapsed" not in means


def test_only_the_robustness_seeds_count_and_a_missing_one_is_refused(tmp_path):
    files = write(tmp_path, {"ten": twin_table(-1.0, seeds=range(10)), "short": twin_table(-1.0, seeds=[0, 1, 2])})
    table = read_datasets({"ten": files["ten"]}, SEEDS, PAIR)
    assert set(table["seed"]) == set(SEEDS)
    with pytest.raises(InputError, match=r"short\.csv.*lacks the robustness seed\(s\) \[3, 4\]"):
        read_datasets(files, SEEDS, PAIR)
    with pytest.raises(InputError, match="GRU reference"):  # a run asked for but not in the table
        read_datasets({"ten": files["ten"]}, SEEDS, [*PAIR, "gru_none"])


def test_each_further_twin_is_the_same_set_up_with_its_own_simulation_seed(config):
    config = copy.deepcopy(config)  # config/config.yaml, with a reproduction of 10 seeds and three runs
    config["learning"].update(seeds=list(range(10)), strategies=["head", "none", "distill"])
    config["robustness"] = {"dataset_seeds": [1, 2], "seeds": [0, 1], "strategies": ["head", "none"]}
    twins = robustness_configs(config)
    assert list(twins) == ["twin_sim1", "twin_sim2"]
    one = twins["twin_sim1"]
    assert one["simulation"] == {**config["simulation"], "seed": 1} and one["robustness"] is None
    assert one["learning"]["seeds"] == [0, 1] and one["learning"]["strategies"] == ["head", "none"]
    assert one["experiments"] == {"reproduction": config["experiments"]["reproduction"]} and one["ablations"] == {}
    assert one["paper_dir"] == "results/twin_sim1/paper" and not one["include_ablations_in_paper"]
    assert config["simulation"]["seed"] == 0  # the default twin's configuration is left as it was
    assert robustness_configs({**config, "data": {"source": "path"}}) == {}
    with pytest.raises(InputError, match="robustness.dataset_seeds"):
        robustness_configs({**config, "robustness": {**config["robustness"], "dataset_seeds": [0, 1]}})
    with pytest.raises(InputError, match=r"robustness.strategies.*\['trees'\]"):
        robustness_configs({**config, "robustness": {**config["robustness"], "strategies": ["head", "trees"]}})
    with pytest.raises(InputError, match=r"robustness.seeds"):
        robustness_configs({**config, "robustness": {**config["robustness"], "seeds": [0, 12]}})
