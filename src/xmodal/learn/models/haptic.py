"""Phase 2: per-step encoder x(t) -> z(t), an LSTM whose hidden state lives in (0, 1) like the
visual latent, and the fully connected head that reads the last hidden state.

The LSTM uses sigmoid activations throughout: gates as usual and h = o * sigmoid(c) (instead of
tanh), so its 15 hidden units live in the same (0, 1) range as phase 1's sigmoid layer and the
phase-1 head can be reused as is.

Training runs K models at once (`StackedHapticLSTM`: the seeds of a strategy, or several
strategies): every parameter carries a leading model axis and each layer is one batched matmul,
so the per-step overhead that dominates a 15-unit LSTM is paid once for all K. `HapticLSTM` is one
model (K = 1) in the same layout without the axis: what a model file holds and online recognition
runs. The recurrence has a hand-written backward pass; `HapticLSTM.forward_reference` is the same
model as a plain PyTorch loop (for the benchmark and for tests).
"""

from __future__ import annotations

import torch
from torch import nn

from xmodal.learn.models.outputs import head_outputs, readout
from xmodal.learn.models.stack import Stack


class SigmoidLSTMRecurrence(torch.autograd.Function):
    """The recurrence of K models with a hand-written backward pass (BPTT), built to keep per-step
    work small.

    Autograd would record about fifteen tiny nodes per time step. Here the gates of a step come
    from one batched matmul and one sigmoid (tanh(x) = 2 sigmoid(2x) - 1, so the candidate's weights
    are doubled), the backward walks the stored sigmoids once in reverse with small in-cache ops, and
    the recurrent weight gradient is one batched matmul at the end. On CPUs, per-step tensors that
    stay in cache beat whole-sequence temporaries, which are memory-bound (measured: benchmarks/).
    gates_x: (K, T, N, 4H) input projections (bias included); w_hh: (K, 4H, H); h0, c0: (K, N, H);
    returns the last hidden state (K, N, H). The model axis comes first, so the recurrent weight
    gradient is one batched matmul without a transposing copy.
    """

    @staticmethod
    def forward(ctx, gates_x, w_hh, h0, c0):
        k, steps, n, four_h = gates_x.shape
        hid = four_h // 4
        scale = torch.ones(four_h, dtype=gates_x.dtype, device=gates_x.device)
        scale[2 * hid : 3 * hid] = 2.0
        sig = gates_x * scale  # becomes the gate sigmoids, step by step
        w = (w_hh * scale[:, None]).transpose(1, 2).contiguous()  # (K, H, 4H)
        hs = gates_x.new_empty(k, steps + 1, n, hid)
        cs = gates_x.new_empty(k, steps + 1, n, hid)
        hs[:, 0], cs[:, 0] = h0, c0
        for t in range(steps):
            a = sig[:, t].baddbmm_(hs[:, t], w).sigmoid_()
            g = a[..., 2 * hid : 3 * hid] * 2 - 1
            c = torch.addcmul(a[..., hid : 2 * hid] * cs[:, t], a[..., :hid], g, out=cs[:, t + 1])
            torch.mul(a[..., 3 * hid :], torch.sigmoid(c), out=hs[:, t + 1])
        ctx.save_for_backward(sig, hs, cs, w_hh)
        return hs[:, -1].clone()

    @staticmethod
    def backward(ctx, grad_h):
        sig, hs, cs, w_hh = ctx.saved_tensors
        k, steps, n, four_h = sig.shape
        hid = four_h // 4
        # slope of each pre-activation: sigmoid' for i, f, o; tanh'(x) = 4 sigmoid'(2x) for g
        slope_scale = torch.ones(four_h, dtype=sig.dtype, device=sig.device)
        slope_scale[2 * hid : 3 * hid] = 4.0
        grad_gates = torch.empty_like(sig)
        dh = grad_h.clone()
        dc = torch.zeros_like(dh)
        for t in range(steps - 1, -1, -1):
            a, d = sig[:, t], grad_gates[:, t]
            i, f, o = a[..., :hid], a[..., hid : 2 * hid], a[..., 3 * hid :]
            s = torch.sigmoid(cs[:, t + 1])
            dc.addcmul_(dh * o, s - s * s)
            torch.mul(dc, a[..., 2 * hid : 3 * hid] * 2 - 1, out=d[..., :hid])
            torch.mul(dc, cs[:, t], out=d[..., hid : 2 * hid])
            torch.mul(dc, i, out=d[..., 2 * hid : 3 * hid])
            torch.mul(dh, s, out=d[..., 3 * hid :])
            d.mul_((a - a * a).mul_(slope_scale))
            dc.mul_(f)
            dh = torch.bmm(d, w_hh)
        grad_w = torch.bmm(grad_gates.view(k, -1, four_h).transpose(1, 2), hs[:, :-1].reshape(k, -1, hid))
        return grad_gates, grad_w, dh, dc


ROWS_PER_CHUNK = 256  # rows of each model per encoder chunk: the chunk's hidden layer stays in cache


class EncoderGates(torch.autograd.Function):
    """Per-step encoder and input projection of K models, x -> relu -> sigmoid -> LSTM gate inputs,
    in chunks of rows with the hidden layer recomputed in the backward pass.

    The 128-unit hidden layer is the widest tensor of the model; kept whole it is memory-bound at
    every pass (ReLU, its backward, the matmuls reading it). In cache-sized chunks, recomputing it
    costs less than storing it. The windows are data, so no gradient flows to x.
    x: (K, M, C) scaled inputs; returns (K, M, 4H).
    """

    @staticmethod
    def forward(ctx, x, w1, b1, w2, b2, w_ih, bias):
        latent = torch.empty(*x.shape[:2], w2.shape[1], dtype=x.dtype, device=x.device)
        for rows in _chunks(x.shape[1]):
            hidden = _linear(x[:, rows], w1, b1).relu_()
            torch.sigmoid(_linear(hidden, w2, b2), out=latent[:, rows])
        ctx.save_for_backward(x, w1, b1, w2, latent, w_ih)
        return _linear(latent, w_ih, bias)

    @staticmethod
    def backward(ctx, grad_gates):
        x, w1, b1, w2, latent, w_ih = ctx.saved_tensors
        grad_w_ih = torch.bmm(grad_gates.transpose(1, 2), latent)
        grad_pre2 = torch.bmm(grad_gates, w_ih).mul_(latent - latent * latent)
        grad_w1, grad_b1, grad_w2 = torch.zeros_like(w1), torch.zeros_like(b1), torch.zeros_like(w2)
        for rows in _chunks(x.shape[1]):
            hidden = _linear(x[:, rows], w1, b1).relu_()
            grad_w2.baddbmm_(grad_pre2[:, rows].transpose(1, 2), hidden)
            grad_hidden = torch.bmm(grad_pre2[:, rows], w2).mul_(hidden.sign_())  # ReLU's slope: 0 or 1
            grad_w1.baddbmm_(grad_hidden.transpose(1, 2), x[:, rows])
            grad_b1 += grad_hidden.sum(1)
        return None, grad_w1, grad_b1, grad_w2, grad_pre2.sum(1), grad_w_ih, grad_gates.sum(1)


def _chunks(rows: int) -> list[slice]:
    return [slice(start, min(start + ROWS_PER_CHUNK, rows)) for start in range(0, rows, ROWS_PER_CHUNK)]


def _linear(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
    """K linear layers at once: x (K, M, in), weight (K, out, in), bias (K, out) -> (K, M, out)."""
    return torch.bmm(x, weight.transpose(1, 2)).add_(bias.unsqueeze(1))


def stacked_forward(p: dict, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
    """K models on windows x (K, N, T, C): {'hidden': (K, N, H), 'prediction': (K, N, 5)[, 'shape_logits']}.

    p holds each parameter and buffer of `HapticLSTM` with a leading model axis; h0 (K, N, H)."""
    k, n, steps, channels = x.shape
    hid = p["w_hh"].shape[-1]
    # standardised explicitly, not folded into the first layer (W/s x - W/s m cancels badly in float32)
    scaled = (x - p["input_mean"][:, None, None]) / p["input_std"][:, None, None]
    rows = scaled.transpose(1, 2).reshape(k, steps * n, channels)  # ordered (t, n): a step's rows are contiguous
    gates_x = EncoderGates.apply(
        rows,
        p["encoder.0.weight"],
        p["encoder.0.bias"],
        p["encoder.2.weight"],
        p["encoder.2.bias"],
        p["w_ih"],
        p["bias"],
    ).view(k, steps, n, 4 * hid)
    zeros = x.new_zeros(k, n, hid)
    h = SigmoidLSTMRecurrence.apply(gates_x, p["w_hh"], zeros if h0 is None else h0, zeros)
    shape_values = p["shape_values"][:, None] if "shape_values" in p else None
    return {"hidden": h, **readout(_linear(h, p["head.weight"], p["head.bias"]), shape_values)}


BUFFERS = ("input_mean", "input_std", "shape_values")  # shape_values: only under the class loss


class StackedHapticLSTM(Stack):
    """K phase-2 models trained as one computation; model j's state is `model_state(j)`."""

    def __init__(self, states: list[dict[str, torch.Tensor]]):
        super().__init__()
        self.names = [name for name in states[0] if name not in BUFFERS]
        self.buffer_names = [name for name in BUFFERS if name in states[0]]
        self.stacked = nn.ParameterDict(
            {name.replace(".", "_"): nn.Parameter(torch.stack([s[name] for s in states])) for name in self.names}
        )
        for name in self.buffer_names:
            self.register_buffer(name, torch.stack([s[name] for s in states]))

    def __len__(self) -> int:
        return self.input_mean.shape[0]

    def tensors(self) -> dict[str, torch.Tensor]:
        return {
            **{name: self.stacked[name.replace(".", "_")] for name in self.names},
            **{name: getattr(self, name) for name in self.buffer_names},
        }

    def forward(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
        return stacked_forward(self.tensors(), x, h0)

    def model_state(self, j: int) -> dict[str, torch.Tensor]:
        """Model j as a `HapticLSTM` state dict (copies)."""
        return {name: value[j].detach().clone() for name, value in self.tensors().items()}

    def select(self, keep: list[int]) -> None:
        with torch.no_grad():
            for name, param in list(self.stacked.items()):
                self.stacked[name] = nn.Parameter(param[keep].clone())
            for name in self.buffer_names:
                setattr(self, name, getattr(self, name)[keep].clone())


class HapticLSTM(nn.Module):
    """One phase-2 model: the layout of a model file, and what online recognition runs."""

    def __init__(
        self,
        n_channels: int = 30,
        encoder_hidden: int = 128,
        latent_dim: int = 15,
        shape_values: list[float] | None = None,
    ):
        """shape_values: None for the paper's regressed shape label, else the class label values
        (the class loss, learn.models.outputs)."""
        super().__init__()
        self.latent_dim = latent_dim
        # fixed per-channel standardisation, fitted on the training windows (see input_scaling)
        self.register_buffer("input_mean", torch.zeros(n_channels))
        self.register_buffer("input_std", torch.ones(n_channels))
        if shape_values is not None:
            self.register_buffer("shape_values", torch.tensor(shape_values, dtype=torch.float32))
        self.encoder = step_encoder(n_channels, encoder_hidden, latent_dim)
        self.w_ih = nn.Parameter(torch.empty(4 * latent_dim, latent_dim))
        self.w_hh = nn.Parameter(torch.empty(4 * latent_dim, latent_dim))
        self.bias = nn.Parameter(torch.zeros(4 * latent_dim))
        bound = latent_dim**-0.5
        nn.init.uniform_(self.w_ih, -bound, bound)
        nn.init.uniform_(self.w_hh, -bound, bound)
        shape_loss = "regression" if shape_values is None else "class"
        self.head = nn.Linear(latent_dim, head_outputs(shape_loss, len(shape_values or [])))

    def set_input_scaling(self, windows: torch.Tensor) -> None:
        mean, std = input_scaling(windows)
        self.input_mean.copy_(mean)
        self.input_std.copy_(std)

    def forward(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
        own = {**dict(self.named_parameters()), **dict(self.named_buffers())}
        p = {name: value.unsqueeze(0) for name, value in own.items()}
        out = stacked_forward(p, x.unsqueeze(0), None if h0 is None else h0.unsqueeze(0))
        return {name: value[0] for name, value in out.items()}

    def forward_reference(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
        """The same computation as a plain per-step PyTorch loop."""
        zeros = x.new_zeros(x.size(0), self.latent_dim)
        h, c = (zeros if h0 is None else h0), zeros
        for t in range(x.size(1)):
            z = self.encoder((x[:, t] - self.input_mean) / self.input_std)
            gates = z @ self.w_ih.t() + h @ self.w_hh.t() + self.bias
            i, f, g, o = gates.chunk(4, 1)
            c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
            h = torch.sigmoid(o) * torch.sigmoid(c)
        return {"hidden": h, **readout(self.head(h), getattr(self, "shape_values", None))}


def step_encoder(n_channels: int, hidden: int, latent_dim: int) -> nn.Sequential:
    """The paper's per-step encoder: channels -> hidden ReLU layer -> latent-sized sigmoid layer (its
    parameter names, encoder.0 and encoder.2, are what stacked_forward and transfer read)."""
    return nn.Sequential(nn.Linear(n_channels, hidden), nn.ReLU(), nn.Linear(hidden, latent_dim), nn.Sigmoid())


def input_scaling(windows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-channel mean and spread of training windows (N, T, C). The windows keep the paper's
    [0.2, 0.8] scaling; inside that range the signals vary little, and without this step neither
    this LSTM nor torch's nn.LSTM learned shape at all (measured, see paper/)."""
    flat = windows.reshape(-1, windows.shape[-1])
    spread = flat.std(0)
    # a (near-)constant channel keeps spread 1: dividing by ~0 would magnify its rounding noise
    return flat.mean(0), torch.where(spread > 1e-6, spread, torch.ones_like(spread))
