"""The GRU reference's K seeds as one computation: the stack it trains as, against its layers written
as batched matmuls over the models (the LSTM's layout), per model and epoch.

    python benchmarks/gru_stack.py [--stack 10] [--windows 1152] [--epochs 3] [--out benchmarks/new/gru_stack.json]

Variants, each on the same K models (the sizes of config/config.yaml, learning.references.gru):
  as_trained              `FunctionalStack`: torch's fused GRU, the models one after the other
  batched                 every layer one batched matmul over the K models, the recurrence written
                          out per patch step (autograd)
  batched_chunked_encoder as batched, with the 128-unit step encoder in cache-sized row chunks and its
                          hidden layer recomputed in the backward pass (the LSTM's EncoderGates scheme)
  vmap                    torch.func.vmap over the model: recorded as unsupported where torch has no
                          batching rule for its GRU
Training: each model draws its own shuffled batches, the class loss, Adam; the variants take turns,
one epoch each per round, so that a slower spell of a shared machine falls on all alike; the first
round warms up. Evaluation: the windows in chunks of 128 without gradients, as the jobs evaluate.
Also the largest difference of the latent-sized layer (what the head reads) from as_trained's on the
same weights, before training: each variant is the same model.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import torch
import yaml
from record import this_command, write_record
from torch.func import functional_call, stack_module_state, vmap

from xmodal.learn.loop import configure_torch
from xmodal.learn.models.haptic import EncoderGates, _linear
from xmodal.learn.models.outputs import readout, recognition_loss
from xmodal.learn.models.reference import FunctionalStack, GRUReference, window_summary

REPO = Path(__file__).resolve().parents[1]
SHAPES = [0.2, 0.35, 0.5, 0.65, 0.8]
CHANNELS, LATENT, EVAL_CHUNK = 30, 15, 128


def chunked_encoder(x, w1, b1, w2, b2):
    """The LSTM's `EncoderGates` (row chunks, hidden layer recomputed in backward) with an identity
    input projection: the step encoder's latent itself, exactly."""
    k, latent = w2.shape[0], w2.shape[1]
    identity = torch.eye(latent, dtype=x.dtype).expand(k, -1, -1)
    return EncoderGates.apply(x, w1, b1, w2, b2, identity, x.new_zeros(k, latent))


def plain_encoder(x, w1, b1, w2, b2):
    return torch.sigmoid(_linear(_linear(x, w1, b1).relu(), w2, b2))


def batched_forward(p: dict, x: torch.Tensor, patch: int, encoder) -> dict:
    """K GRU references (parameters and buffers with a leading model axis) on x (K, N, T, C)."""
    k, n, steps, channels = x.shape
    scaled = (x - p["input_mean"][:, None, None]) / p["input_std"][:, None, None]
    patches = steps // patch
    rows = scaled[:, :, steps % patch :].reshape(k, n * patches * patch, channels)  # (n, s, q) order
    w = [p[f"encoder.{i}.{kind}"] for i in (0, 2) for kind in ("weight", "bias")]
    latent = encoder(rows, *w).view(k, n, patches, -1).transpose(1, 2).reshape(k, patches * n, -1)
    gates_x = _linear(latent, p["gru.weight_ih_l0"], p["gru.bias_ih_l0"]).view(k, patches, n, -1)
    w_hh, b_hh = p["gru.weight_hh_l0"].transpose(1, 2), p["gru.bias_hh_l0"].unsqueeze(1)
    h = x.new_zeros(k, n, w_hh.shape[1])
    for s in range(patches):  # torch.nn.GRU's equations
        x_r, x_z, x_n = gates_x[:, s].chunk(3, -1)
        h_r, h_z, h_n = torch.baddbmm(b_hh, h, w_hh).chunk(3, -1)
        reset, update = torch.sigmoid(x_r + h_r), torch.sigmoid(x_z + h_z)
        candidate = torch.tanh(x_n + reset * h_n)
        h = candidate + update * (h - candidate)
    read = torch.cat([h, window_summary(scaled.reshape(k * n, steps, channels)).view(k, n, -1)], -1)
    hidden = torch.sigmoid(_linear(read, p["project.weight"], p["project.bias"]))
    return {"hidden": hidden, **readout(_linear(hidden, p["head.weight"], p["head.bias"]), p["shape_values"][:, None])}


class Batched(torch.nn.Module):
    def __init__(self, states: list[dict], param_names: list[str], patch: int, encoder):
        super().__init__()
        self.patch, self.encoder, self.names = patch, encoder, param_names
        stacked = {name: torch.stack([s[name] for s in states]) for name in states[0]}
        self.params = torch.nn.ParameterDict({n.replace(".", "_"): torch.nn.Parameter(stacked[n]) for n in param_names})
        self.fixed = {n: v for n, v in stacked.items() if n not in param_names}

    def forward(self, x):
        p = {**self.fixed, **{name: self.params[name.replace(".", "_")] for name in self.names}}
        return batched_forward(p, x, self.patch, self.encoder)


def gru_settings() -> dict:
    config = yaml.safe_load((REPO / "config/config.yaml").read_text())
    return config["learning"]["references"]["gru"]


def make_variants(gru: dict, k: int) -> tuple[dict, str]:
    """name -> a callable stack of the same K models; and whether vmap runs the model ("runs") or why not."""

    def template() -> GRUReference:
        return GRUReference(
            CHANNELS, gru["units"], LATENT, SHAPES, gru["patch_steps"], gru["step_encoder"], gru["summary_readout"]
        )

    torch.manual_seed(0)
    states = [template().state_dict() for _ in range(k)]
    names = [name for name, _ in template().named_parameters()]
    variants = {"as_trained": FunctionalStack(template(), states)}
    for name, encoder in (("batched", plain_encoder), ("batched_chunked_encoder", chunked_encoder)):
        variants[name] = Batched(states, names, gru["patch_steps"], encoder)
    params, buffers = stack_module_state([template() for _ in range(k)])
    shapes = template().to("meta")
    try:
        vmap(lambda p, b, x: functional_call(shapes, (p, b), (x,))["prediction"])(
            params, buffers, torch.zeros(k, 2, 2 * gru["patch_steps"], CHANNELS)
        )
        vmapped = "runs"  # not expected with torch 2.13: then it would need timing as well
    except RuntimeError as error:
        vmapped = f"unsupported: {str(error).splitlines()[0]}"
    return variants, vmapped


def train_epoch(stack, optimizer, x, y, classes, batch_size: int, k: int) -> float:
    order = torch.stack([torch.randperm(len(x)) for _ in range(k)])
    start = time.perf_counter()
    for batch in order.split(batch_size, dim=1):
        loss = recognition_loss(stack(x[batch]), y[batch], classes[batch]).sum()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    return time.perf_counter() - start


def evaluate(stack, x, k: int) -> tuple[float, torch.Tensor]:
    start = time.perf_counter()
    with torch.no_grad():
        parts = [stack(x[i : i + EVAL_CHUNK].expand(k, -1, -1, -1))["hidden"] for i in range(0, len(x), EVAL_CHUNK)]
    return time.perf_counter() - start, torch.cat(parts, dim=1)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stack", type=int, default=10)
    parser.add_argument("--windows", type=int, default=1152)
    parser.add_argument("--steps", type=int, default=250)
    parser.add_argument("--batch-size", type=int, default=64)
    parser.add_argument("--epochs", type=int, default=3, help="timed rounds after the warm-up round")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/new/gru_stack.json")
    args = parser.parse_args(argv)
    configure_torch(0, threads=1)  # deterministic mode, one thread: as the jobs train
    gru, k = gru_settings(), args.stack
    variants, vmapped = make_variants(gru, k)
    x = torch.rand(args.windows, args.steps, CHANNELS) * 0.6 + 0.2
    y = torch.rand(args.windows, 5) * 0.6 + 0.2
    classes = torch.randint(len(SHAPES), (args.windows,))
    _, reference = evaluate(variants["as_trained"], x, k)  # the same weights: before any training step
    difference = {name: float((evaluate(s, x, k)[1] - reference).abs().max()) for name, s in variants.items()}
    optimizers = {name: torch.optim.Adam(s.parameters(), lr=1e-3, fused=True) for name, s in variants.items()}
    train = {name: [] for name in variants}
    evaluation = {name: [] for name in variants}
    for round_ in range(1 + args.epochs):
        for name, stack in variants.items():
            stack.train()
            seconds = train_epoch(stack, optimizers[name], x, y, classes, args.batch_size, k)
            stack.eval()
            eval_seconds, _ = evaluate(stack, x, k)
            if round_:
                train[name].append(seconds)
                evaluation[name].append(eval_seconds)
            print(f"round {round_} {name:24s} train {seconds:.2f} s, evaluation {eval_seconds:.2f} s", flush=True)
    per_model = {name: statistics.median(train[name]) / k for name in variants}
    result = {
        "threads": 1,
        "stack": k,
        "windows": args.windows,
        "steps": args.steps,
        "batch_size": args.batch_size,
        "epochs": args.epochs,
        "gru": gru,
        "variants": [
            {
                "name": name,
                "train_s_per_epoch_per_model": round(per_model[name], 4),
                "evaluation_s_per_model": round(statistics.median(evaluation[name]) / k, 4),
                "train_speedup": round(per_model["as_trained"] / per_model[name], 3),
                "max_hidden_difference": difference[name],
            }
            for name in variants
        ],
        "vmap": vmapped,
    }
    about = (
        f"The GRU reference's {k} seeds as one computation, per model: a training epoch and an evaluation pass over"
        f" {args.windows:,} windows x {args.steps} steps (batch {args.batch_size}, one thread, deterministic mode,"
        " the variants taking turns) of the stack it trains as (torch's fused GRU, the models one after the other)"
        " against its layers as batched matmuls over the models, with and without the LSTM's chunked step encoder;"
        " and whether torch.func.vmap runs it."
    )
    record = write_record(args.out, "gru_stack", result, about=about, command=this_command("gru_stack", argv))
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
