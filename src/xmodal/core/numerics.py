"""The CPU code paths of the numeric libraries, pinned so that a run gives the same numbers on every
x86-64 CPU with AVX2 (docs/twin.md, "Numbers across machines").

PyTorch picks its ATen kernels (ATEN_CPU_CAPABILITY), oneDNN its convolution and recurrent kernels
(DNNL_MAX_CPU_ISA), and MKL its BLAS code path (MKL_CBWR) from the CPU it finds: on an AVX-512 CPU
they take other kernels than on an AVX2 one, which sum in another order, so the same seed trains to
other weights. numpy does the same for its transcendental functions: on an AVX-512 CPU np.power,
np.exp, np.log, np.arcsin and others take SIMD approximations that differ from the C library's
results in the last bit, which is enough for the twin's physics (its trajectories raise time to the
3rd to 5th power) to take another path; NPY_DISABLE_CPU_FEATURES turns numpy's AVX-512 targets off,
so that it calls the C library as on an AVX2 machine. Pinned to AVX2, which every x86-64 CPU of the
last decade has, the libraries take the same paths on both; on an AVX2 machine the pins are what they
choose anyway, so its numbers do not change. A user's own setting of any of them wins; a CPU without
AVX2 and FMA, or not x86-64, gets no pins.
"""

from __future__ import annotations

import os
import platform

PINS = {
    "ATEN_CPU_CAPABILITY": "avx2",
    "DNNL_MAX_CPU_ISA": "AVX2",
    "MKL_CBWR": "AVX2",
    # numpy 2.4's dispatch targets above AVX2 (the pyproject pins numpy; a test checks the list against
    # numpy's own); one the CPU lacks is ignored
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
}


def cpu_kernel_pins() -> dict[str, str]:
    """The environment settings that pin the kernels to AVX2, where the CPU has AVX2 and FMA (numpy's
    only where the user has not chosen its targets with NPY_ENABLE_CPU_FEATURES)."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return {}
    from numpy._core._multiarray_umath import __cpu_features__

    if not (__cpu_features__.get("AVX2") and __cpu_features__.get("FMA3")):
        return {}
    pins = dict(PINS)
    if "NPY_ENABLE_CPU_FEATURES" in os.environ:  # the user's choice of numpy targets, which numpy
        del pins["NPY_DISABLE_CPU_FEATURES"]  # refuses to combine with a disabled list
    return pins
