"""benchmarks/phase1_levers.py: each lever is timed from the same start, with its FLOP rate and
whether it changes the numbers."""

import json

from helpers.benchmarks import load_benchmark

levers = load_benchmark("phase1_levers")


def test_a_lever_is_compared_with_the_step_as_trained(tmp_path):
    out = tmp_path / "levers.json"
    levers.main(["--steps", "1", "--batch", "2", "--variants", "as_trained", "channels_last", "--out", str(out)])
    result = json.loads(out.read_text())["numbers"]
    base, other = result["variants"]
    assert base["name"] == "as_trained" and base["speedup"] == 1.0 and base["max_weight_difference"] == 0.0
    assert other["name"] == "channels_last" and 0 <= other["max_weight_difference"] < 1  # the same start
    assert 0.4 < result["step_gflop"] < 0.6  # about 250 MFLOP per image, forward and backward
    assert 0 < base["fraction_of_ceiling"] < 1.5
