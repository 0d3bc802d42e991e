"""Longitudinal scenarios: a speed profile and the speed controller that follows it.

A scenario's ``[speed]`` table (docs/scenarios.md) gives the speed the car should drive:

* ``kind = "table"``: a CSV of time and speed, ``time [s]`` and ``speed [km/h]`` or
  ``speed [m/s]`` headers (the unit in brackets is required);
* ``kind = "cycle"``: a standard drive cycle, WLTC class 3b (UN GTR No. 15), whole or one
  ``phase`` (``low``, ``medium``, ``high``, ``extra-high``), 1 Hz data shipped in
  ``orchestrator/data/wltc_class3b.csv``;
* ``kind = "sine"``: a fore-aft laboratory motion, longitudinal acceleration
  ``amplitude`` (m/s^2, peak) sin(2 pi ``frequency_hz`` t) about ``speed_kmh``.

Tables are interpolated by a monotone cubic (PCHIP, scipy): the speed and its derivative are
continuous, the interpolant never overshoots the data, so a stop stays at zero speed and no
speed goes negative.

Speed controller (in the master, not the vehicle FMU, so that any vehicle FMU with the
``ax_cmd`` input can follow a profile): at the end of each communication step it commands

    ax_cmd = a_ref + tau_ax * da_ref/dt + k_speed * (v_ref - U)

with a_ref = dv_ref/dt. The first two terms invert the vehicle's first-order actuator lag
tau_ax (so a profile's acceleration is realised without the lag), the last corrects the drift
with the vehicle's speed U of the previous step (gain k_speed = 0.5 1/s, a 2 s time constant:
slow against the actuator, fast against a drive cycle's speed changes).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.inputs.fields import number, unknown, where
from orchestrator.inputs.text_files import read_csv

SPEED_KINDS = ("table", "cycle", "sine")
WLTC_PHASES: dict[str, tuple[int, int]] = {
    "low": (0, 589), "medium": (589, 1022), "high": (1022, 1477), "extra-high": (1477, 1800),
    "all": (0, 1800),
}
"""Phase limits of WLTC class 3b in s (UN GTR No. 15): each phase starts and ends at rest."""

CYCLES_DIR = Path(__file__).resolve().parents[1] / "data"
DEFAULT_GAIN = 0.5
"""1/s. Speed-error feedback gain of the speed controller (a 2 s time constant)."""

#: Share of mu g a profile may ask for: the rest is left for cornering and load transfer.
FRICTION_SHARE = 0.9


@dataclass(frozen=True)
class SpeedProfile:
    """A scenario's speed profile (see the module docstring); speeds in the unit stated."""

    kind: str
    file: str = ""
    cycle: str = "wltc3b"
    phase: str = "all"
    amplitude: float = 0.0
    """m/s^2, peak longitudinal acceleration of a sine."""
    frequency_hz: float = 0.2
    speed_kmh: float = 50.0
    """km/h, mean speed of a sine."""
    start_s: float = 0.0
    """s, when a sine starts."""
    gain: float = DEFAULT_GAIN

    def reference(self, base: Path | None = None) -> SpeedReference:
        """The profile as speed, acceleration and jerk functions of time."""
        if self.kind == "sine":
            return _sine(self)
        if self.kind == "cycle":
            t, v = read_speed_table(CYCLES_DIR / "wltc_class3b.csv")
            lo, hi = WLTC_PHASES[self.phase]
            keep = (t >= lo) & (t <= hi)
            return SpeedReference.from_table(t[keep] - lo, v[keep], "WLTC class 3b")
        path = Path(self.file) if base is None else base / self.file
        return SpeedReference.from_table(*read_speed_table(path), str(path))


@dataclass(frozen=True)
class SpeedReference:
    """v_ref(t) (m/s), a_ref(t) (m/s^2), j_ref(t) (m/s^3) as vectorised functions."""

    speed: Callable[[np.ndarray], np.ndarray]
    accel: Callable[[np.ndarray], np.ndarray]
    jerk: Callable[[np.ndarray], np.ndarray]
    end: float
    """s, the last time the profile defines (it holds its last value after that)."""

    @staticmethod
    def from_table(t: np.ndarray, v: np.ndarray, what: str) -> SpeedReference:
        from scipy.interpolate import PchipInterpolator

        spline = PchipInterpolator(t, v, extrapolate=False)
        d1, d2 = spline.derivative(1), spline.derivative(2)
        t0, t1 = float(t[0]), float(t[-1])

        def held(f: Callable, outside: float) -> Callable[[np.ndarray], np.ndarray]:
            def g(x: np.ndarray) -> np.ndarray:
                x = np.asarray(x, dtype=float)
                y = f(np.clip(x, t0, t1))
                return np.where((x < t0) | (x > t1), outside, y)
            return g

        speed = held(spline, float(v[-1]))

        def non_negative(x: np.ndarray) -> np.ndarray:
            # PCHIP keeps a stop at zero, up to a rounding error of 1e-17 either way.
            return np.maximum(speed(x), 0.0)

        return SpeedReference(non_negative, held(d1, 0.0), held(d2, 0.0), t1)

    def initial_speed(self) -> float:
        return float(self.speed(np.array([0.0]))[0])


def _sine(p: SpeedProfile) -> SpeedReference:
    w, amp, t0, v0 = 2.0 * math.pi * p.frequency_hz, p.amplitude, p.start_s, p.speed_kmh / 3.6
    # The acceleration A sin(w t) integrates to a speed that swings between v0 and v0 + 2A/w.
    lo = v0 - amp / w

    def on(t: np.ndarray) -> np.ndarray:
        return np.asarray(t, dtype=float) >= t0

    def speed(t: np.ndarray) -> np.ndarray:
        s = np.asarray(t, dtype=float) - t0
        return np.where(on(t), lo + amp / w * (1.0 - np.cos(w * s)), lo)

    def accel(t: np.ndarray) -> np.ndarray:
        return np.where(on(t), amp * np.sin(w * (np.asarray(t, dtype=float) - t0)), 0.0)

    def jerk(t: np.ndarray) -> np.ndarray:
        return np.where(on(t), amp * w * np.cos(w * (np.asarray(t, dtype=float) - t0)), 0.0)

    return SpeedReference(speed, accel, jerk, math.inf)


class SpeedController:
    """ax_cmd from the profile and the vehicle's last speed (module docstring)."""

    def __init__(self, ref: SpeedReference, tau_ax: float, times: np.ndarray,
                 gain: float = DEFAULT_GAIN) -> None:
        self.v = ref.speed(times).tolist()
        self.ff = (ref.accel(times) + tau_ax * ref.jerk(times)).tolist()
        self.gain = gain

    def command(self, k: int, speed: float) -> float:
        """ax_cmd (m/s^2) for the end of step k - 1, i.e. at times[k], given U at times[k - 1]."""
        return self.ff[k] + self.gain * (self.v[k] - speed)


def read_speed_table(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time s, speed m/s) from a CSV with ``time [s]`` and ``speed [km/h]``/``[m/s]``.

    Refused, with the row and the fix: missing columns or units, non-numeric cells, time that
    does not increase, negative speeds.
    """
    import pandas as pd

    if not path.exists():  # a folder or a binary file: read_csv names it
        raise UserError(f"speed table {path} does not exist; give its path relative to the "
                        "scenario file")
    df = read_csv(path, "speed table", comment="#")
    cols = {str(c).split("[")[0].strip(): str(c) for c in df.columns}
    if "time" not in cols or "speed" not in cols:
        raise UserError(f"{path}: needs columns 'time [s]' and 'speed [km/h]' (or "
                        f"'speed [m/s]'), found {', '.join(map(str, df.columns))}")
    unit = cols["speed"].partition("[")[2].rstrip("] ").strip()
    scale = {"km/h": 1.0 / 3.6, "m/s": 1.0}.get(unit)
    if scale is None:
        raise UserError(f"{path}: the speed column {cols['speed']!r} must state its unit: "
                        "'speed [km/h]' or 'speed [m/s]'")
    t = pd.to_numeric(df[cols["time"]], errors="coerce").to_numpy(float)
    v = pd.to_numeric(df[cols["speed"]], errors="coerce").to_numpy(float) * scale
    # Data rows start on line 2 after the header (comment lines aside): name rows that way.
    rows = _data_lines(path)
    bad = ~(np.isfinite(t) & np.isfinite(v))
    if bad.any():
        raise UserError(f"{path}: line {rows[int(np.argmax(bad))]} is not numeric; every row "
                        "needs a time and a speed")
    if len(t) < 2:
        raise UserError(f"{path}: needs at least two rows")
    back = np.diff(t) <= 0
    if back.any():
        i = int(np.argmax(back)) + 1
        raise UserError(f"{path}: line {rows[i]}: time {t[i]} s does not increase from "
                        f"{t[i - 1]} s; sort the rows and drop duplicated time stamps")
    if (v < 0).any():
        i = int(np.argmax(v < 0))
        raise UserError(f"{path}: line {rows[i]}: speed {v[i] / scale} {unit} is negative; "
                        "the vehicle model drives forwards only")
    return t, v


def _data_lines(path: Path) -> list[int]:
    """File line numbers (1-based) of the data rows, skipping comments and the header."""
    lines = path.read_text(encoding="utf-8").splitlines()
    numbered = [i + 1 for i, line in enumerate(lines) if line.strip()
                and not line.lstrip().startswith("#")]
    return numbered[1:]


def check_feasible(ref: SpeedReference, mu: float, gravity: float, duration: float,
                   what: str) -> None:
    """Refuse a profile whose acceleration exceeds what the tyres can give (names the time)."""
    t = np.arange(0.0, min(duration, ref.end) + 0.05, 0.05)
    a = np.abs(ref.accel(t))
    limit = FRICTION_SHARE * mu * gravity
    if a.max() > limit:
        i = int(np.argmax(a))
        raise UserError(f"{what}: at t = {t[i]:.2f} s the profile asks for {a[i]:.2f} m/s^2, "
                        f"more than {FRICTION_SHARE:.0%} of the friction limit mu g = "
                        f"{mu * gravity:.2f} m/s^2; smooth the speed change (spread it over "
                        "more time) or raise the road friction mu")


def parse(source: str, data: Mapping[str, Any]) -> SpeedProfile:
    """A SpeedProfile from a scenario's ``[speed]`` table (keys checked, errors named)."""
    known = {"kind", "file", "cycle", "phase", "amplitude", "frequency_hz", "speed_kmh",
             "start_s", "gain"}
    for key in data:
        if key not in known:
            raise unknown(source, "speed", key, known)
    kind = data.get("kind")
    if kind not in SPEED_KINDS:
        raise UserError(f"{where(source, 'speed.kind')} = {kind!r} must be one of "
                        f"{', '.join(SPEED_KINDS)}")
    values: dict[str, Any] = {"kind": kind}
    for key in ("file", "cycle", "phase"):
        if key in data:
            if not isinstance(data[key], str):
                raise UserError(f"{where(source, 'speed.' + key)} must be a string")
            values[key] = data[key]
    for key in ("amplitude", "frequency_hz", "speed_kmh", "start_s", "gain"):
        if key in data:
            values[key] = number(source, f"speed.{key}", data[key], 0.0)
    p = SpeedProfile(**values)
    if kind == "table" and not p.file:
        raise UserError(f"{where(source, 'speed.file')} is required for kind = 'table' (a CSV "
                        "with 'time [s]' and 'speed [km/h]' columns)")
    if kind == "cycle":
        if p.cycle != "wltc3b":
            raise UserError(f"{where(source, 'speed.cycle')} = {p.cycle!r}: the shipped cycle "
                            "is 'wltc3b' (WLTC class 3b); give other cycles as kind = 'table'")
        if p.phase not in WLTC_PHASES:
            raise UserError(f"{where(source, 'speed.phase')} = {p.phase!r} must be one of "
                            f"{', '.join(WLTC_PHASES)}")
    if kind == "sine":
        if not p.frequency_hz > 0.0:
            raise UserError(f"{where(source, 'speed.frequency_hz')} must be > 0 for a sine")
        if p.speed_kmh / 3.6 - p.amplitude / (2 * math.pi * p.frequency_hz) <= 0.0:
            raise UserError(f"{where(source, '[speed]')}: the sine's speed swing "
                            f"+-{p.amplitude / (2 * math.pi * p.frequency_hz) * 3.6:.1f} km/h "
                            f"about speed_kmh = {p.speed_kmh} would stop the car; raise "
                            "speed_kmh or lower the amplitude")
    return p
