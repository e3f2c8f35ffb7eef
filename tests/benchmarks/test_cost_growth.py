"""benchmarks/cost_growth.py: each point's settings make a configuration the workflow accepts."""

import importlib.util
from pathlib import Path

from conftest import merged

from xmodal.config import robustness_configs

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "cost_growth.py"
spec = importlib.util.spec_from_file_location("cost_growth", SCRIPT)
cost_growth = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cost_growth)


def test_a_points_settings_pass_the_checks_the_snakefile_makes(config):
    point = merged(config, cost_growth.point_overrides(16, 100))
    assert point["learning"]["seeds"] == [0] and point["dataset"] == "cost-n16"
    robustness_configs(point)  # raised before robustness was set: the benchmark's workflow refused to start
