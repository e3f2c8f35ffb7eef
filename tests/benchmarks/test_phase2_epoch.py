"""benchmarks/phase2_epoch.py: the epoch timings it records, the NaN fill's among them, on a tiny case."""

import json

import torch

from helpers.benchmarks import load_benchmark

phase2_epoch = load_benchmark("phase2_epoch")


def test_the_epoch_record_holds_each_implementation_and_the_nan_fill(tmp_path):
    out = tmp_path / "epoch.json"
    args = ["--windows", "8", "--steps", "5", "--batch-size", "4", "--repeats", "1", "--stack", "2"]
    phase2_epoch.main([*args, "--out", str(out)])
    record = json.loads(out.read_text())
    assert record["benchmark"] == "phase2_epoch" and "--stack 2" in record["command"]
    record = record["numbers"]
    for key in ("reference_s_per_epoch", "xmodal_s_per_epoch", "stacked_s_per_epoch_per_model"):
        assert record[key] > 0, key
    assert (
        record["nan_fill_cost"]
        == record["stacked_nan_fill_s_per_epoch_per_model"] / record["stacked_s_per_epoch_per_model"]
    )
    assert torch.are_deterministic_algorithms_enabled()  # timed as the jobs train
    assert not torch.utils.deterministic.fill_uninitialized_memory  # and left as the jobs run
