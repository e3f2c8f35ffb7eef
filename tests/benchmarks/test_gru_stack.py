"""benchmarks/gru_stack.py: the GRU reference's batched forms are the same model as the stack it trains as."""

import json

import torch

from helpers.benchmarks import load_benchmark

gru_stack = load_benchmark("gru_stack")


def test_each_form_of_the_stacked_gru_is_timed_and_computes_the_same_model(tmp_path):
    out = tmp_path / "gru_stack.json"
    args = ["--stack", "2", "--windows", "8", "--steps", "20", "--batch-size", "4", "--epochs", "1"]
    gru_stack.main([*args, "--out", str(out)])
    record = json.loads(out.read_text())["numbers"]
    variants = {v["name"]: v for v in record["variants"]}
    assert set(variants) == {"as_trained", "batched", "batched_chunked_encoder"}
    for variant in variants.values():
        assert variant["train_s_per_epoch_per_model"] > 0 and variant["evaluation_s_per_model"] > 0
        assert variant["max_hidden_difference"] < 1e-5, variant["name"]  # torch.nn.GRU's equations
    assert record["vmap"] == "runs" or record["vmap"].startswith("unsupported: ")
    assert torch.are_deterministic_algorithms_enabled()  # timed as the jobs train


def test_the_batched_gradients_are_those_of_the_stack_as_trained():
    variants, _ = gru_stack.make_variants(gru_stack.gru_settings(), 2)
    x = torch.rand(2, 3, 20, gru_stack.CHANNELS)
    grads = {}
    for name, stack in variants.items():
        stack.zero_grad()
        out = stack(x)
        sum(out[key].square().sum() for key in ("hidden", "prediction", "shape_logits")).backward()
        grads[name] = torch.cat([p.grad.flatten() for _, p in sorted(stack.named_parameters())])
    for name in ("batched", "batched_chunked_encoder"):
        torch.testing.assert_close(grads[name], grads["as_trained"], rtol=1e-4, atol=1e-6)
