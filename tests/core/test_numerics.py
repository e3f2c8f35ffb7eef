"""The CPU kernels are pinned to AVX2: on an AVX2 machine the pins change no number, the kernel choice
they fix does change numbers (what made a run on another CPU land elsewhere), and under them numpy's
transcendental functions give the C library's bits on an AVX-512 CPU too."""

import os
import subprocess
import sys

import pytest
from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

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
HAS_AVX512 = __cpu_features__.get("X86_V4", False)  # what numpy's AVX-512 targets need


@needs_avx2
def test_the_kernel_choice_changes_numbers():
    assert cpu_kernel_pins() == PINS
    pinned = weights_digest(**PINS)
    assert weights_digest(ATEN_CPU_CAPABILITY="default") != pinned  # ATen's kernels sum in another order
    assert weights_digest(DNNL_MAX_CPU_ISA="SSE41") != pinned  # so do oneDNN's


@needs_avx2
@pytest.mark.skipif(HAS_AVX512, reason="an AVX-512 CPU chooses other kernels than the pins")
def test_the_pins_change_no_number_on_an_avx2_machine():
    assert weights_digest(**PINS) == weights_digest()  # what the libraries choose here anyway


# numpy's transcendental functions, elementwise against Python's math module (the C library)
NUMPY_PROBE = """
import math, numpy as np
x = np.random.default_rng(0).uniform(0.01, 3, 2000)
pairs = {"power": (np.power(x, 2.7), lambda v: math.pow(v, 2.7)), "cube": (x**3, lambda v: v**3),
         "exp": (np.exp(x), math.exp), "log": (np.log(x), math.log),
         "arcsin": (np.arcsin(x / 3), lambda v: math.asin(v / 3))}
print(" ".join(name for name, (values, f) in pairs.items() if (values != np.array([f(v) for v in x])).any()))
"""


def numpy_differences(**env) -> set[str]:
    clean = {k: v for k, v in os.environ.items() if k not in PINS}
    result = subprocess.run([sys.executable, "-c", NUMPY_PROBE], env={**clean, **env}, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return set(result.stdout.split())


def test_the_numpy_pin_turns_off_every_target_above_avx2():
    """A numpy that names its AVX-512 targets otherwise would leave them on without this."""
    assert set(PINS["NPY_DISABLE_CPU_FEATURES"].split()) == set(__cpu_dispatch__) - {"X86_V3"}


def test_a_users_choice_of_numpy_targets_is_left_alone(monkeypatch):
    monkeypatch.setenv("NPY_ENABLE_CPU_FEATURES", "X86_V3")  # numpy refuses it beside a disabled list
    assert "NPY_DISABLE_CPU_FEATURES" not in cpu_kernel_pins()


@needs_avx2
def test_under_the_pins_numpy_computes_as_the_c_library_does():
    """What an AVX2 machine computes: the twin's trajectories (tau ** 3 ...) and microphones (exp).
    Only an AVX-512 CPU can fail it: an AVX2 one calls the C library for these anyway."""
    assert numpy_differences(**PINS) == set()


@needs_avx2
@pytest.mark.skipif(not HAS_AVX512, reason="only an AVX-512 CPU takes numpy's other approximations")
def test_without_the_pins_an_avx512_cpu_computes_other_bits():
    assert {"power", "cube", "exp"} <= numpy_differences()


def test_no_pins_off_x86(monkeypatch):
    monkeypatch.setattr("platform.machine", lambda: "aarch64")
    assert cpu_kernel_pins() == {}
