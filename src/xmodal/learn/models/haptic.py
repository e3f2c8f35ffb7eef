"""Phase 2: per-step encoder x(t) -> z(t), an LSTM whose hidden state lives in (0, 1) like the
visual latent, and the fully connected head that reads the last hidden state.

The LSTM uses sigmoid activations throughout: gates as usual and h = o * sigmoid(c) (instead of
tanh), so its 15 hidden units live in the same (0, 1) range as phase 1's sigmoid layer and the
phase-1 head can be reused as is. The recurrence has a hand-written backward pass;
`forward_reference` is the same model as a plain PyTorch loop (for the benchmark and for tests).
"""

from __future__ import annotations

import torch
from torch import nn

from xmodal.learn.models.vision import N_TARGETS


class SigmoidLSTMRecurrence(torch.autograd.Function):
    """The recurrence with a hand-written backward pass (BPTT), built to keep per-step work small.

    Autograd would record about fifteen tiny nodes per time step. Here the gates of a step come
    from one addmm and one sigmoid (tanh(x) = 2 sigmoid(2x) - 1, so the candidate's weights are
    doubled), the backward walks the stored sigmoids once in reverse with small in-cache ops, and
    the recurrent weight gradient is one matmul at the end. On CPUs, per-step tensors that stay in
    cache beat whole-sequence temporaries, which are memory-bound (measured: benchmarks/).
    gates_x: (T, N, 4H) input projections (bias included); returns the last hidden state (N, H).
    """

    @staticmethod
    def forward(ctx, gates_x, w_hh, h0, c0):
        steps, n, four_h = gates_x.shape
        hid = four_h // 4
        scale = torch.ones(four_h, dtype=gates_x.dtype, device=gates_x.device)
        scale[2 * hid : 3 * hid] = 2.0
        sig = gates_x * scale  # becomes the gate sigmoids, step by step
        w = (w_hh * scale[:, None]).t().contiguous()
        hs = gates_x.new_empty(steps + 1, n, hid)
        cs = gates_x.new_empty(steps + 1, n, hid)
        hs[0], cs[0] = h0, c0
        for t in range(steps):
            a = sig[t].addmm_(hs[t], w).sigmoid_()
            g = a[:, 2 * hid : 3 * hid] * 2 - 1
            c = torch.addcmul(a[:, hid : 2 * hid] * cs[t], a[:, :hid], g, out=cs[t + 1])
            torch.mul(a[:, 3 * hid :], torch.sigmoid(c), out=hs[t + 1])
        ctx.save_for_backward(sig, hs, cs, w_hh)
        return hs[-1].clone()

    @staticmethod
    def backward(ctx, grad_h):
        sig, hs, cs, w_hh = ctx.saved_tensors
        steps, n, four_h = sig.shape
        hid = four_h // 4
        # slope of each pre-activation: sigmoid' for i, f, o; tanh'(x) = 4 sigmoid'(2x) for g
        slope_scale = torch.ones(four_h, dtype=sig.dtype, device=sig.device)
        slope_scale[2 * hid : 3 * hid] = 4.0
        grad_gates = torch.empty_like(sig)
        dh = grad_h.clone()
        dc = torch.zeros_like(dh)
        for t in range(steps - 1, -1, -1):
            a, d = sig[t], grad_gates[t]
            i, f, o = a[:, :hid], a[:, hid : 2 * hid], a[:, 3 * hid :]
            s = torch.sigmoid(cs[t + 1])
            dc.addcmul_(dh * o, s - s * s)
            torch.mul(dc, a[:, 2 * hid : 3 * hid] * 2 - 1, out=d[:, :hid])
            torch.mul(dc, cs[t], out=d[:, hid : 2 * hid])
            torch.mul(dc, i, out=d[:, 2 * hid : 3 * hid])
            torch.mul(dh, s, out=d[:, 3 * hid :])
            d.mul_((a - a * a).mul_(slope_scale))
            dc.mul_(f)
            dh = d @ w_hh
        grad_w = grad_gates.reshape(-1, four_h).t() @ hs[:-1].reshape(-1, hid)
        return grad_gates, grad_w, dh, dc


class HapticLSTM(nn.Module):
    def __init__(self, n_channels: int = 30, encoder_hidden: int = 128, latent_dim: int = 15):
        super().__init__()
        self.latent_dim = latent_dim
        # fixed per-channel standardisation, fitted on the training windows (see set_input_scaling)
        self.register_buffer("input_mean", torch.zeros(n_channels))
        self.register_buffer("input_std", torch.ones(n_channels))
        self.encoder = nn.Sequential(
            nn.Linear(n_channels, encoder_hidden), nn.ReLU(), nn.Linear(encoder_hidden, latent_dim), nn.Sigmoid()
        )
        self.w_ih = nn.Parameter(torch.empty(4 * latent_dim, latent_dim))
        self.w_hh = nn.Parameter(torch.empty(4 * latent_dim, latent_dim))
        self.bias = nn.Parameter(torch.zeros(4 * latent_dim))
        bound = latent_dim**-0.5
        nn.init.uniform_(self.w_ih, -bound, bound)
        nn.init.uniform_(self.w_hh, -bound, bound)
        self.head = nn.Linear(latent_dim, N_TARGETS)

    def set_input_scaling(self, windows: torch.Tensor) -> None:
        """Standardise each channel with the training windows' mean and spread. The windows keep the
        paper's [0.2, 0.8] scaling; inside that range the signals vary little, and without this
        step neither this LSTM nor torch's nn.LSTM learned shape at all (measured, see paper/)."""
        flat = windows.reshape(-1, windows.shape[-1])
        self.input_mean.copy_(flat.mean(0))
        self.input_std.copy_(flat.std(0).clamp_min(1e-6))

    def scale(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.input_mean) / self.input_std

    def initial_state(self, n: int, h0: torch.Tensor | None, like: torch.Tensor):
        zeros = like.new_zeros(n, self.latent_dim)
        return (zeros if h0 is None else h0), zeros

    def hidden(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> torch.Tensor:
        """Last hidden state (N, H) for windows x (N, T, C)."""
        steps_first = self.scale(x).transpose(0, 1).contiguous()  # (T, N, C)
        gates_x = nn.functional.linear(self.encoder(steps_first), self.w_ih, self.bias)  # all steps at once
        h, c = self.initial_state(x.size(0), h0, x)
        return SigmoidLSTMRecurrence.apply(gates_x, self.w_hh, h, c)

    def forward(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
        h = self.hidden(x, h0)
        return {"hidden": h, "prediction": torch.sigmoid(self.head(h))}

    def forward_reference(self, x: torch.Tensor, h0: torch.Tensor | None = None) -> dict:
        """The same computation as a plain per-step PyTorch loop."""
        h, c = self.initial_state(x.size(0), h0, x)
        for t in range(x.size(1)):
            z = self.encoder(self.scale(x[:, t]))
            gates = z @ self.w_ih.t() + h @ self.w_hh.t() + self.bias
            i, f, g, o = gates.chunk(4, 1)
            c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
            h = torch.sigmoid(o) * torch.sigmoid(c)
        return {"hidden": h, "prediction": torch.sigmoid(self.head(h))}


def prediction_error(prediction: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """The paper's phase-2 loss: squared error summed over the five outputs, mean over windows."""
    return ((prediction - targets) ** 2).sum(1).mean()
