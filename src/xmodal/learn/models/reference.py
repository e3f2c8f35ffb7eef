"""The learned reference beside the paper's phase-2 model: a GRU sized for the task, with a class
loss for shape.

The paper's model regresses shape as one label through a 15-unit LSTM and barely learns it on the
twin; this reference asks how much a plain sequence model extracts from the same windows. It reads
the window in patches of `patch_steps` consecutive steps (at 50 Hz, 5 steps = 100 ms), each patch's
channels side by side as one input vector: the GRU's input weights are then a learned linear patch
embedding, and the recurrence runs over 5 times fewer steps (cheaper, and a shorter path for the
gradient; sized on validation, docs/methods.md). With `step_encoder` set, each step first passes
through an encoder of the paper's per-step form (a hidden ReLU layer of that width, then a sigmoid
layer of the latent's size), and the patches hold those features instead of the raw channels. Its
last hidden state is projected into a sigmoid layer the size of the visual latent, which the phase-1
head reads (transfer strategy gru_head) or which is pulled towards the visual latent (gru_distill).

With `summary_readout`, that projection also reads each channel's mean, spread, maximum and minimum
over the standardised window: the statistics the ExtraTrees reference reaches 60 % shape accuracy
with, which a recurrent state of a few dozen units does not carry to its last step by itself.
`dropout` zeroes that fraction of the values fed to the GRU and to the readout while training. Its masks come from
the model's own counter-based stream (a seed drawn at initialisation and a step count, both buffers),
so a seed trains the same alone or stacked with others, and a resumed job draws what it would have.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.func import functional_call

from xmodal.learn.models.haptic import input_scaling
from xmodal.learn.models.haptic import step_encoder as paper_step_encoder
from xmodal.learn.models.outputs import head_outputs, readout
from xmodal.learn.models.stack import Stack


class GRUReference(nn.Module):
    def __init__(
        self,
        n_channels: int,
        units: int,
        latent_dim: int,
        shape_values: list[float],
        patch_steps: int = 1,
        step_encoder: int | None = None,
        summary_readout: bool = False,
        dropout: float = 0.0,
    ):
        super().__init__()
        self.patch_steps = patch_steps
        self.summary_readout = summary_readout
        self.dropout = dropout
        self.register_buffer("input_mean", torch.zeros(n_channels))
        self.register_buffer("input_std", torch.ones(n_channels))
        self.register_buffer("shape_values", torch.tensor(shape_values, dtype=torch.float32))
        step_features = n_channels
        if step_encoder is not None:
            self.encoder = paper_step_encoder(n_channels, step_encoder, latent_dim)
            step_features = latent_dim
        self.gru = nn.GRU(step_features * patch_steps, units, batch_first=True)
        read = units + (len(SUMMARIES) * n_channels if summary_readout else 0)
        self.project = nn.Linear(read, latent_dim)  # into a sigmoid layer: the visual latent's range
        self.head = nn.Linear(latent_dim, head_outputs("class", len(shape_values)))
        if dropout > 0:
            # drawn after every weight, so that the weights are those of the same model without dropout
            self.register_buffer("noise_seed", torch.randint(2**31 - 1, (), dtype=torch.int64))
            self.register_buffer("noise_step", torch.zeros((), dtype=torch.int64))

    def set_input_scaling(self, windows: torch.Tensor) -> None:
        mean, std = input_scaling(windows)
        self.input_mean.copy_(mean)
        self.input_std.copy_(std)

    def forward(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
        """x (N, T, C) -> {'hidden': the latent-sized layer (N, latent), 'prediction' (N, 5), 'shape_logits'}."""
        if h0 is not None:
            raise ValueError("the GRU reference has no initial-state transfer")
        scaled = (x - self.input_mean) / self.input_std
        steps = self.encoder(scaled) if hasattr(self, "encoder") else scaled
        noise = self._noise()
        _, last = self.gru(self._drop(self.patches(steps), noise))
        read = last[0]
        if self.summary_readout:
            read = torch.cat([read, window_summary(scaled)], dim=-1)
        hidden = torch.sigmoid(self.project(self._drop(read, noise)))
        return {"hidden": hidden, **readout(self.head(hidden), self.shape_values)}

    def _noise(self) -> torch.Generator | None:
        """This training step's dropout stream: the model's seed and step count, then one step on."""
        if not (self.training and self.dropout > 0):
            return None
        generator = torch.Generator(device=self.noise_seed.device)
        generator.manual_seed(int(self.noise_seed) * 1_000_003 + int(self.noise_step))
        self.noise_step.add_(1)  # in place: under a stack, this model's slot of the stacked buffer
        return generator

    def _drop(self, values: torch.Tensor, noise: torch.Generator | None) -> torch.Tensor:
        if noise is None:
            return values
        keep = torch.rand(values.shape, generator=noise, device=values.device) >= self.dropout
        return values * keep / (1 - self.dropout)

    def patches(self, x: torch.Tensor) -> torch.Tensor:
        """(N, T, C) -> (N, T // p, p * C). A window whose length p does not divide loses its oldest
        steps: the most recent ones, which the last hidden state reads last, are always kept."""
        n, steps, channels = x.shape
        p = self.patch_steps
        if steps < p:
            raise ValueError(f"a window of {steps} steps is shorter than one patch of {p}")
        return x[:, steps % p :].reshape(n, steps // p, p * channels)


SUMMARIES = ("mean", "std", "max", "min")  # what the summary readout reads of each channel, in this order


def window_summary(x: torch.Tensor) -> torch.Tensor:
    """(N, T, C) -> (N, 4 C): each channel's mean, standard deviation (n - 1), maximum and minimum over
    the window. Reduced over a contiguous time axis, with a two-pass deviation: torch's strided
    reductions over the middle axis cost a sixth of a whole training step of this model."""
    steps = x.transpose(1, 2).contiguous()
    mean = steps.mean(-1)
    spread = ((steps - mean.unsqueeze(-1)).square().sum(-1) / (steps.shape[-1] - 1)).sqrt()
    low, high = torch.aminmax(steps, dim=-1)
    return torch.cat([mean, spread, high, low], dim=-1)


class FunctionalStack(Stack):
    """K models of one architecture with stacked parameters, run one after the other through
    `torch.func.functional_call`: the layout the training loop narrows when a model stops, for
    models whose layers (here torch's fused GRU) have no batched-over-models form."""

    def __init__(self, template: nn.Module, states: list[dict[str, torch.Tensor]]):
        super().__init__()
        self._template = (template,)  # a tuple: its own parameters are not the stack's
        self.param_names = [name for name, _ in template.named_parameters()]
        self.buffer_names = [name for name, _ in template.named_buffers()]
        self.stacked = nn.ParameterDict(
            {n.replace(".", "_"): nn.Parameter(torch.stack([s[n] for s in states])) for n in self.param_names}
        )
        for name in self.buffer_names:
            self.register_buffer(f"buffer_{name.replace('.', '_')}", torch.stack([s[name] for s in states]))

    def __len__(self) -> int:
        return next(iter(self.stacked.values())).shape[0]

    def train(self, mode: bool = True) -> FunctionalStack:
        """The template is not a child module (see __init__), so its mode, which dropout reads, is set here."""
        super().train(mode)
        self._template[0].train(mode)
        return self

    def tensors(self, j: int) -> dict[str, torch.Tensor]:
        return {
            **{n: self.stacked[n.replace(".", "_")][j] for n in self.param_names},
            **{n: getattr(self, f"buffer_{n.replace('.', '_')}")[j] for n in self.buffer_names},
        }

    def forward(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
        """x (K, N, T, C) -> each output with a leading model axis."""
        outs = [
            functional_call(self._template[0], self.tensors(j), (x[j], None if h0 is None else h0[j]))
            for j in range(len(self))
        ]
        return {name: torch.stack([out[name] for out in outs]) for name in outs[0]}

    def model_state(self, j: int) -> dict[str, torch.Tensor]:
        return {name: value.detach().clone() for name, value in self.tensors(j).items()}

    def select(self, keep: list[int]) -> None:
        with torch.no_grad():
            for name, param in list(self.stacked.items()):
                self.stacked[name] = nn.Parameter(param[keep].clone())
            for name in self.buffer_names:
                attr = f"buffer_{name.replace('.', '_')}"
                setattr(self, attr, getattr(self, attr)[keep].clone())
