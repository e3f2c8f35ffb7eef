"""The CPU kernels are pinned to AVX2: on an AVX2 machine the pins change no number, and the kernel
choice they fix does change numbers (what made a run on another CPU land elsewhere)."""

import os
import subprocess
import sys

import pytest

from xmodal.core.numerics import PINS, cpu_kernel_pins

# a few training steps of an LSTM and a convolution, as phase 1 and 2 take them; prints a weight digest
PROBE = """
import hashlib, torch
torch.manual_seed(0); torch.set_num_threads(1)
x, img = torch.randn(16, 50, 30), torch.randn(4, 3, 24, 24)
lstm, conv = torch.nn.LSTM(30, 15, batch_first=True), torch.nn.Conv2d(3, 8, 3)
params = list(lstm.parameters()) + list(conv.parameters())
opt = torch.optim.Adam(params, 1e-3)
for _ in range(3):
    loss = lstm(x)[0].pow(2).mean() + conv(img).tanh().mean()
    opt.zero_grad(); loss.backward(); opt.step()
print(hashlib.sha256(b"".join(p.detach().numpy().tobytes() for p in params)).hexdigest())
"""


def weights_digest(**env) -> str:
    clean = {k: v for k, v in os.environ.items() if k not in PINS}
    result = subprocess.run([sys.executable, "-c", PROBE], env={**clean, **env}, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


needs_avx2 = pytest.mark.skipif(not cpu_kernel_pins(), reason="the pins apply to x86-64 CPUs with AVX2 and FMA")


@needs_avx2
def test_the_pins_change_no_number_on_an_avx2_machine_and_the_kernel_choice_does():
    assert cpu_kernel_pins() == PINS
    pinned = weights_digest(**PINS)
    assert pinned == weights_digest()  # what the libraries choose here anyway
    assert weights_digest(ATEN_CPU_CAPABILITY="default") != pinned  # ATen's kernels sum in another order
    assert weights_digest(DNNL_MAX_CPU_ISA="SSE41") != pinned  # so do oneDNN's


def test_no_pins_off_x86(monkeypatch):
    monkeypatch.setattr("platform.machine", lambda: "aarch64")
    assert cpu_kernel_pins() == {}
