"""A driver that follows a route: pure-pursuit steering and a PI speed controller.

Steering (Coulter 1992, pure pursuit): the driver predicts its pose over its own reaction
delay from speed and yaw rate (a constant-turn model, the internal model a human driver
uses to bridge the delay; MacAdam 1981), picks an aim point on the centre line a look-ahead
distance L_d = max(L_min, U t_p) ahead of the rear axle and steers for the circle through it:
kappa = 2 sin(eta) / L_d, eta the angle to the aim point in the car's frame. The road-wheel
angle for that curvature is the single-track steady state delta = L kappa + K_us U^2 kappa
(the understeer term keeps the car on the line in long curves, where plain pure pursuit
settles outside it). The command is delayed by ``reaction_delay`` (a pure delay line).

Speed: ax_cmd = a_ref(s_p) U/U_ref(s) + k_p (U_ref(s) - U) + k_i * integral, U_ref and
a_ref the route's speed policy: the feed-forward read at the station s_p = s + U t_s the car
reaches over the speed preview t_s (the driver's reaction delay plus the car's drive/brake
lag, so the car brakes when the profile does rather than behind it), the feedback on the
speed error now; clipped to [-max_decel, max_accel].

Stops: a station where the policy's speed is zero is a stop. The car brakes to rest on the
profile; once at rest (below 0.3 m/s) within 2 m of the stop it holds the brake for
``stop_dwell``, then drives off on the profile after the stop (read 1 m past it until it
gets there, since the profile's speed at the stop itself is zero).

Road: the driver also passes on the road's grade and bank at the car's station (outputs
``road_grade``, ``road_bank``, rad; the vehicle's gravity components), read from the route
table without delay: they are the road's, not the driver's reaction.

The route is a table (rows s, x, y, heading, curvature, speed, accel and optionally grade,
bank; m, rad, 1/m, m/s, m/s^2, rad, rad) given as CSV text, so a route can be swapped through
a String parameter without rebuilding. A flat road's table leaves grade and bank out, so the
tables of flat roads are the same text as before the columns existed.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

from mscosim_slave.csv_table import read_table

Array = NDArray[np.float64]

INPUT_NAMES = ("x", "y", "yaw", "speed", "yaw_rate")
OUTPUT_NAMES = ("steer", "ax_cmd", "tracking_error", "station", "speed_target", "road_grade",
                "road_bank")
#: A stop is served when the car is slower than REST_SPEED (m/s) within STOP_WINDOW (m)
#: before the stop; after it, the profile is read LAUNCH_M (m) past the stop until there.
REST_SPEED, STOP_WINDOW, LAUNCH_M = 0.3, 2.0, 1.0
#: m. Within this distance before a stop the driver brakes for rest on the stop itself.
STOP_APPROACH = 3.0
#: m/s^2. Brake command that holds the car at rest during a stop.
HOLD_DECEL = 1.0
#: State layout: station, speed-error integral, time at rest at the stop, station of the last
#: stop served (-1: none), then the two delay lines (steer, ax_cmd).
_HEAD = 4
ROUTE_COLUMNS = ("s", "x", "y", "heading", "curvature", "speed", "accel")
#: Columns of a road that climbs or leans (rad): grade positive uphill in the driving
#: direction, bank positive with the right side down (ISO 8855 roll; it balances right turns).
ROAD_COLUMNS = ("grade", "bank")


@dataclass(frozen=True)
class DriverParams:
    """Driver parameters (SI units)."""

    preview_time: float = 0.6
    """s. Look-ahead time t_p; Coulter's pure pursuit uses 0.5-1.5 s. 0.6 s keeps the
    corner-cutting on the country road at the sporty policy's speeds (up to 100 km/h,
    3 m/s^2) at 0.22 m, where 0.8 s gave 0.31 m (docs/routes.md)."""
    min_lookahead: float = 4.0
    """m. Look-ahead at walking pace, about 1.5 wheelbases (pure pursuit turns unstable as
    L_d approaches zero)."""
    reaction_delay: float = 0.15
    """s. Pure delay of the driver's commands; human drivers' is 0.1-0.3 s (MacAdam 1981)."""
    wheelbase: float = 2.78
    """m. L of the car (the vehicle model's a + b)."""
    cg_to_rear_axle: float = 1.67
    """m. b of the car: pure pursuit aims from the rear axle."""
    understeer_gradient: float = 0.00226
    """rad/(m/s^2). K_us of the car (vehicle_fmu.bicycle.understeer_gradient of the default
    sedan)."""
    max_steer: float = 0.6
    """rad. Road-wheel lock (about 35 deg)."""
    speed_kp: float = 0.5
    """1/s. Speed-error gain: a 1 m/s error asks 0.5 m/s^2 (a 2 s time constant)."""
    speed_ki: float = 0.05
    """1/s^2. Integral gain, removes the steady error against drag and grade."""
    max_accel: float = 3.0
    """m/s^2. Largest commanded acceleration (a mid-size car's full throttle at town speeds)."""
    max_decel: float = 8.0
    """m/s^2. Largest commanded deceleration (near the tyres' grip on dry asphalt)."""
    speed_preview: float = 0.35
    """s. How far ahead in time the speed policy is read: the reaction delay (0.15 s) plus
    the vehicle's longitudinal actuator lag (0.2 s, vehicle_fmu tau_ax)."""
    stop_dwell: float = 2.0
    """s. Time at rest at a stop (a stop that counts as one at a stop sign or a junction,
    short against a ride; set it per scenario)."""
    initial_speed: float = 0.0
    """m/s. The car's speed at t = 0, taken at initialisation and in the first step instead
    of the ``speed`` input when > 0: a master that starts its connections at 0 (FMPy's SSP
    master), at their start values (libcosim, a Jacobi master) or copies them before the
    vehicle has computed its outputs (FMPy's container) shows the driver another car than the
    one that starts, and the speed controller would fill its delay line with that. 0 trusts
    the input."""

    def validate(self) -> DriverParams:
        for f in fields(self):
            value = getattr(self, f.name)
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"{f.name} = {value} must be finite and >= 0")
        for name in ("preview_time", "min_lookahead", "wheelbase", "max_steer"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0")
        if self.reaction_delay > 2.0:
            raise ValueError(f"reaction_delay = {self.reaction_delay} s is beyond 2 s; human "
                             "reaction delays are 0.1-0.3 s")
        return self


@dataclass(frozen=True)
class RouteTable:
    """The route the driver follows, on a regular grid of stations."""

    s: Array
    x: Array
    y: Array
    heading: Array
    curvature: Array
    speed: Array
    accel: Array
    grade: Array | None = None
    """rad, the road's grade (positive uphill); None: a flat road."""
    bank: Array | None = None
    """rad, the road's bank (positive right side down); None: a flat road."""

    def __post_init__(self) -> None:
        for name in ROAD_COLUMNS:
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.zeros_like(self.s))

    @property
    def ds(self) -> float:
        return float(self.s[1] - self.s[0])

    @property
    def flat(self) -> bool:
        return not (np.any(self.grade) or np.any(self.bank))

    def to_text(self) -> str:
        columns = ROUTE_COLUMNS if self.flat else ROUTE_COLUMNS + ROAD_COLUMNS
        rows = np.column_stack([getattr(self, c) for c in columns])
        buf = io.StringIO()
        # Grade and bank to 1e-9 rad: 1e-6 would cost 1e-5 m/s^2 of specific force.
        fmt = ["%.6f"] * len(ROUTE_COLUMNS) + ["%.9f"] * (len(columns) - len(ROUTE_COLUMNS))
        np.savetxt(buf, rows, fmt=fmt, delimiter=",", header=",".join(columns), comments="")
        return buf.getvalue()

    @classmethod
    def from_text(cls, text: str) -> RouteTable:
        """Parse the CSV text of :meth:`to_text`; ValueError names what is wrong."""
        if not text.strip():
            raise ValueError("the route parameter is empty; set it to the route table "
                             f"(CSV with columns {', '.join(ROUTE_COLUMNS)})")
        lines = text.strip().splitlines()
        _, data = read_table(lines, "route table", (ROUTE_COLUMNS, ROUTE_COLUMNS + ROAD_COLUMNS))
        if not np.isfinite(data).all():
            raise ValueError(f"route table row {int(np.argmax(~np.isfinite(data).all(1))) + 2} "
                             "is not finite")
        steps = np.diff(data[:, 0])
        if not (np.all(steps > 0) and np.ptp(steps) < 1e-3 * steps.mean() + 1e-6):
            raise ValueError("route table: s must increase in equal steps (resample it)")
        return cls(*(data[:, i].copy() for i in range(data.shape[1])))


def project(route: RouteTable, px: float, py: float, guess: float,
            window: float = 30.0) -> tuple[float, float]:
    """(station, signed lateral offset, left positive) of point p on the centre line,
    searched within ``window`` (m) of the station ``guess`` (so a loop or a hairpin cannot
    make the driver jump to another part of the road)."""
    ds = route.ds
    n = len(route.s)
    i0 = max(0, int((guess - window) / ds))
    i1 = min(n, int((guess + window) / ds) + 2)
    dx, dy = route.x[i0:i1] - px, route.y[i0:i1] - py
    i = i0 + int(np.argmin(dx * dx + dy * dy))
    best = (math.inf, 0.0, 0.0)
    for j in (i - 1, i):  # the segments on either side of the nearest sample
        if j < 0 or j + 1 >= n:
            continue
        ax, ay = route.x[j], route.y[j]
        ex, ey = route.x[j + 1] - ax, route.y[j + 1] - ay
        seg2 = ex * ex + ey * ey
        t = min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / seg2))
        qx, qy = ax + t * ex - px, ay + t * ey - py
        d2 = qx * qx + qy * qy
        if d2 < best[0]:
            side = (ex * (py - ay) - ey * (px - ax)) / math.sqrt(seg2)
            best = (d2, route.s[j] + t * (route.s[j + 1] - route.s[j]), side)
    return best[1], best[2]


def _delay_steps(delay: float, h: float) -> int:
    """Whole steps of ``h`` nearest to ``delay``, half a step rounding up whatever the last
    bit of ``h``: a master that computes each step length from its time points (libcosim)
    hands over 0.02 s as 0.020000000000000004 in some steps, and a delay line resized
    between steps would be refilled, its commands lost (0.15 s is 7.5 steps of 0.02 s)."""
    return math.floor(delay / h + 0.5 + 1e-9)


class DriverModel:
    """The driver on a route. State: see ``_HEAD``; the delay lines are sized at the first
    step from the step length."""

    def __init__(self, params: DriverParams, route: RouteTable) -> None:
        self.p = params
        self.route = route
        self.stops = route.s[route.speed < 1e-3]

    def initial_state(self, u: Array | None = None) -> Array:
        # The car starts where the route starts (route tables are anchored there).
        station = 0.0 if u is None else project(self.route, u[0], u[1], 0.0, 1e9)[0]
        return np.array([station, 0.0, 0.0, -1.0])

    def next_stop(self, served: float) -> float | None:
        ahead = self.stops[self.stops > served + 1e-6]
        return float(ahead[0]) if len(ahead) else None

    def reference(self, station: float, speed: float, served: float) -> tuple[float, float]:
        """(U_ref here, a_ref over the speed preview) of the policy from ``station``."""
        s, s_p = station, station + speed * self.p.speed_preview
        if served >= 0.0 and station < served + LAUNCH_M:  # driving off a stop
            s, s_p = max(s, served + LAUNCH_M), max(s_p, served + LAUNCH_M)
        route = self.route
        return self._lookup(route.speed, s), self._lookup(route.accel, s_p)

    def _lookup(self, column: Array, station: float) -> float:
        return float(np.interp(station, self.route.s, column))

    def steer_command(self, u: Array, station: float) -> float:
        """Pure-pursuit road-wheel angle (rad) for pose u, the car's station a guess."""
        p = self.p
        x, y, yaw, speed, yaw_rate = u
        # Predicted over the reaction delay (constant speed and yaw rate).
        tau = p.reaction_delay
        yaw_p = yaw + yaw_rate * tau
        mid = yaw + 0.5 * yaw_rate * tau
        x += speed * tau * math.cos(mid)
        y += speed * tau * math.sin(mid)
        rx = x - p.cg_to_rear_axle * math.cos(yaw_p)
        ry = y - p.cg_to_rear_axle * math.sin(yaw_p)
        s_rear, _ = project(self.route, rx, ry, station - p.cg_to_rear_axle + speed * tau)
        lookahead = max(p.min_lookahead, speed * p.preview_time)
        s_aim = min(s_rear + lookahead, self.route.s[-1])
        ax_, ay_ = self._lookup(self.route.x, s_aim) - rx, self._lookup(self.route.y, s_aim) - ry
        if s_aim >= self.route.s[-1] - 1e-9:  # past the end: aim along the last heading
            h = self.route.heading[-1]
            extra = s_rear + lookahead - self.route.s[-1]
            ax_ += extra * math.cos(h)
            ay_ += extra * math.sin(h)
        dist = math.hypot(ax_, ay_)
        eta = math.atan2(ay_, ax_) - yaw_p
        kappa = 2.0 * math.sin(eta) / max(dist, 1e-6)
        delta = p.wheelbase * kappa + p.understeer_gradient * speed * speed * kappa
        return max(-p.max_steer, min(p.max_steer, delta))

    def accel_command(self, u: Array, station: float, integral: float,
                      served: float = -1.0) -> float:
        p = self.p
        speed_ref, accel_ref = self.reference(station, u[3], served)
        # The policy's accel column is U_ref dU_ref/ds; a car at U sees U dU_ref/ds (it
        # matters near a stop, where the car is slower than the policy and U_ref -> 0).
        feed_forward = accel_ref * u[3] / max(speed_ref, REST_SPEED)
        ax = feed_forward + p.speed_kp * (speed_ref - u[3]) + p.speed_ki * integral
        return max(-p.max_decel, min(p.max_accel, ax))

    def _longitudinal(self, x: Array, u: Array, station: float, h: float
                      ) -> tuple[float, float, float, float]:
        """(ax_cmd, integral, time at rest, stop served) after this step."""
        integral, rest, served = float(x[1]), float(x[2]), float(x[3])
        stop = self.next_stop(served)
        if stop is not None and station > stop + STOP_WINDOW:  # missed (never came to rest)
            served, stop = stop, self.next_stop(stop)
        if stop is not None and station > stop - STOP_WINDOW and u[3] < REST_SPEED:
            # At the stop: hold the brake, forget the integral; served once the dwell is over.
            rest += h
            if rest >= self.p.stop_dwell:
                return -HOLD_DECEL, 0.0, 0.0, stop
            return -HOLD_DECEL, 0.0, rest, served
        ax = self.accel_command(u, station, integral, served)
        if stop is not None and station > stop - STOP_APPROACH:
            # The last metres: the constant deceleration that ends at rest on the stop (the
            # drive and brake lag would otherwise carry the car past it).
            ax = min(ax, -u[3] ** 2 / (2.0 * max(stop - station, STOP_WINDOW / 4)))
            ax = max(ax, -self.p.max_decel)
        # Anti-windup: integrate only while the command is not at a limit.
        if -self.p.max_decel < ax < self.p.max_accel:
            integral += (self.reference(station, u[3], served)[0] - u[3]) * h
        return ax, integral, 0.0, served

    def step(self, x: Array, u0: Array, u1: Array, h: float) -> Array:
        """One step: u1 is the car's pose the driver sees now (the master feeds it the
        previous step's vehicle outputs); the commands leave the delay line ``delay`` later."""
        u1 = self._before_first_step(x, u1)
        station = project(self.route, u1[0], u1[1], float(x[0]))[0]
        ax, integral, rest, served = self._longitudinal(x, u1, station, h)
        steer = self.steer_command(u1, station)
        n = _delay_steps(self.p.reaction_delay, h) + 1
        if len(x) != _HEAD + 2 * n:  # first step (or a new step length): fill the lines
            steer_line, ax_line = np.full(n, steer), np.full(n, ax)
        else:
            steer_line = np.append(x[_HEAD + 1:_HEAD + n], steer)
            ax_line = np.append(x[_HEAD + n + 1:], ax)
        return np.concatenate([[station, integral, rest, served], steer_line, ax_line])

    def _before_first_step(self, x: Array, u: Array) -> Array:
        """The input as the driver takes it before its first step has run (at initialisation
        and in that step): the car's ``initial_speed`` when given, not the ``speed`` input,
        which a master may not have set yet (see initial_speed)."""
        if len(x) == _HEAD and self.p.initial_speed > 0:
            return np.array([*u[:3], self.p.initial_speed, *u[4:]])
        return u

    def outputs(self, x: Array, u: Array) -> Array:
        u = self._before_first_step(x, u)
        station = float(x[0])
        _, offset = project(self.route, u[0], u[1], station)
        if len(x) > _HEAD:
            n = (len(x) - _HEAD) // 2
            steer, ax = x[_HEAD], x[_HEAD + n]
        else:
            steer = self.steer_command(u, station)
            ax = self.accel_command(u, station, 0.0, float(x[3]))
        route = self.route
        return np.array([steer, ax, offset, station, self._lookup(route.speed, station),
                         self._lookup(route.grade, station), self._lookup(route.bank, station)])
