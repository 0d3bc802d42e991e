"""Reading a recorded drive (CSV log): columns mapped, units converted, defects repaired or
refused, each channel kept at its own sample times (docs/recorded.md).

What a real log brings and what happens to it, before anything is simulated:

* a missing column, an unknown unit, a cell that is not a number (text, ``inf``), a time that
  goes backwards, a gap longer than ``max_gap_s`` in any channel: refused with the line of the
  file, the column and the fix (:class:`~orchestrator.errors.UserError`);
* duplicated time stamps: the rows are merged, each channel the mean of its samples there;
* empty cells (a channel with no sample in that row: per-channel rates, dropouts) and samples
  at the sensor's full scale (``accel_range``, ``gyro_range``: saturated, their true value
  unknown) are no samples; the channel is interpolated linearly across them;
* jittering time stamps: every sample is taken at its own time stamp.

Every repair is reported with its count (logger ``mscosim.recording``, and the scenario's
summary under ``recording_notes``).
"""

from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator.errors import UserError
from orchestrator.inputs.text_files import read_csv

LOG = logging.getLogger("mscosim.recording")

STANDARD_GRAVITY = 9.80665
"""m/s^2, the "g" of accelerometer data sheets (CGPM 1901)."""

ACCEL_UNITS = {"m/s2": 1.0, "m/s^2": 1.0, "g": STANDARD_GRAVITY}
GYRO_UNITS = {"rad/s": 1.0, "deg/s": math.pi / 180.0}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
SPEED_UNITS = {"m/s": 1.0, "km/h": 1.0 / 3.6}
TIME_UNITS = {"s": 1.0, "ms": 1e-3}
AXES = {"forward-left-up": (1.0, 1.0, 1.0), "forward-right-down": (1.0, -1.0, -1.0)}
"""Sign of each sensor axis in vehicle axes (ISO 8855 x forward, y left, z up)."""

ACCEL = ("acc_x", "acc_y", "acc_z")
GYRO = ("gyro_x", "gyro_y", "gyro_z")
CHANNELS = ("speed", "steering_wheel", *ACCEL, *GYRO)
_EMPTY = {"", "nan", "NaN", "NA", "N/A", "null", "None"}


@dataclass(frozen=True)
class LogFormat:
    """How to read one log: its columns and units (the ``[recording]`` keys)."""

    columns: tuple[tuple[str, str], ...]
    """(channel, column name in the file) for each channel the log has."""
    time: str = "time"
    time_unit: str = "s"
    axes: str = "forward-left-up"
    accel_unit: str = "m/s2"
    gyro_unit: str = "rad/s"
    angle_unit: str = "deg"
    speed_unit: str = "km/h"
    steering_positive: str = "left"
    accel_range: float = 0.0
    """Full scale of the accelerometer in accel_unit (0: not known, no saturation check)."""
    gyro_range: float = 0.0
    """Full scale of the gyroscope in gyro_unit (0: not known)."""
    max_gap_s: float = 0.5


@dataclass
class Channel:
    """One channel's samples after repair: times (s from the log's start) and SI values."""

    time: np.ndarray
    value: np.ndarray
    lines: np.ndarray
    """File line of each sample (the first line of merged duplicates)."""

    def at(self, t: np.ndarray) -> np.ndarray:
        """Linear interpolation at ``t`` (s), held beyond the first and last sample."""
        return np.interp(t, self.time, self.value)

    def until(self, t: float) -> np.ndarray:
        """The samples up to ``t`` (s): a rest window at the start of the log."""
        return self.value[self.time <= t]


@dataclass
class RecordedLog:
    """A repaired log: its channels in SI units, vehicle axes for the IMU, and the notes."""

    path: Path
    channels: dict[str, Channel]
    end: float
    """s, the last time stamp (the first is 0)."""
    notes: list[str] = field(default_factory=list)


def data_lines(path: Path) -> list[int]:
    """File line numbers (1-based) of the data rows: comments and blank lines skipped, as
    pandas skips them."""
    lines = path.read_text(encoding="utf-8").splitlines()
    numbered = [i + 1 for i, line in enumerate(lines)
                if line.strip() and not line.lstrip().startswith("#")]
    return numbered[1:]


@functools.lru_cache(maxsize=8)
def _cached(path: str, mtime_ns: int, size: int, fmt: LogFormat) -> RecordedLog:
    log = _read(Path(path), fmt)
    for note in log.notes:  # once per file version and process, not at every use
        LOG.warning("%s: %s", path, note)
    return log


def read_log(path: Path, fmt: LogFormat) -> RecordedLog:
    """Read, check and repair a log (cached while the file is unchanged)."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"recording file {path} does not exist; give its path relative to "
                        "the scenario file ([recording] file)")
    stat = path.stat()
    return _cached(str(path), stat.st_mtime_ns, stat.st_size, fmt)


def _numbers(raw: pd.DataFrame, path: Path, lines: list[int], column: str) -> np.ndarray:
    """The column as floats, NaN where a cell is empty; text or inf is refused."""
    cells = raw[column].astype(str).str.strip()
    empty = cells.isin(_EMPTY)
    values = pd.to_numeric(cells.where(~empty), errors="coerce").to_numpy(float)
    bad = ~empty.to_numpy() & ~np.isfinite(values)
    if bad.any():
        i = int(np.argmax(bad))
        raise UserError(f"{path}: line {lines[i]}, column {column!r}: {cells.iloc[i]!r} is not "
                        "a finite number; correct the cell or leave it empty (no sample)")
    return values


def _read(path: Path, fmt: LogFormat) -> RecordedLog:
    raw = read_csv(path, "recording file", comment="#", dtype=str, keep_default_na=False)
    raw.columns = [str(c).strip() for c in raw.columns]
    wanted = [("time", fmt.time), *fmt.columns]
    missing = [f"{name!r} ([recording{'' if ch == 'time' else '.columns'}] {ch} = {name!r})"
               for ch, name in wanted if name not in raw.columns]
    if missing:
        raise UserError(f"{path}: no column {', '.join(missing)}; the file has "
                        f"{', '.join(map(repr, raw.columns))}. Fix the column name in the "
                        "scenario's [recording] table")
    lines = data_lines(path)
    if len(raw) < 2:
        raise UserError(f"{path}: needs at least two rows of samples")
    t = _numbers(raw, path, lines, fmt.time)
    if np.isnan(t).any():
        raise UserError(f"{path}: line {lines[int(np.argmax(np.isnan(t)))]} has no time stamp "
                        f"(column {fmt.time!r}); every row needs one")
    t = t * TIME_UNITS[fmt.time_unit]
    back = np.diff(t) < 0
    if back.any():
        i = int(np.argmax(back)) + 1
        raise UserError(f"{path}: line {lines[i]}: time goes backwards ({t[i]:.6g} s after "
                        f"{t[i - 1]:.6g} s at line {lines[i - 1]}); sort the rows by time if "
                        "they are only out of order, else cut the log there")
    frame = pd.DataFrame({ch: _numbers(raw, path, lines, name) for ch, name in fmt.columns})
    notes: list[str] = []
    _saturation(frame, fmt, notes)
    frame.insert(0, "line", np.asarray(lines[:len(raw)], dtype=float))
    frame.insert(0, "t", t - t[0])
    frame = _merge_duplicates(frame, notes)
    _jitter(frame["t"].to_numpy(), notes)
    scaled = _to_si(frame, fmt)
    end = float(frame["t"].iloc[-1])
    channels = {ch: _channel(frame, scaled[ch], ch, dict(fmt.columns)[ch], fmt, path, end,
                             notes) for ch in scaled}
    return RecordedLog(path, channels, end, notes)


def _saturation(frame: pd.DataFrame, fmt: LogFormat, notes: list[str]) -> None:
    """Samples at the full scale become no samples (their true value is beyond it)."""
    for names, full in ((ACCEL, fmt.accel_range), (GYRO, fmt.gyro_range)):
        if full <= 0:
            continue
        for ch in (c for c in names if c in frame):
            hit = np.abs(frame[ch].to_numpy()) >= full * (1.0 - 1e-6)
            if hit.any():
                frame.loc[hit, ch] = np.nan
                notes.append(f"{ch}: {int(hit.sum())} samples at the full scale {full:g} "
                             "(saturated) dropped and interpolated")


def _merge_duplicates(frame: pd.DataFrame, notes: list[str]) -> pd.DataFrame:
    dup = frame["t"].duplicated()
    if not dup.any():
        return frame
    first = int(frame.loc[dup, "line"].iloc[0])
    merged = frame.groupby("t", sort=True).agg(
        {c: ("min" if c == "line" else "mean") for c in frame.columns if c != "t"})
    notes.append(f"{int(dup.sum())} rows with a duplicated time stamp merged (mean of the "
                 f"samples at that time), the first at line {first}")
    return merged.reset_index()


def _jitter(t: np.ndarray, notes: list[str]) -> None:
    dt = np.diff(t)
    if len(dt) > 2:
        dt = dt[dt <= 1.5 * np.median(dt)]  # the jitter, not the gaps
    if len(dt) > 2:
        median, spread = float(np.median(dt)), float(np.std(dt))
        if spread > 0.02 * median:
            notes.append(f"time stamps jitter (interval {median * 1e3:.2f} ms, standard "
                         f"deviation {spread * 1e3:.2f} ms); each sample is taken at its own "
                         "time stamp")


def _to_si(frame: pd.DataFrame, fmt: LogFormat) -> dict[str, np.ndarray]:
    """SI values; IMU axes turned into vehicle axes, the steering sign into positive left."""
    signs = AXES[fmt.axes]
    out: dict[str, np.ndarray] = {}
    for ch, _ in fmt.columns:
        v = frame[ch].to_numpy(float)
        if ch in ACCEL:
            v = v * ACCEL_UNITS[fmt.accel_unit] * signs[ACCEL.index(ch)]
        elif ch in GYRO:
            v = v * GYRO_UNITS[fmt.gyro_unit] * signs[GYRO.index(ch)]
        elif ch == "steering_wheel":
            v = v * ANGLE_UNITS[fmt.angle_unit] * (1.0 if fmt.steering_positive == "left"
                                                    else -1.0)
        elif ch == "speed":
            v = v * SPEED_UNITS[fmt.speed_unit]
        out[ch] = v
    return out


def _channel(frame: pd.DataFrame, values: np.ndarray, ch: str, column: str, fmt: LogFormat,
             path: Path, end: float, notes: list[str]) -> Channel:
    """The channel's valid samples; a gap longer than max_gap_s anywhere is refused."""
    ok = np.isfinite(values)
    t, lines = frame["t"].to_numpy(), frame["line"].to_numpy().astype(int)
    if ok.sum() < 2:
        raise UserError(f"{path}: column {column!r} ({ch}) has fewer than two samples")
    tv, vv, lv = t[ok], values[ok], lines[ok]
    # The log's span counts too: a channel that starts late or stops early has a gap there.
    edges = np.concatenate(([0.0], tv, [end]))
    gaps = np.diff(edges)
    worst = int(np.argmax(gaps))
    if gaps[worst] > fmt.max_gap_s:
        where = (f"from line {lv[worst - 1]} (t = {tv[worst - 1]:.6g} s) to line {lv[worst]} "
                 f"(t = {tv[worst]:.6g} s)" if 0 < worst < len(tv)
                 else "at the start of the log" if worst == 0 else "at the end of the log")
        raise UserError(f"{path}: column {column!r} ({ch}) has a gap of {gaps[worst]:.3g} s "
                        f"{where}, longer than max_gap_s = {fmt.max_gap_s:g} s, which is the "
                        "longest gap bridged by interpolation; cut the log into parts without "
                        "the gap, or raise [recording] max_gap_s")
    inner = np.diff(tv)
    typical = float(np.median(inner))
    # A gap is a missing sample: 1.5 intervals, the interval being the 95th percentile where
    # the time stamps jitter (a CAN channel's spacing spreads over 2.5 intervals as it comes;
    # counting that spread as gaps would bury the real dropouts among hundreds).
    bridged = inner > 1.5 * max(typical, float(np.percentile(inner, 95)))
    if bridged.any():
        first, count = int(np.argmax(bridged)), int(bridged.sum())
        notes.append(f"{ch} (column {column!r}): {count} gap{'s' if count > 1 else ''} (longest "
                     f"{inner.max():.3g} s, sampling interval {typical:.3g} s) bridged by "
                     f"linear interpolation, the first between lines {lv[first]} and "
                     f"{lv[first + 1]}")
    return Channel(tv, vv, lv)
