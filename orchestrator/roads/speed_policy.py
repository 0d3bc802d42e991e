"""Speed policies: the target speed along a route's centre line.

* :func:`comfort_profile`: the fastest speed that keeps the lateral acceleration
  U^2 kappa <= a_y,max, the longitudinal acceleration within [-a_dec, a_acc] and the jerk
  within j_max. Written in b = U^2 the lateral and longitudinal limits are linear
  (a = db/ds / 2) and the problem is a linear programme (the convex reformulation of
  Verscheure et al. 2009 / Lipp & Boyd 2014), solved by HiGHS through scipy.optimize.linprog.
  The jerk j = U da/ds is bounded by |da/ds| <= j_max / U_up with U_up the lateral bound,
  sufficient because U <= U_up. Defaults from ISO 15622 (adaptive cruise control):
  deceleration 3.5 m/s^2, acceleration 2 m/s^2, jerk 2.5 m/s^3.
* :func:`table_profile`: a given speed against distance or time.
* :func:`recorded_profile`: the speeds of a timed GPX track.
* :func:`constant_profile`: one speed everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.optimize import linprog

from .geometry import Array, CentreLine

#: ISO 15622 comfort limits of adaptive cruise control (m/s^2, m/s^2, m/s^3).
ISO15622_DECEL = 3.5
ISO15622_ACCEL = 2.0
ISO15622_JERK = 2.5

#: Comfortable lateral acceleration of two driving styles (m/s^2): the ends of the
#: 1.5-3 m/s^2 range passengers find comfortable (docs/routes.md).
CAUTIOUS_LAT_ACC = 1.5
SPORTY_LAT_ACC = 3.0


#: Passes of the comfort programme and the speed margin (m/s) of each pass's jerk cap.
_PASSES = 3
_CAP_MARGIN = 0.5
#: Grid nodes either side of a stop free to go below walking pace (braking to rest and
#: driving off take about U^2/(2 a) = 0.4 m at 5 km/h; 10 nodes leave the jerk limit room).
_STOP_RAMP = 10


@dataclass(frozen=True)
class SpeedProfile:
    """Target speed (m/s) and its time derivative (m/s^2) at stations s (m)."""

    s: Array
    speed: Array
    accel: Array

    def travel_time(self) -> float:
        """Time to drive the whole profile (s), constant acceleration between samples."""
        v = self.speed
        return float(np.sum(2.0 * np.diff(self.s) / np.maximum(v[1:] + v[:-1], 1e-9)))

    def time(self) -> Array:
        """Time of arrival at each station (s)."""
        v = self.speed
        dt = 2.0 * np.diff(self.s) / np.maximum(v[1:] + v[:-1], 1e-9)
        return np.concatenate([[0.0], np.cumsum(dt)])


def _accel_from_speed(s: Array, v: Array) -> Array:
    """dv/dt = U dU/ds = d(U^2/2)/ds, at the samples (central differences)."""
    return np.gradient(0.5 * v * v, s)


def constant_profile(line: CentreLine, speed: float) -> SpeedProfile:
    return SpeedProfile(line.s, np.full_like(line.s, speed), np.zeros_like(line.s))


def comfort_profile(line: CentreLine, lat_acc: float, accel: float = ISO15622_ACCEL,
                    decel: float = ISO15622_DECEL, jerk: float = ISO15622_JERK,
                    max_speed: float = 100.0 / 3.6, start_speed: float | None = None,
                    end_speed: float | None = None, stops: tuple[float, ...] = (),
                    floor_speed: float = 5.0 / 3.6, ds: float = 1.0) -> SpeedProfile:
    """The fastest profile within the lateral, longitudinal and jerk limits (SI units).

    ``start_speed``/``end_speed`` fix the speed at the ends (free when None); ``stops`` are
    stations (m) where the car comes to rest (speed 0: the driver holds it there for its
    dwell time); elsewhere the profile stays above ``floor_speed``. Solved on a
    grid of ``ds`` (m) and interpolated to the line's stations. Raises ValueError when no
    profile fits.
    """
    for name, value in (("lat_acc", lat_acc), ("accel", accel), ("decel", decel),
                        ("jerk", jerk), ("max_speed", max_speed)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, not {value}")
    n = max(3, int(math.ceil(line.length / ds)) + 1)
    s = np.linspace(0.0, line.length, n)
    h = s[1] - s[0]
    kappa = np.abs(np.interp(s, line.s, line.curvature))
    # The bound at each node holds over the neighbouring intervals too (a curve's entry).
    kappa = np.maximum.reduce([kappa, np.r_[kappa[1:], kappa[-1]], np.r_[kappa[0], kappa[:-1]]])
    upper = np.minimum(max_speed**2, lat_acc / np.maximum(kappa, 1e-12))
    # Never below walking pace (the programme would otherwise trade a dip to rest at one node
    # for speed at its neighbours), except near a stop, where the car brakes to rest.
    lower = np.minimum(upper, floor_speed**2)
    for station in stops:
        i = int(round(station / h))
        if not 0 <= i < n:
            raise ValueError(f"stop at {station} m is off the route (0-{line.length:.0f} m)")
        upper[i] = 0.0
        near = slice(max(0, i - _STOP_RAMP), i + _STOP_RAMP + 1)
        lower[near] = 0.0
    if start_speed is not None:
        upper[0] = lower[0] = min(start_speed**2, upper[0])
    if end_speed is not None:
        upper[-1] = lower[-1] = min(end_speed**2, upper[-1])
    # a_i = (b_{i+1} - b_i) / (2h) on each interval; jerk between neighbouring intervals.
    d1 = sparse.diags([-np.ones(n - 1), np.ones(n - 1)], [0, 1], shape=(n - 1, n)) / (2 * h)
    d2 = sparse.diags([np.ones(n - 2), -2 * np.ones(n - 2), np.ones(n - 2)], [0, 1, 2],
                      shape=(n - 2, n)) / (2 * h * h)
    a_ub = sparse.vstack([d1, -d1, d2, -d2]).tocsc()
    # The jerk bound needs a speed cap U_up (|da/ds| <= j / U_up). A first pass caps at the
    # lateral limit; later passes at the previous solution plus a margin (and bound the speed
    # by that cap, so the guarantee holds). Each pass's start is feasible in the next, so the
    # profile only gets faster; it removes the dips the loose first cap leaves after stops.
    cap = upper.copy()
    result = None
    for _ in range(_PASSES):
        v_cap = np.sqrt(cap)
        v_local = np.maximum.reduce([v_cap[:-2], v_cap[1:-1], v_cap[2:]])
        jerk_rate = jerk / np.maximum(v_local, 0.1)
        b_ub = np.concatenate([np.full(n - 1, accel), np.full(n - 1, decel), jerk_rate,
                               jerk_rate])
        res = linprog(-np.ones(n), A_ub=a_ub, b_ub=b_ub,
                      bounds=np.column_stack([lower, cap]), method="highs")
        if res.status != 0:
            if result is not None:
                break
            raise ValueError("no speed profile meets the limits (start speed too high for "
                             f"the first curve, or limits too tight): {res.message}")
        result = res
        cap = np.minimum(upper, (np.sqrt(np.clip(res.x, 0.0, None)) + _CAP_MARGIN) ** 2)
    res = result
    v = np.sqrt(np.clip(res.x, 0.0, None))
    speed = np.interp(line.s, s, v)
    b = np.interp(line.s, s, res.x)
    return SpeedProfile(line.s, speed, np.gradient(0.5 * b, line.s))


def table_profile(line: CentreLine, column: str, values: Array, speed: Array) -> SpeedProfile:
    """A speed table (m/s) against ``column`` = "distance" (m) or "time" (s)."""
    values, speed = np.asarray(values, float), np.asarray(speed, float)
    if column == "time":
        distance = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1])
                                                    * np.diff(values))])
    else:
        distance = values
    v = np.interp(line.s, distance, speed)
    return SpeedProfile(line.s, v, _accel_from_speed(line.s, v))


def recorded_profile(line: CentreLine, station: Array, speed: Array) -> SpeedProfile:
    v = np.interp(line.s, station, speed)
    return SpeedProfile(line.s, v, _accel_from_speed(line.s, v))
