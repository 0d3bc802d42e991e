"""The environment of "another x86-64 CPU" for the numerically sensitive tests.

numpy picks SIMD kernels by CPU (X86_V3 = AVX2, X86_V4 and AVX512_* = AVX-512), OpenBLAS picks
its BLAS/LAPACK kernels by CPU (FMA or not, vector width), numba compiles for the host CPU. The
last bits of a result therefore depend on the machine. This environment switches all three
to what an older CPU would run: numpy without any dispatched SIMD group the host has, OpenBLAS's
Nehalem kernels (SSE4.2, no AVX, no FMA; every x86-64-v2 CPU has them), numba for a generic
x86-64 with its own JIT cache folder (a cache compiled for the host must not be reused).

``python tests/cpu_emulation.py`` prints the settings as shell ``export`` lines (.ci/run uses
them for its second run of the tests marked ``numerics``).
"""

from __future__ import annotations

import os
import shlex
import tempfile
from pathlib import Path

EMULATED_MARK = "MSCOSIM_EMULATED_CPU"
"""Set (to 1) in the emulated environment, so that a test can tell which run it is in."""


def host_simd_groups() -> list[str]:
    """numpy's dispatched SIMD groups that this CPU has (e.g. ['X86_V3'] on AVX2)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return [name for name in __cpu_dispatch__ if __cpu_features__.get(name)]


def emulated_env(cache_dir: Path | None = None) -> dict[str, str]:
    """Environment variables that make this process's children compute as another CPU."""
    cache = cache_dir or Path(tempfile.gettempdir()) / "mscosim-jit-generic-cpu"
    env = {
        "OPENBLAS_CORETYPE": "Nehalem",
        "NUMBA_CPU_NAME": "generic",
        "MSCOSIM_JIT_CACHE_DIR": str(cache),
        EMULATED_MARK: "1",
    }
    groups = host_simd_groups()
    if groups:
        env["NPY_DISABLE_CPU_FEATURES"] = " ".join(groups)
    return env


def child_env(cache_dir: Path | None = None) -> dict[str, str]:
    """os.environ with :func:`emulated_env` on top (for subprocess.run)."""
    return {**os.environ, **emulated_env(cache_dir)}


if __name__ == "__main__":
    for key, value in emulated_env().items():
        print(f"export {key}={shlex.quote(value)}")
