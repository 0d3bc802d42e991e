r"""Estimators for recorded drives from production cars (docs/recorded.md): pure functions on
arrays, used by orchestrator.recordings.calibration.

Smoothing. A cubic smoothing spline (scipy.interpolate.make_smoothing_spline) minimises
sum (y_i - s(t_i))^2 + lam * integral s''(t)^2 dt. For samples dt apart the sum is the
integral / dt, so in frequency the fit is s = y / (1 + lam dt w^4): with
lam = 1 / (dt (2 pi f_c)^4) the gain is 1 / (1 + (f / f_c)^4), one half at f_c, the magnitude
of a second-order Butterworth filter run forwards and backwards (filtfilt) at f_c: zero phase,
and it takes irregular time stamps as they come (no resampling; dt is their mean interval).

Bicycle model. The linear single-track model of vehicle_fmu.bicycle, driven by the recorded
speed U(t) (time-varying, so A(U) changes along the drive) and a road-wheel angle, discretised
by the trapezoidal rule (A-stable: the lateral mode of -(C_af + C_ar) / (m U), -28 1/s at
8 m/s, needs no smaller step). It is linear in the road-wheel angle, so the yaw rate of
(hand-wheel - offset) / ratio is (R[hand-wheel] - offset R[1]) / ratio, with R[x] the model's
yaw rate for the road-wheel angle x: ratio and offset are least-squares coefficients.

Uncertainties. The residuals of a drive are correlated over seconds (the filters, the road),
so the textbook least-squares errors would be too small; every uncertainty here comes from
BLOCK_S = 5 s blocks: the standard error of a mean is the spread of the block means over
sqrt(number of blocks), and that of a fitted coefficient the delete-one-block jackknife
(Efron & Tibshirani 1993, ch. 11; Kunsch 1989 for blocks of a dependent series).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

BLOCK_S = 5.0
"""s, the block length of the uncertainties: longer than the correlation of a drive's
residuals (the 2 Hz comparison band, a second or two of a manoeuvre), short enough for 12
blocks in a 1-minute log."""
MIN_FIT_SPEED = 5.0
"""m/s, below it a sample is left out of the steering fit: the single-track model's
1/U terms grow without bound and at walking pace the yaw rate is all tyre scrub and noise."""
HIGH_PASS_HZ = 0.05
"""Hz, the lower edge of the band of the lag estimate: slower than any manoeuvre (20 s), fast
enough to take out the drift of a bias, a road grade and the offset's yaw rate."""


def smoother(t: np.ndarray, y: np.ndarray, cutoff_hz: float) -> Callable:
    """The smoothing spline of the module docstring through (t, y), gain 1/2 at cutoff_hz;
    a scipy BSpline (callable, ``.derivative()``)."""
    from scipy.interpolate import make_smoothing_spline

    dt = float(np.mean(np.diff(t)))
    lam = 1.0 / (dt * (2.0 * math.pi * cutoff_hz) ** 4)
    return make_smoothing_spline(t, y, lam=lam)


def lowpass(y: np.ndarray, h: float, cutoff_hz: float) -> np.ndarray:
    """y on a uniform grid of step h (s), low-passed at cutoff_hz (zero phase, see
    :func:`smoother`); columns of a 2-D array each."""
    t = np.arange(len(y)) * h
    if y.ndim == 1:
        return smoother(t, y, cutoff_hz)(t)
    return np.column_stack([smoother(t, col, cutoff_hz)(t) for col in y.T])


def bandpass(y: np.ndarray, h: float, high_hz: float) -> np.ndarray:
    """Between HIGH_PASS_HZ and high_hz: the low-pass at high_hz less that at HIGH_PASS_HZ."""
    return lowpass(y, h, high_hz) - lowpass(y, h, HIGH_PASS_HZ)


@dataclass(frozen=True)
class SingleTrack:
    """The linear single-track model's coefficients (vehicle_fmu.bicycle.state_space):
    A(U) = P / U + [[0, -U], [0, 0]], B constant."""

    p: np.ndarray
    b: np.ndarray

    @staticmethod
    def of(params: object) -> SingleTrack:
        from vehicle_fmu.bicycle import axle_cornering_stiffness

        c_af, c_ar = axle_cornering_stiffness(params)
        m, jz, a, b = params.m_total, params.j_z, params.a, params.b
        p = np.array([[-(c_af + c_ar) / m, (b * c_ar - a * c_af) / m],
                      [(b * c_ar - a * c_af) / jz, -(a * a * c_af + b * b * c_ar) / jz]])
        return SingleTrack(p, np.array([c_af / m, a * c_af / jz]))

    def a(self, u: np.ndarray) -> np.ndarray:
        """A(U) for each speed, (n, 2, 2)."""
        out = self.p[None, :, :] / u[:, None, None]
        out[:, 0, 1] -= u
        return out


def yaw_response(model: SingleTrack, speed: np.ndarray, delta: np.ndarray,
                 h: float) -> np.ndarray:
    """The model's yaw rate (rad/s) on a uniform grid for road-wheel angles ``delta``
    ((n,) or (n, k): k inputs at once), speed (m/s) clamped to >= 2 m/s, starting in the
    steady state of the first sample."""
    delta = delta.reshape(len(delta), -1)
    u = np.maximum(speed, 2.0)
    a = model.a(u)
    eye = np.eye(2)[None]
    left = np.linalg.inv(eye - 0.5 * h * a)
    right = eye + 0.5 * h * a
    x = -np.linalg.solve(a[0], np.outer(model.b, delta[0]))
    out = np.empty_like(delta)
    out[0] = x[1]
    hb = 0.5 * h * model.b[:, None]
    for k in range(len(u) - 1):
        x = left[k + 1] @ (right[k] @ x + hb * (delta[k] + delta[k + 1]))
        out[k + 1] = x[1]
    return out


@dataclass(frozen=True)
class Lag:
    """A time lag (s) of one signal behind another and the correlation at it."""

    lag: float
    corr: float
    curve: np.ndarray
    """The correlation at each whole step from -max_lag to +max_lag."""


def cross_lag(ref: np.ndarray, late: np.ndarray, h: float, max_lag: float) -> np.ndarray:
    """Pearson correlation of ref(t) with late(t + k h) for |k h| <= max_lag, on the samples
    both cover for every shift."""
    k = int(round(max_lag / h))
    n = len(ref)
    core = ref[k:n - k]
    return np.array([_corr(core, late[k + j:n - k + j]) for j in range(-k, k + 1)])


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson correlation; 0 when either signal is constant (nothing to correlate)."""
    if np.std(a) == 0 or np.std(b) == 0:
        return 0.0
    return float(np.corrcoef(a, b)[0, 1])


def peak(curve: np.ndarray, h: float) -> Lag:
    """The curve's highest point, refined by the parabola through it and its neighbours
    (the peak of a correlation is locally quadratic)."""
    i = int(np.nanargmax(curve))
    k = (len(curve) - 1) // 2
    shift, top = 0.0, float(curve[i])
    if 0 < i < len(curve) - 1:
        y0, y1, y2 = curve[i - 1], curve[i], curve[i + 1]
        den = y0 - 2.0 * y1 + y2
        if den < 0:
            shift = 0.5 * (y0 - y2) / den
            top = float(y1 - 0.25 * (y0 - y2) * shift)
    return Lag((i - k + shift) * h, top, curve)


MAX_BLOCKS = 100
"""Blocks are lengthened beyond BLOCK_S on drives longer than 500 s, so that the jackknife's
refits stay few (100 of them estimate a standard error to 7 %)."""


def blocks(t: np.ndarray) -> np.ndarray:
    """Block number of each time (BLOCK_S long, or longer for at most MAX_BLOCKS; a short
    last block joins the one before)."""
    length = max(BLOCK_S, (t[-1] - t[0]) / MAX_BLOCKS)
    n = max(1, int((t[-1] - t[0]) // length))
    return np.minimum(((t - t[0]) // length).astype(int), n - 1)


def block_mean_se(y: np.ndarray, block: np.ndarray) -> float:
    """Standard error of mean(y): the spread of the block means / sqrt(blocks)."""
    means = np.array([y[block == b].mean() for b in np.unique(block)])
    return float(np.std(means, ddof=1) / math.sqrt(len(means))) if len(means) > 1 else math.nan


def jackknife(estimate: Callable[[np.ndarray], Sequence[float]],
              block: np.ndarray) -> np.ndarray:
    """Delete-one-block jackknife standard errors of estimate(mask) (mask: the samples
    used): sqrt((n - 1) / n sum (theta_i - mean theta)^2)."""
    ids = np.unique(block)
    if len(ids) < 3:
        return np.full(len(estimate(np.ones(len(block), bool))), math.nan)
    thetas = np.array([estimate(block != b) for b in ids])
    n = len(ids)
    return np.sqrt((n - 1) / n * ((thetas - thetas.mean(axis=0)) ** 2).sum(axis=0))


def least_squares(y: np.ndarray, x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Coefficients of y ~ x (columns) over the masked samples."""
    return np.linalg.lstsq(x[mask], y[mask], rcond=None)[0]


def gravity_direction(f_mean: np.ndarray) -> tuple[float, float]:
    """(roll, pitch) in rad of a sensor whose mean specific force, less the kinematic
    acceleration, is ``f_mean`` (sensor axes): the reaction to gravity of a level car reads
    g (-sin theta, cos theta sin phi, cos theta cos phi) (imu_replay's rest formula)."""
    fx, fy, fz = f_mean
    return math.atan2(fy, fz), math.atan2(-fx, math.hypot(fy, fz))
