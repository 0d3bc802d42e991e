"""The summary of a ride (summary.json): MSI milestones, amplitudes of the periodic part,
speed and distance, the ISO 2631-1 doses, the driver's tracking error."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

ISO_COLUMN = "msi_iso"
"""The running ISO 2631-1 MSI (MSDV_z/3, %; head, else seat) in a written time series: the
ride's own columns and this one."""

#: (summary key, column, scale) of the amplitudes reported for the ride's second half.
AMPLITUDES: tuple[tuple[str, str, float], ...] = (
    ("lat_acc_amplitude", "lat_acc", 1.0),
    ("head_roll_amplitude_deg", "head_roll", 180.0 / math.pi),
    ("head_roll_rel_amplitude_deg", "head_roll_rel", 180.0 / math.pi),
    ("roll_amplitude_deg", "roll", 180.0 / math.pi),
    ("steer_amplitude_deg", "steer", 180.0 / math.pi),
    ("seat_ay_amplitude", "seat_ay", 1.0),
    ("long_acc_amplitude", "long_acc", 1.0),
    ("pitch_amplitude_deg", "pitch", 180.0 / math.pi),
    ("seat_ax_amplitude", "seat_ax", 1.0),
)


def summarize(df: pd.DataFrame, step: float, coupling: str = "one-way") -> dict[str, Any]:
    """The summary of a ride's recorded columns (those it lacks are left out)."""
    from orchestrator.analysis.head_motion import msi_milestones
    from orchestrator.analysis.iso2631 import msdv_summary

    t = df["time"].to_numpy()
    # Another tool's archive records its outputs as component.output.
    msi = "msi" if "msi" in df else next((c for c in df if c.endswith(".msi")), None)
    out: dict[str, Any] = msi_milestones(t, df[msi].to_numpy()) if len(df) and msi else {}
    late = t >= 0.5 * t[-1] if len(t) else t
    for key, column, scale in AMPLITUDES:
        if column in df and late.any():
            y = df[column].to_numpy()[late]
            out[key] = float(0.5 * (y.max() - y.min()) * scale)
    if "speed" in df and len(df):
        speed = df["speed"].to_numpy()
        out["speed_mean_kmh"] = float(speed.mean() * 3.6)
        out["distance_m"] = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)))
    out.update(msdv_summary(df))
    if "tracking_error" in df and len(df):
        e = df["tracking_error"].to_numpy()
        out["tracking_error_max_m"] = float(np.max(np.abs(e)))
        out["tracking_error_rms_m"] = float(np.sqrt(np.mean(e * e)))
    out["simulated_s"] = float(t[-1]) if len(t) else 0.0
    out["step_s"] = step
    out["coupling"] = coupling
    return out
