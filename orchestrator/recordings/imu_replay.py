r"""A recorded IMU in vehicle axes: mounting tilt and gyro bias (from the rest at the start,
given, or from the drive: orchestrator.recordings.calibration), angular acceleration, roll
and pitch, the RecordedVehicle's motion table, and the comparison
of a vehicle-level replay with the recording (docs/recorded.md).

Tilt. An IMU mounted with roll phi_m and pitch theta_m in a level car at rest reads the
reaction to gravity g (-sin theta_m, cos theta_m sin phi_m, cos theta_m cos phi_m) (the body
convention of passenger_fmu.seat_motion), so the mean specific force f over the rest window
gives phi_m = atan2(f_y, f_z) and theta_m = atan2(-f_x, hypot(f_y, f_z)); the readings are
rotated into vehicle axes by R = R_z(0) R_y(theta_m) R_x(phi_m) (scipy Rotation, intrinsic
Z-Y-X). At rest the accelerometer's bias cannot be told from a tilt (both shift the mean), so
it is taken as tilt; a yaw misalignment is not observable at rest and is assumed zero. The
gyro's bias is its mean over the rest window. Without a rest window both come from the drive
(orchestrator.recordings.calibration).

The comparison of a vehicle-level replay is made in the model's band (both signals low-passed
at compare_cutoff_hz, zero phase, orchestrator.recordings.estimates.lowpass) and raw.

Angular acceleration: Savitzky-Golay derivative (scipy.signal.savgol_filter, quadratic,
window ``derivative_window_s``) of the angular velocity on the communication grid.

Roll and pitch: a complementary filter, phi' = p + (phi_ref - phi)/tau (pitch likewise): the
gyro's rate above 1/(2 pi tau), the gravity direction below it, phi_ref = atan2(f_y - U r, f_z)
and theta_ref = atan2(dU/dt - f_x, f_z) with f moved to the CG and the recorded speed U (the
steady centripetal and longitudinal accelerations taken out; 0 without a speed channel: a
level road on average). The sideslip acceleration dV/dt is not known without a vehicle model,
so phi_ref errs in transients; tau = 10 s passes 8 % of that error at 0.2 Hz and lets a
residual gyro bias of 0.03 deg/s tilt the estimate by 0.3 deg.
Discretised by the bilinear transform (scipy.signal.bilinear, lfilter). The passenger sees
the measured specific force whatever the estimate (recorded_vehicle_fmu.core).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from orchestrator.errors import UserError
from orchestrator.recordings import recorded_log as rl
from orchestrator.recordings.estimates import lowpass

#: Largest speed (m/s) and gyro scatter (rad/s, standard deviation) of a car "at rest".
REST_SPEED = 0.3
REST_GYRO_STD = 0.05


def _rest(spec: Any, log: rl.RecordedLog, ch: str) -> np.ndarray:
    return log.channels[ch].until(spec.rest_s)


def check_imu(spec: Any, log: rl.RecordedLog, source: str) -> None:
    """Refuse a rest window that is not at rest, or an accelerometer whose mean at rest is not
    gravity (a wrong unit), naming the key to fix."""
    if not spec.has_imu or not spec.rest_s > 0:
        return
    where = f"{source or 'scenario'}: [recording]"
    for ch in (*rl.ACCEL, *rl.GYRO):
        if len(_rest(spec, log, ch)) < 10:
            raise UserError(f"{where} rest_s = {spec.rest_s:g} s holds fewer than 10 samples "
                            f"of {ch}; lengthen it, or give tilt = [roll_deg, pitch_deg] and "
                            "rest_s = 0")
    if "speed" in log.channels and _rest(spec, log, "speed").max() > REST_SPEED:
        raise UserError(f"{where} the car moves within rest_s = {spec.rest_s:g} s (speed up to "
                        f"{_rest(spec, log, 'speed').max():.2f} m/s); set rest_s to the time "
                        "it stands at the start, or give tilt and rest_s = 0")
    for ch in rl.GYRO:
        if np.std(_rest(spec, log, ch)) > REST_GYRO_STD:
            raise UserError(f"{where} {ch} scatters by {np.std(_rest(spec, log, ch)):.3f} rad/s "
                            f"within rest_s = {spec.rest_s:g} s: the car is not at rest there; "
                            "shorten rest_s, or give tilt and rest_s = 0")
    g = float(np.linalg.norm([_rest(spec, log, ch).mean() for ch in rl.ACCEL]))
    if abs(g / rl.STANDARD_GRAVITY - 1.0) > 0.1:
        raise UserError(f"{where} the accelerometer reads {g:.4g} m/s2 at rest, "
                        f"not gravity ({rl.STANDARD_GRAVITY} m/s2); is accel_unit = "
                        f"{spec.format.accel_unit!r} right?")


def mounting(spec: Any, log: rl.RecordedLog) -> tuple[Any, np.ndarray, tuple[float, float]]:
    """(Rotation sensor -> vehicle axes, gyro bias rad/s in sensor axes, tilt (roll, pitch)
    in deg)."""
    from scipy.spatial.transform import Rotation

    cal = spec.calibration()  # given, from the rest window, or from the drive
    roll, pitch = (math.radians(a.value) for a in cal.tilt)
    bias = np.array([b.value for b in cal.bias])
    rot = Rotation.from_euler("ZYX", [0.0, pitch, roll])
    return rot, bias, (math.degrees(roll), math.degrees(pitch))


def body_imu(spec: Any, log: rl.RecordedLog, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(specific force (n, 3) m/s^2, angular velocity (n, 3) rad/s) in vehicle axes at
    ``times``: each channel interpolated linearly, bias removed, tilt undone."""
    rot, bias, _ = mounting(spec, log)
    f = np.column_stack([log.channels[ch].at(times) for ch in rl.ACCEL])
    w = np.column_stack([log.channels[ch].at(times) for ch in rl.GYRO]) - bias
    return rot.apply(f), rot.apply(w)


def derivative(y: np.ndarray, h: float, window_s: float) -> np.ndarray:
    """dy/dt on a grid of step h: Savitzky-Golay, quadratic, about window_s wide (>= 3
    samples, central differences at 3)."""
    from scipy.signal import savgol_filter

    n = len(y)
    length = max(3, int(round(window_s / h)) // 2 * 2 + 1)
    length = min(length, n if n % 2 else n - 1)
    if length < 3:
        return np.zeros_like(y)
    return savgol_filter(y, length, 2, deriv=1, delta=h, axis=0, mode="interp")


def attitude(f: np.ndarray, w: np.ndarray, speed: np.ndarray | None, h: float,
             tau: float) -> tuple[np.ndarray, np.ndarray]:
    """(roll, pitch) in rad on the grid from the specific force at the CG ``f`` and the
    angular velocity ``w``: the complementary filter of the module docstring."""
    from scipy.signal import bilinear, lfilter, lfilter_zi

    if speed is not None:
        ay, ax = speed * w[:, 2], derivative(speed, h, 0.5)
    else:
        ay = ax = np.zeros(len(f))
    refs = (np.arctan2(f[:, 1] - ay, f[:, 2]), np.arctan2(ax - f[:, 0], f[:, 2]))
    b, a = bilinear([1.0], [1.0, 1.0 / tau], fs=1.0 / h)
    out = []
    for rate, ref in zip((w[:, 0], w[:, 1]), refs):
        u = rate + ref / tau
        y, _ = lfilter(b, a, u, zi=lfilter_zi(b, a) * u[0])
        out.append(y)
    return out[0], out[1]


def motion_table(spec: Any, log: rl.RecordedLog, duration: float, h: float) -> Any:
    """The RecordedVehicle's motion table on the grid k h, 0 <= k h <= duration."""
    from recorded_vehicle_fmu.core import MotionTable

    times = np.arange(int(round(duration / h)) + 1) * h
    from recorded_vehicle_fmu.core import transfer

    f, w = body_imu(spec, log, times)
    dw = derivative(w, h, spec.derivative_window_s)
    speed = spec.calibration().speed_at(times) if "speed" in log.channels else None
    f_cg = transfer(f, w, dw, -np.asarray(spec.sensor_position))
    roll, pitch = attitude(f_cg, w, speed, h, spec.attitude_time_constant_s)
    return MotionTable(np.column_stack([
        times, f, w, dw, roll, pitch, speed if speed is not None else np.zeros(len(times))]))


def mounting_summary(spec: Any, log: rl.RecordedLog) -> dict[str, Any]:
    """The tilt and gyro bias used, and the repair notes, for summary.json."""
    out: dict[str, Any] = {"recording_mode": spec.mode, "recording_notes": list(log.notes)}
    summary = spec.calibration().summary()
    if not spec.has_imu:
        summary = {k: v for k, v in summary.items() if "tilt" not in k and "bias" not in k}
    out.update(summary)
    return out


COMPARED = (("yaw_rate", "rad/s"), ("roll_rate", "rad/s"), ("lat_acc", "m/s2"),
            ("long_acc", "m/s2"))
"""Channels of a vehicle-level replay compared with the IMU: rates, and the specific force at
the sensor (lat_acc = y, long_acc = x: what the accelerometer reads, gravity included)."""


def _column(df: pd.DataFrame, name: str) -> np.ndarray:
    return df[name if name in df else f"vehicle.{name}"].to_numpy()


def model_at_sensor(df: pd.DataFrame, r: np.ndarray, g: float) -> tuple[np.ndarray, np.ndarray]:
    """(specific force, angular velocity) the vehicle model gives at the sensor r (m from the
    CG): the CG's acceleration plus gravity, moved by the rigid lever arm."""
    from recorded_vehicle_fmu.core import gravity_body, transfer

    a_cg = np.column_stack([_column(df, n) for n in ("long_acc", "lat_acc", "heave_acc")])
    w = np.column_stack([_column(df, n) for n in ("roll_rate", "pitch_rate", "yaw_rate")])
    alpha = np.column_stack([_column(df, n) for n in ("roll_acc", "pitch_acc", "yaw_acc")])
    f = transfer(a_cg + gravity_body(_column(df, "roll"), _column(df, "pitch"), g), w, alpha, r)
    return f, w


def compare(df: pd.DataFrame, scenario: Any) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Correlation and RMS error of the replayed against the recorded channels
    (summary keys ``replay_<channel>_corr``, ``_rms_error``, ``_rms``) and the recorded and
    replayed columns for the time series."""
    spec = scenario.recording
    log = spec.log()
    t = df["time"].to_numpy()
    f_rec, w_rec = body_imu(spec, log, t)
    f_mod, w_mod = model_at_sensor(df, np.asarray(spec.sensor_position),
                                   scenario.vehicle_params().gravity)
    pairs = {"yaw_rate": (w_rec[:, 2], w_mod[:, 2]), "roll_rate": (w_rec[:, 0], w_mod[:, 0]),
             "lat_acc": (f_rec[:, 1], f_mod[:, 1]), "long_acc": (f_rec[:, 0], f_mod[:, 0])}
    summary: dict[str, float] = {"replay_compare_cutoff_hz": spec.compare_cutoff_hz}
    columns: dict[str, np.ndarray] = {}
    h = float(np.median(np.diff(t)))
    for name, (rec, mod) in pairs.items():
        summary.update(_figures(f"replay_{name}_raw", rec, mod))
        band = [lowpass(y, h, spec.compare_cutoff_hz) for y in (rec, mod)]
        summary.update(_figures(f"replay_{name}", *band))
        columns[f"recorded.{name}"], columns[f"replayed.{name}"] = rec, mod
    return summary, columns


def _figures(prefix: str, rec: np.ndarray, mod: np.ndarray) -> dict[str, float]:
    """Pearson correlation, RMS error and the recording's RMS (for scale)."""
    err = mod - rec
    spread = np.std(rec) * np.std(mod)
    return {f"{prefix}_corr": (float(np.corrcoef(rec, mod)[0, 1]) if spread > 0
                               else float("nan")),
            f"{prefix}_rms_error": float(np.sqrt(np.mean(err * err))),
            f"{prefix}_rms": float(np.sqrt(np.mean(rec * rec)))}


def summary_lines(summary: dict[str, Any]) -> list[str]:
    """The calibration of a recording and the comparison of a vehicle-level replay, in the
    model's band and raw, one line per channel (for the CLI)."""
    lines = calibration_lines(summary)
    band = summary.get("replay_compare_cutoff_hz")
    for name, unit in COMPARED:
        if f"replay_{name}_corr" in summary:
            s = {k: summary[f"replay_{name}{k}"] for k in
                 ("_corr", "_rms_error", "_rms", "_raw_corr", "_raw_rms_error", "_raw_rms")}
            lines.append(f"  replay vs recording, {name}: below {band:g} Hz correlation "
                         f"{s['_corr']:.4f}, RMS error {s['_rms_error']:.4g} {unit} (recorded "
                         f"{s['_rms']:.4g}); raw {s['_raw_corr']:.4f}, {s['_raw_rms_error']:.4g}"
                         f" {unit} (recorded {s['_raw_rms']:.4g})")
    return lines


def _pm(value: float, se: float | None, fmt: str) -> str:
    return f"{value:{fmt}}" + (f" +- {se:{fmt}}" if se is not None else "")


def calibration_lines(s: dict[str, Any]) -> list[str]:
    """The estimates (or given values) of orchestrator.recordings.calibration."""
    if "recording_can_lag_s" not in s:
        return []
    lag = _pm(s["recording_can_lag_s"], s["recording_can_lag_se_s"], ".3f")
    lines = [f"  recording: CAN lag {lag} s "
             f"({s['recording_can_lag_method']}"
             + (f", peak correlation {s['recording_can_lag_corr']:.3f})"
                if s.get("recording_can_lag_corr") is not None else ")")
             + f"; speed smoothing removed {s['recording_speed_smoothing_rms_m_s']:.3g} m/s rms"]
    if s.get("recording_steering_ratio_method") != "none":
        ratio = _pm(s["recording_steering_ratio"], s["recording_steering_ratio_se"], ".3f")
        offset = _pm(s["recording_steering_offset_deg"], s["recording_steering_offset_se_deg"],
                     ".3f")
        lines.append(f"  recording: steering ratio {ratio} "
                     f"({s['recording_steering_ratio_method']}), hand-wheel offset {offset} deg "
                     f"({s['recording_steering_offset_method']})")
    if "recording_tilt_roll_deg" in s:
        se = s["recording_tilt_se_deg"]
        bias = s["recording_gyro_bias_deg_s"]
        bse = s["recording_gyro_bias_se_deg_s"]
        lines.append(f"  recording: tilt roll {_pm(s['recording_tilt_roll_deg'], se[0], '.3f')}, "
                     f"pitch {_pm(s['recording_tilt_pitch_deg'], se[1], '.3f')} deg "
                     f"({s['recording_tilt_method']}); gyro bias "
                     + ", ".join(_pm(b, e, ".4f") for b, e in zip(bias, bse))
                     + f" deg/s ({'/'.join(s['recording_gyro_bias_method'])})")
    return lines
