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
