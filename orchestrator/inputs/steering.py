"""The ``[steering]`` table: the front road-wheel angle as a function of time."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.inputs.fields import check_keys, number, where
from orchestrator.inputs.text_files import read_csv

STEERING_KINDS = ("sine", "step", "ramp", "table", "lat_acc_sine", "none")


@dataclass(frozen=True)
class Steering:
    """Front road-wheel steering input (angles in degrees here, radians in the FMU)."""

    kind: str = "sine"
    amplitude_deg: float = 0.0
    """Sine or step amplitude (deg); for lat_acc_sine, solved from the target."""
    frequency_hz: float = 0.3
    """Sine frequency (Hz)."""
    start_s: float = 0.0
    """Time the manoeuvre starts (s)."""
    rate_deg_s: float = 0.0
    """Ramp rate (deg/s)."""
    max_deg: float = 0.0
    """Ramp end value (deg); 0 means unbounded."""
    file: str = ""
    """CSV of time (s) and steer (deg, or rad with a [rad] header) for kind = "table"."""
    target_lat_acc: float = 0.0
    """Lateral-acceleration amplitude (m/s^2) that lat_acc_sine solves the steering for."""

    def signal(self, base: Path | None = None) -> Callable[[np.ndarray], np.ndarray]:
        """The steering angle (rad) as a vectorised function of time (s)."""
        k = self.kind
        t0 = self.start_s
        if k == "none":
            return lambda t: np.zeros_like(np.asarray(t, dtype=float))
        if k in ("sine", "lat_acc_sine"):
            amp, w = math.radians(self.amplitude_deg), 2 * math.pi * self.frequency_hz
            return lambda t: np.where(t >= t0, amp * np.sin(w * (t - t0)), 0.0)
        if k == "step":
            amp = math.radians(self.amplitude_deg)
            return lambda t: np.where(t >= t0, amp, 0.0)
        if k == "ramp":
            rate, cap = math.radians(self.rate_deg_s), math.radians(self.max_deg)

            def ramp(t: np.ndarray) -> np.ndarray:
                out = np.clip(t - t0, 0.0, None) * rate
                return np.clip(out, -abs(cap), abs(cap)) if cap else out

            return ramp
        times, values = read_steering_table(Path(self.file) if base is None else base / self.file)
        return lambda t: np.interp(t, times, values)


def read_steering_table(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time s, steer rad) from a CSV with columns time and steer (deg, or [rad])."""
    import pandas as pd

    df = read_csv(path, "steering table", comment="#")
    cols = {str(c).split("[")[0].strip(): c for c in df.columns}
    if "time" not in cols or "steer" not in cols:
        raise UserError(f"{path}: needs columns time (s) and steer (deg; or 'steer [rad]'), "
                        f"found {', '.join(map(str, df.columns))}")
    t = pd.to_numeric(df[cols["time"]], errors="coerce").to_numpy(float)
    v = pd.to_numeric(df[cols["steer"]], errors="coerce").to_numpy(float)
    bad = ~(np.isfinite(t) & np.isfinite(v))
    if bad.any():
        raise UserError(f"{path}: row {int(np.argmax(bad)) + 2} is not numeric")
    if len(t) < 2 or (np.diff(t) <= 0).any():
        raise UserError(f"{path}: time must increase from row to row")
    unit = str(cols["steer"])
    return t, (v if "rad" in unit.split("[")[-1] else np.radians(v))


def parse_steering(source: str, data: Mapping[str, Any]) -> Steering:
    """A Steering from a scenario's ``[steering]`` table (keys and types checked)."""
    check_keys(source, "steering", dict(data), {f.name for f in dataclasses.fields(Steering)})
    kind = data.get("kind", "sine")
    if kind not in STEERING_KINDS:
        raise UserError(f"{where(source, 'steering.kind')} = {kind!r} must be one of "
                        f"{', '.join(STEERING_KINDS)}")
    values: dict[str, Any] = {"kind": kind}
    for key, value in data.items():
        if key == "file":
            if not isinstance(value, str):
                raise UserError(f"{where(source, 'steering.file')} must be a path string")
            values[key] = value
        elif key != "kind":
            values[key] = number(source, f"steering.{key}", value)
    return Steering(**values)
