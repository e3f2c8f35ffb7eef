"""The CPU code paths of the numeric libraries, pinned so that a run gives the same numbers on every
x86-64 CPU with AVX2 (docs/twin.md, "Numbers across machines").

PyTorch picks its ATen kernels (ATEN_CPU_CAPABILITY), oneDNN its convolution and recurrent kernels
(DNNL_MAX_CPU_ISA), and MKL its BLAS code path (MKL_CBWR) from the CPU it finds: on an AVX-512 CPU
they take other kernels than on an AVX2 one, which sum in another order, so the same seed trains to
other weights. Pinned to AVX2, which every x86-64 CPU of the last decade has, they take the same
paths on both; on an AVX2 machine the pins are what the libraries choose anyway, so its numbers do
not change. A user's own setting of any of them wins; a CPU without AVX2 and FMA, or not x86-64,
gets no pins.
"""

from __future__ import annotations

import platform

PINS = {"ATEN_CPU_CAPABILITY": "avx2", "DNNL_MAX_CPU_ISA": "AVX2", "MKL_CBWR": "AVX2"}


def cpu_kernel_pins() -> dict[str, str]:
    """The environment settings that pin the kernels to AVX2, where the CPU has AVX2 and FMA."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return {}
    from numpy._core._multiarray_umath import __cpu_features__

    return dict(PINS) if __cpu_features__.get("AVX2") and __cpu_features__.get("FMA3") else {}
