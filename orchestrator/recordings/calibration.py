r"""What a recorded drive from a production car needs before it can be replayed, estimated
from the log itself when not given (docs/recorded.md, "Logs from production cars"):

1. the CAN speed smoothed (``speed_cutoff_hz``): a CAN speed at ~80 Hz with 0.05 m/s of noise
   and irregular time stamps turns, through a spline through its samples, into accelerations
   of tens of m/s^2;
2. the lag of the CAN channels behind the IMU (``can_lag_s``): cross-correlation within
   +-MAX_LAG_S of dU/dt with the fore-aft specific force and of the single-track model's yaw
   rate with the gyro's, band-passed;
3. the gyro's bias (``gyro_bias``) without a rest at the start: roll and pitch gyros the mean
   over the drive (roll and pitch angles are bounded: a 1 deg change over 60 s is a mean of
   0.017 deg/s), the yaw gyro the intercept of the steering fit (4.);
4. the hand-wheel offset and the steering ratio (``steering_offset``, ``steering_ratio``): the
   least-squares fit, in the comparison band, of the gyro's yaw rate by the single-track
   model's driven by the recorded speed and (hand-wheel - offset) / ratio. A gyro bias and a
   hand-wheel offset both shift the yaw rate, but a bias by the same amount at every speed,
   an offset by an amount that grows with the speed (r = U delta / (L + K U^2)): the fit tells
   them apart where the speed varies (where it does not, only their sum matters to a replay);
5. the mounting tilt (``tilt = "auto"``): the mean specific force over the drive less the
   mean kinematic acceleration from the log, dU/dt fore-aft and U r lateral (the sideslip's
   dV/dt and the lever arm's centripetal terms average out or are below 0.01 m/s^2 on a
   road), taken as the reaction to gravity of a level car: a mean road grade or bank over the
   drive is the same reading and cannot be told from a tilt.

Each estimate comes with its uncertainty (orchestrator.recordings.estimates: 5 s blocks) and is
refused, naming the key to give by hand, when it is outside what a car can have.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.recordings import estimates as est
from orchestrator.recordings import recorded_log as rl

FIT_STEP = 0.02
"""s, the uniform grid of the estimates: 25 samples a period of the 2 Hz comparison band."""
MAX_LAG_S = 0.5
"""s, the largest CAN lag looked for or accepted: CAN frames reach a logger within tens of
milliseconds; a larger offset is two clocks, to be aligned in the file."""
MIN_LAG_CORR = 0.3
"""Below this peak correlation the lag estimate is noise (a straight drive at constant speed):
refused, asking for can_lag_s."""
RATIO_BOUNDS = (8.0, 30.0)
"""Hand-wheel / road-wheel ratios of road vehicles: about 12-20 for cars, up to ~25-30 for
trucks without power steering; outside, the fit has found something else (a wrong sign, a
wrong angle_unit, no steering)."""
MAX_OFFSET_DEG = 15.0
"""deg, the largest hand-wheel offset accepted: a misaligned wheel or sensor is a few degrees."""
MAX_TILT_DEG = 20.0
"""deg, the largest mounting tilt accepted from the drive's mean (a phone in a cradle can be
tilted, but beyond this the axes or accel_unit are more likely wrong)."""
DEFAULT_SPEED_CUTOFF_HZ = 0.7
"""Hz, the speed's smoothing (docs/recorded.md: on the comma2k19 log the smoothed dU/dt
correlates best with the accelerometer's fore-aft specific force at 0.5 Hz; a driver's
speed changes last seconds, and the car's longitudinal actuators (tau_ax = 0.2 s) pass little
above 0.8 Hz)."""


@dataclass(frozen=True)
class Estimate:
    """One calibration value, its standard error (nan if given or not estimable) and how it
    was found: "given", "rest", "auto" or "none" (not estimable, 0)."""

    value: float
    se: float = math.nan
    method: str = "given"


@dataclass(frozen=True, eq=False)
class Calibration:
    """The replay's calibration: CAN lag, smoothed speed, steering, gyro bias, tilt."""

    lag: Estimate
    lag_corr: float
    lag_parts: tuple[tuple[str, float, float], ...]
    speed_t: np.ndarray | None
    """s on the IMU's clock (CAN times less the lag): the speed profile's samples."""
    speed_v: np.ndarray | None
    speed_smoothing_rms: float
    offset: Estimate
    """rad of hand wheel, positive left."""
    ratio: Estimate
    steering_fit_rms: float
    tilt: tuple[Estimate, Estimate]
    """deg, roll and pitch of the sensor in the car."""
    bias: tuple[Estimate, Estimate, Estimate]
    """rad/s, the gyro's bias in sensor axes."""
    notes: tuple[str, ...] = field(default=())

    def speed_at(self, t: np.ndarray) -> np.ndarray:
        return np.interp(t, self.speed_t, self.speed_v)

    def summary(self) -> dict[str, Any]:
        """The estimates for summary.json (units in the names)."""
        out: dict[str, Any] = {
            "recording_tilt_roll_deg": self.tilt[0].value,
            "recording_tilt_pitch_deg": self.tilt[1].value,
            "recording_tilt_se_deg": [self.tilt[0].se, self.tilt[1].se],
            "recording_tilt_method": self.tilt[0].method,
            "recording_gyro_bias_deg_s": [math.degrees(b.value) for b in self.bias],
            "recording_gyro_bias_se_deg_s": [math.degrees(b.se) for b in self.bias],
            "recording_gyro_bias_method": [b.method for b in self.bias],
            "recording_can_lag_s": self.lag.value,
            "recording_can_lag_se_s": self.lag.se,
            "recording_can_lag_method": self.lag.method,
            "recording_can_lag_corr": self.lag_corr,
            "recording_can_lag_parts": {n: {"lag_s": lag, "corr": c}
                                        for n, lag, c in self.lag_parts},
            "recording_speed_smoothing_rms_m_s": self.speed_smoothing_rms,
            "recording_steering_offset_deg": math.degrees(self.offset.value),
            "recording_steering_offset_se_deg": math.degrees(self.offset.se),
            "recording_steering_offset_method": self.offset.method,
            "recording_steering_ratio": self.ratio.value,
            "recording_steering_ratio_se": self.ratio.se,
            "recording_steering_ratio_method": self.ratio.method,
            "recording_steering_fit_rms_rad_s": self.steering_fit_rms,
            "recording_calibration_notes": list(self.notes),
        }
        return {k: _finite(v) for k, v in out.items()}


def _finite(v: Any) -> Any:
    """NaN (not estimated) as None, for JSON."""
    if isinstance(v, list):
        return [_finite(x) for x in v]
    return None if isinstance(v, float) and not math.isfinite(v) else v


def calibrate(spec: Any) -> Calibration:
    """The calibration of a RecordingSpec (cached while the log file is unchanged); refuses
    an estimate outside plausible bounds (UserError naming the key)."""
    stat = spec.path.stat()
    return _calibrate(spec, stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=8)
def _calibrate(spec: Any, mtime_ns: int, size: int) -> Calibration:
    return _Calibrator(spec).run()


def _err(spec: Any, key: str, text: str) -> UserError:
    return UserError(f"{spec.source or spec.path}: [recording] {key}: {text}")


class _Calibrator:
    """The steps of the module docstring, in order (each needs the ones before)."""

    def __init__(self, spec: Any) -> None:
        from vehicle_fmu.params import VehicleParams

        self.spec = spec
        self.log = spec.log()
        self.ch = self.log.channels
        self.notes: list[str] = []
        self.grid = np.arange(int(self.log.end / FIT_STEP) + 1) * FIT_STEP
        self.block = est.blocks(self.grid)
        self.model = est.SingleTrack.of(VehicleParams(**dict(spec.vehicle)))
        self.imu = spec.has_imu
        self.steer = "steering_wheel" in self.ch
        self.speed = "speed" in self.ch

    def run(self) -> Calibration:
        speed_t, speed_v, smoothing_rms, self.speed_fn = self._speed()
        lag, corr, parts = self._lag()
        self.lag = lag.value
        if speed_t is not None:
            speed_t = speed_t - self.lag
        known = self._known_bias()
        ratio, offset, bias_z, fit_rms = self._steering(known)
        bias = known or self._bias_auto(bias_z)
        tilt = self._tilt(bias)
        return Calibration(lag, corr, parts, speed_t, speed_v, smoothing_rms, offset, ratio,
                           fit_rms, tilt, bias, tuple(self.notes))

    # -- 1. speed ---------------------------------------------------------------------------
    def _speed(self) -> tuple[Any, Any, float, Any]:
        if not self.speed:
            return None, None, 0.0, None
        c = self.ch["speed"]
        cutoff = self.spec.speed_cutoff_hz
        if cutoff <= 0:
            return c.time, c.value, 0.0, lambda t: np.interp(t, c.time, c.value)
        spline = est.smoother(c.time, c.value, cutoff)
        rms = float(np.sqrt(np.mean((c.value - spline(c.time)) ** 2)))
        step = max(float(np.median(np.diff(c.time))), 1.0 / (40.0 * cutoff))
        t = np.linspace(c.time[0], c.time[-1], int((c.time[-1] - c.time[0]) / step) + 1)
        return t, spline(t), rms, spline

    def _lag_speed_fn(self) -> Any:
        """The speed as a smooth function for dU/dt (the speed's own cut-off, or the default
        when smoothing is off: the raw samples' derivative is noise)."""
        if self.spec.speed_cutoff_hz > 0:
            return self.speed_fn
        c = self.ch["speed"]
        return est.smoother(c.time, c.value, DEFAULT_SPEED_CUTOFF_HZ)

    # -- 2. lag -----------------------------------------------------------------------------
    def _lag(self) -> tuple[Estimate, float, tuple[tuple[str, float, float], ...]]:
        spec = self.spec
        if spec.can_lag_s is not None:
            return Estimate(spec.can_lag_s), math.nan, ()
        if not self.imu or not (self.speed or self.steer):
            return Estimate(0.0, method="none"), math.nan, ()
        g, h = self.grid, FIT_STEP
        curves: list[tuple[str, np.ndarray]] = []
        if self.speed:
            fn = self._lag_speed_fn()
            band = spec.speed_cutoff_hz or DEFAULT_SPEED_CUTOFF_HZ
            curves.append(("speed", est.cross_lag(
                est.bandpass(self.ch["acc_x"].at(g), h, band),
                est.bandpass(fn.derivative()(g), h, band), h, MAX_LAG_S)))
        if self.steer and self.speed:
            wheel = self.ch["steering_wheel"].at(g)
            r = est.yaw_response(self.model, self.speed_fn(g), wheel, h)[:, 0]
            band = spec.compare_cutoff_hz
            curves.append(("steering", est.cross_lag(
                est.bandpass(self.ch["gyro_z"].at(g), h, band), est.bandpass(r, h, band), h,
                MAX_LAG_S)))
        peaks = [(n, est.peak(c, h)) for n, c in curves]
        parts = tuple((n, p.lag, p.corr) for n, p in peaks)
        best = est.peak(np.mean([c for _, c in curves], axis=0), h)
        if best.corr < MIN_LAG_CORR:
            raise _err(spec, "can_lag_s", f"cannot be estimated: the CAN and IMU channels "
                       f"correlate by {best.corr:.2f} at most (< {MIN_LAG_CORR}), too little "
                       "speed and steering change in the drive (or wrong axes); give can_lag_s"
                       " (s, CAN behind IMU; 0 if the logger stamps both on one clock)")
        if abs(best.lag) >= MAX_LAG_S - 1.5 * h:
            raise _err(spec, "can_lag_s", f"the cross-correlation of the CAN and IMU channels "
                       f"peaks at the edge of +-{MAX_LAG_S:g} s ({best.lag:+.3f} s): their "
                       "clocks differ by more than a CAN delay; align the time columns in the "
                       "file, or give can_lag_s (s, CAN behind IMU)")
        lags = [lag for _, lag, _ in parts]
        se = float(np.std(lags, ddof=1) / math.sqrt(len(lags))) if len(lags) > 1 else math.nan
        return Estimate(best.lag, se, "auto"), best.corr, parts

    # -- 3./4. steering fit -----------------------------------------------------------------
    def _steering(self, known: tuple[Estimate, ...] | None
                  ) -> tuple[Estimate, Estimate, Estimate | None, float]:
        """(ratio, offset, the yaw gyro's bias when fitted, the fit's rms residual); with the
        gyro bias ``known`` (given or from the rest) the fit holds it."""
        spec = self.spec
        ratio = Estimate(spec.steering_ratio) if spec.steering_ratio else None
        offset = Estimate(spec.steering_offset) if spec.steering_offset is not None else None
        bias_known = known is not None
        can_fit = self.imu and self.steer and self.speed
        # A motion replay needs the fit only for the yaw gyro's bias.
        needless = bias_known and (self.spec.mode == "motion" or (ratio and offset))
        if not can_fit or needless:
            return (ratio or Estimate(0.0, method="none"),
                    offset or Estimate(0.0, method="none"), None, math.nan)
        fit = _SteeringFit(self, ratio, offset, known[2].value if known else None)
        n, s0, b = fit.solve(np.ones(len(self.grid), bool))
        se = est.jackknife(fit.solve, self.block)
        ratio = ratio or self._bounded_ratio(Estimate(n, se[0], "auto"))
        offset = offset or self._bounded_offset(Estimate(s0, se[1], "auto"))
        bias_z = None if bias_known else Estimate(b, se[2], "auto")
        return ratio, offset, bias_z, fit.rms(n, s0, b)

    def _bounded_ratio(self, ratio: Estimate) -> Estimate:
        lo, hi = RATIO_BOUNDS
        if not lo <= ratio.value <= hi:
            raise _err(self.spec, "steering_ratio", f"the fit of the gyro's yaw rate gives "
                       f"{ratio.value:.3g}, outside {lo:g}-{hi:g} for a road vehicle: is "
                       "steering_positive or angle_unit right? Else give steering_ratio (the "
                       "car's, about 14-18)")
        return ratio

    def _bounded_offset(self, offset: Estimate) -> Estimate:
        if abs(math.degrees(offset.value)) > MAX_OFFSET_DEG:
            raise _err(self.spec, "steering_offset", f"the fit gives "
                       f"{math.degrees(offset.value):.1f} deg of hand wheel where the car drives "
                       f"straight, beyond +-{MAX_OFFSET_DEG:g} deg; give steering_offset (in "
                       "angle_unit; 0 if the sensor is zeroed)")
        return offset

    # -- 3. bias ----------------------------------------------------------------------------
    def _known_bias(self) -> tuple[Estimate, Estimate, Estimate] | None:
        """The gyro bias given, from the rest window, or (no IMU) none; None: from the drive."""
        spec = self.spec
        if spec.gyro_bias is not None:
            return tuple(Estimate(b) for b in spec.gyro_bias)
        if not self.imu:
            return (Estimate(0.0, method="none"),) * 3
        if spec.bias_method == "rest":
            rest = [self.ch[c].until(spec.rest_s) for c in rl.GYRO]
            return tuple(Estimate(float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v))),
                                  "rest") for v in rest)
        return None

    def _bias_auto(self, bias_z: Estimate | None) -> tuple[Estimate, Estimate, Estimate]:
        """From the drive: roll and pitch gyros their mean, yaw the steering fit's."""
        xy = [self.ch[c].at(self.grid) for c in rl.GYRO[:2]]
        out = [Estimate(float(v.mean()), est.block_mean_se(v, self.block), "auto") for v in xy]
        if bias_z is None:
            self.notes.append("gyro_z bias not removed: it is estimated from the steering fit, "
                              "which needs the speed and steering_wheel columns")
            bias_z = Estimate(0.0, method="none")
        return out[0], out[1], bias_z

    # -- 5. tilt ----------------------------------------------------------------------------
    def _tilt(self, bias: tuple[Estimate, ...]) -> tuple[Estimate, Estimate]:
        spec = self.spec
        if spec.tilt is not None or not self.imu:
            roll, pitch = spec.tilt if spec.tilt is not None else (0.0, 0.0)
            return Estimate(roll), Estimate(pitch)
        if spec.tilt_method == "rest":
            f = [self.ch[c].until(spec.rest_s).mean() for c in rl.ACCEL]
            roll, pitch = est.gravity_direction(np.array(f))
            return Estimate(math.degrees(roll), method="rest"), Estimate(math.degrees(pitch),
                                                                         method="rest")
        return self._tilt_auto(bias)

    def _tilt_auto(self, bias: tuple[Estimate, ...]) -> tuple[Estimate, Estimate]:
        from scipy.spatial.transform import Rotation

        g = self.grid
        f = np.column_stack([self.ch[c].at(g) for c in rl.ACCEL])
        kin = np.zeros_like(f)
        if self.speed:
            u = self.speed_fn(g + self.lag)
            dudt = (self.speed_fn.derivative()(g + self.lag) if hasattr(self.speed_fn, "derivative")
                    else np.gradient(u, FIT_STEP))
            kin[:, 0] = dudt
            kin[:, 1] = u * (self.ch["gyro_z"].at(g) - bias[2].value)
        else:
            self.notes.append("tilt from the mean specific force alone (no speed column): the "
                              "drive's mean acceleration is taken as 0")

        def angles(mask: np.ndarray) -> tuple[float, float]:
            rot = Rotation.identity()
            for _ in range(3):  # the kinematic acceleration is in vehicle axes: rotate it
                roll, pitch = est.gravity_direction(
                    f[mask].mean(axis=0) - rot.inv().apply(kin[mask].mean(axis=0)))
                rot = Rotation.from_euler("ZYX", [0.0, pitch, roll])
            return math.degrees(roll), math.degrees(pitch)

        roll, pitch = angles(np.ones(len(g), bool))
        per_block = np.array([angles(self.block == b) for b in np.unique(self.block)])
        se = per_block.std(axis=0, ddof=1) / math.sqrt(len(per_block))
        for name, value in (("roll", roll), ("pitch", pitch)):
            if abs(value) > MAX_TILT_DEG:
                raise _err(self.spec, "tilt", f"the drive's mean specific force gives a "
                           f"{name} of {value:.1f} deg, beyond +-{MAX_TILT_DEG:g} deg: are axes "
                           "and accel_unit right? Else give tilt = [roll_deg, pitch_deg]")
        return Estimate(roll, float(se[0]), "auto"), Estimate(pitch, float(se[1]), "auto")


class _SteeringFit:
    """The least-squares fit of the gyro's yaw rate (sensor z, in the comparison band) by
    b + (R[wheel] - offset R[1]) / ratio over the samples at >= MIN_FIT_SPEED; the given
    values fixed, the others fitted (estimates module docstring)."""

    def __init__(self, cal: _Calibrator, ratio: Estimate | None, offset: Estimate | None,
                 known_bias: float | None) -> None:
        g, h, spec = cal.grid, FIT_STEP, cal.spec
        u = cal.speed_fn(g + cal.lag)
        wheel = cal.ch["steering_wheel"].at(g + cal.lag)
        resp = est.yaw_response(cal.model, u, np.column_stack([wheel, np.ones(len(g))]), h)
        fc = spec.compare_cutoff_hz
        self.r_wheel, self.r_one = est.lowpass(resp[:, 0], h, fc), est.lowpass(resp[:, 1], h, fc)
        self.y = est.lowpass(cal.ch["gyro_z"].at(g), h, fc) - (known_bias or 0.0)
        self.fit_bias = known_bias is None
        self.ratio, self.offset = ratio, offset
        self.ok = u >= est.MIN_FIT_SPEED

    def solve(self, mask: np.ndarray) -> tuple[float, float, float]:
        """(ratio, offset rad, yaw bias rad/s; the given ones as given, 0 bias if known)."""
        mask = mask & self.ok
        y, rw, r1 = self.y, self.r_wheel, self.r_one
        cols: list[np.ndarray] = [np.ones(len(y))] if self.fit_bias else []
        if self.ratio is None and self.offset is None:
            c = est.least_squares(y, np.column_stack([*cols, rw, r1]), mask)
            n = 1.0 / c[-2]
            s0 = -c[-1] * n
        elif self.ratio is None:
            s0 = self.offset.value
            c = est.least_squares(y, np.column_stack([*cols, rw - s0 * r1]), mask)
            n = 1.0 / c[-1]
        elif self.offset is None:
            n = self.ratio.value
            c = est.least_squares(y - rw / n, np.column_stack([*cols, r1]), mask)
            s0 = -c[-1] * n
        else:
            n, s0 = self.ratio.value, self.offset.value
            c = est.least_squares(y - (rw - s0 * r1) / n, np.column_stack(cols), mask)
        return n, s0, float(c[0]) if self.fit_bias else 0.0

    def rms(self, n: float, s0: float, b: float) -> float:
        err = (self.y - b - (self.r_wheel - s0 * self.r_one) / n)[self.ok]
        return float(np.sqrt(np.mean(err * err)))
