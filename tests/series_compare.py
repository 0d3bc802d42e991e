"""Comparing two recorded time series (shared by the export tests)."""

from __future__ import annotations

import numpy as np
import pandas as pd


def rms_diff(a: pd.DataFrame, b: pd.DataFrame, column: str, t_min: float = 0.0) -> float:
    """RMS of a - b over the times both have (t >= t_min)."""
    m = a.round({"time": 9}).merge(b.round({"time": 9}), on="time", suffixes=("_a", "_b"))
    m = m[m["time"] >= t_min - 1e-9]
    assert len(m) > 50, "the two results share too few time points"
    d = (m[f"{column}_a"] - m[f"{column}_b"]).to_numpy()
    return float(np.sqrt(np.mean(d**2)))


def rms(y: pd.Series) -> float:
    return float(np.sqrt(np.mean(y.to_numpy() ** 2)))


EPS = float(np.finfo(float).eps)


def rounding_atol(ref: np.ndarray, terms: int, steps: int) -> float:
    """How far two machines' runs of one stepped model may differ by rounding alone.

    Each output is a sum of ``terms`` products, rounded to a relative eps in each; another CPU
    (other SIMD kernels, FMA or not, another summation order) rounds them differently. The
    models are stable, so a step's rounding does not grow: over ``steps`` steps the differences
    add at most linearly. The bound terms * steps * eps * max|ref| is far above the 1e-14
    relative seen between this machine and its emulated older CPU (tests/cpu_emulation.py),
    and far below any physics an error could change."""
    return terms * steps * EPS * float(np.max(np.abs(ref)))


#: Relative tolerance for a ride's summary figures (MSI, amplitudes) computed in another
#: process or on another machine: a 2-hour ride is 144 000 steps of ~100 rounded operations
#: each, accumulated at most linearly by the stable models: 144e3 * 100 * eps = 3e-9.
RIDE_RTOL = 144_000 * 100 * EPS
