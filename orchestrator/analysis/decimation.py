"""Long time series made drawable: min-max decimation and the time axis of a plot, shared by
the PNG plots (matplotlib) and the report pages (Plotly), so both draw the same envelope."""

from __future__ import annotations

import numpy as np


def time_axis(t: np.ndarray) -> tuple[np.ndarray, str]:
    """Time in minutes for rides over 10 minutes, else in seconds, with the axis label."""
    return (t / 60.0, "time (min)") if t[-1] > 600.0 else (t, "time (s)")


#: Runs of samples per line in a time-series panel (the panels are 880 px wide).
ENVELOPE_BINS = 2000


def envelope(t: np.ndarray, y: np.ndarray, bins: int = ENVELOPE_BINS) -> tuple[np.ndarray,
                                                                                np.ndarray]:
    """A long line reduced to what a plot of it can show: the samples cut into ``bins`` runs,
    each drawn as its smallest and largest value in time order (min-max decimation). At a
    resolution of fewer than ``bins`` pixels the line looks the same, peaks included; drawing
    144 000 points per panel made the plots the slowest part of writing a 2-hour result.
    Series shorter than four samples per run are returned as they are."""
    size = len(t) // bins
    if envelope_points(len(t), bins) == len(t):
        return t, y
    m = size * bins
    tb, yb = t[:m].reshape(bins, size), y[:m].reshape(bins, size)
    lo, hi = yb.argmin(axis=1), yb.argmax(axis=1)  # a NaN is kept: the line breaks there
    rows = np.arange(bins)[:, None]
    pick = np.sort(np.column_stack((lo, hi)), axis=1)
    return (np.concatenate((tb[rows, pick].ravel(), t[m:])),
            np.concatenate((yb[rows, pick].ravel(), y[m:])))


def envelope_points(rows: int, bins: int = ENVELOPE_BINS) -> int:
    """How many points :func:`envelope` draws of ``rows`` samples: all of them below four
    samples per run, else two per run and the rows past the last full run."""
    return rows if rows // bins < 4 else 2 * bins + rows % bins
