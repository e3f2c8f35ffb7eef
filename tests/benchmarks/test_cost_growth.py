"""benchmarks/cost_growth.py: each point's settings make a configuration the workflow accepts."""

from conftest import merged

from helpers.benchmarks import load_benchmark
from xmodal.config import robustness_configs

cost_growth = load_benchmark("cost_growth")


def test_a_points_settings_pass_the_checks_the_snakefile_makes(config):
    point = merged(config, cost_growth.point_overrides(16, 100))
    assert point["learning"]["seeds"] == [0] and point["dataset"] == "cost-n16"
    robustness_configs(point)  # raised before robustness was set: the benchmark's workflow refused to start
