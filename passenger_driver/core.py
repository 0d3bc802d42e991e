r"""Physics core of the anticipating passenger (a driver) who tilts the head into the turn.

Knows nothing about FMI (see docs/architecture.md for the contract).

Model
-----
Wada et al. (2012) report that drivers tilt the head toward the centre of a turn, while
passive passengers' heads roll outward (as the 12-DOF passenger's does: in a left turn,
seat_ay > 0, its head rolls right side down, head_roll_rel > 0 in ISO 8855). Here the body is
the rigid passenger of ``passenger_rigid`` and the head rolls relative to the body toward

    theta_target = -gain * atan2(seat_ay, g)

with seat_ay the seat's lateral inertial acceleration in body axes (gravity excluded, so the
body's own roll does not enter: the target is the direction of the gravito-inertial vertical
of a level car). Left turn: seat_ay > 0, theta_target < 0, the head tilts left, into the turn.
``gain`` = 1 (default) aligns the head, relative to the body, with that gravito-inertial
vertical; 0 gives the rigid passenger. The head follows the target through a first-order lag
of time constant ``tau`` (head actuation):

    tau theta' = theta_target(u) - theta.

``step`` integrates it exactly with theta_target linear across the step (first-order hold,
closed form with expm1), so any step is stable; theta_target is evaluated at u0 and u1.

Outputs are those of the head-roll passenger: the rigid passenger's head specific force in body
axes f_b = (-yaw_rate seat_vy, seat_ay + g sin phi - roll_acc head_height, seat_az + g cos phi)
(tangential roll-acceleration term kept, centripetal dropped), the head rolled by theta about
its centre (head_y_rel = 0), exactly:

    head_f = (f_bx, cos(theta) f_by + sin(theta) f_bz, -sin(theta) f_by + cos(theta) f_bz),
    head_w = (roll_rate + theta', yaw_rate sin(theta), yaw_rate cos(theta)),
    head_roll = phi + theta, head_roll_rel = theta,

with theta' = (theta_target(u) - theta) / tau. Seat reactions are the rigid passenger's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

INPUT_NAMES: tuple[str, ...] = (
    "seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate", "roll_acc", "yaw_rate",
)
"""Seat port of interfaces.md (all declared; seat_vz is not used)."""

OUTPUT_NAMES: tuple[str, ...] = (
    "head_fx", "head_fy", "head_fz", "head_wx", "head_wy", "head_wz",
    "head_roll", "head_roll_rel", "head_y_rel",
    "seat_force_y", "seat_force_z", "seat_moment_x",
)
"""Head port and seat reactions of interfaces.md."""

OUTPUT_UNITS: dict[str, str] = {
    "head_fx": "m/s2", "head_fy": "m/s2", "head_fz": "m/s2",
    "head_wx": "rad/s", "head_wy": "rad/s", "head_wz": "rad/s",
    "head_roll": "rad", "head_roll_rel": "rad", "head_y_rel": "m",
    "seat_force_y": "N", "seat_force_z": "N", "seat_moment_x": "N.m",
}

STATE_NAMES: tuple[str, ...] = ("theta",)
"""Head roll relative to the body (rad)."""

U_VY, U_VZ, U_AY, U_AZ, U_ROLL, U_ROLL_RATE, U_ROLL_ACC, U_YAW_RATE = range(8)


def _p(default: float, unit: str, doc: str) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class DriverParams:
    """Parameters of the anticipating passenger (SI units). Body defaults: the 12-DOF default
    occupant lumped into one rigid body (as passenger_rigid.RigidParams)."""

    gain: float = _p(1.0, "1",
                     "head tilt into the turn as a fraction of the gravito-inertial tilt "
                     "atan(seat_ay/g) (1: head aligned with it, 0: rigid head)")
    tau: float = _p(0.2, "s",
                    "time constant of the head actuation lag (assumed, not fitted)")
    mass: float = _p(55.83, "kg", "mass the seat carries (12-DOF default supported mass)")
    cg_height: float = _p(0.3817468296614724, "m",
                          "centre-of-mass height above the seat point (12-DOF default)")
    roll_inertia: float = _p(3.8942044364128052, "kg.m2",
                             "roll moment of inertia about the centre of mass (12-DOF default)")
    head_height: float = _p(0.80475, "m",
                            "head (vestibular) height above the seat point (12-DOF head centre)")
    gravity: float = _p(9.81, "m/s2", "magnitude of gravity")

    def validate(self) -> DriverParams:
        """Return self; raise ValueError naming the first unphysical field."""
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"{f.name}={value!r} must be a finite number "
                                 f"({f.metadata['unit']})")
        for name in ("tau", "mass", "gravity"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0 "
                                 f"({self.unit(name)})")
        for name in ("cg_height", "roll_inertia", "head_height"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0 "
                                 f"({self.unit(name)})")
        if not 0.0 <= self.gain <= 2.0:
            raise ValueError(f"gain={self.gain!r} must be within [0, 2] (1: head aligned with "
                             "the gravito-inertial vertical)")
        return self

    def unit(self, name: str) -> str:
        return next(f.metadata["unit"] for f in fields(self) if f.name == name)


class DriverModel:
    """The anticipating passenger for one validated parameter set."""

    def __init__(self, p: DriverParams) -> None:
        self.params = p.validate()
        self._last_h = math.nan
        self._coef = (0.0, 0.0, 0.0)

    def target(self, u: ArrayLike) -> float:
        """theta_target = -gain atan2(seat_ay, g), rad."""
        p = self.params
        return -p.gain * math.atan2(float(u[U_AY]), p.gravity)

    def initial_state(self) -> Array:
        return np.zeros(1)

    def derivatives(self, x: ArrayLike, u: ArrayLike) -> Array:
        return np.array([(self.target(u) - float(x[0])) / self.params.tau])

    def discrete(self, h: float) -> tuple[float, float, float]:
        """(Phi, G0, G1): theta(h) = Phi theta(0) + G0 target0 + G1 target1."""
        if h != self._last_h:
            if not (h > 0.0 and math.isfinite(h)):
                raise ValueError(f"passenger step size h={h!r} s must be finite and > 0")
            tau = self.params.tau
            one_minus_phi = -math.expm1(-h / tau)
            g1 = 1.0 - tau * one_minus_phi / h
            self._coef = (1.0 - one_minus_phi, one_minus_phi - g1, g1)
            self._last_h = h
        return self._coef

    def step(self, x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float) -> Array:
        phi, g0, g1 = self.discrete(float(h))
        return np.array([phi * float(x[0]) + g0 * self.target(u0) + g1 * self.target(u1)])

    def outputs(self, x: ArrayLike, u: ArrayLike) -> Array:
        p = self.params
        u = np.asarray(u, dtype=float)
        th = float(x[0])
        th_dot = (self.target(u) - th) / p.tau
        g, roll = p.gravity, float(u[U_ROLL])
        alpha, yaw = float(u[U_ROLL_ACC]), float(u[U_YAW_RATE])
        fy = float(u[U_AY]) + g * math.sin(roll)
        fz = float(u[U_AZ]) + g * math.cos(roll)
        fby = fy - alpha * p.head_height
        c, s = math.cos(th), math.sin(th)
        f_cg_y = fy - alpha * p.cg_height
        return np.array([
            -yaw * float(u[U_VY]), c * fby + s * fz, -s * fby + c * fz,
            float(u[U_ROLL_RATE]) + th_dot, yaw * s, yaw * c,
            roll + th, th, 0.0,
            -p.mass * f_cg_y, -p.mass * fz,
            p.mass * p.cg_height * f_cg_y - p.roll_inertia * alpha,
        ])


# -- module-level functions of the contract (docs/architecture.md) -----------------------
_models: dict[DriverParams, DriverModel] = {}


def model_for(p: DriverParams) -> DriverModel:
    model = _models.get(p)
    if model is None:
        if len(_models) >= 16:
            _models.clear()
        model = _models[p] = DriverModel(p)
    return model


def initial_state(p: DriverParams) -> Array:
    return model_for(p).initial_state()


def derivatives(x: ArrayLike, u: ArrayLike, p: DriverParams) -> Array:
    return model_for(p).derivatives(x, u)


def outputs(x: ArrayLike, u: ArrayLike, p: DriverParams) -> Array:
    """Outputs in the order of OUTPUT_NAMES."""
    return model_for(p).outputs(x, u)


def step(x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float, p: DriverParams) -> Array:
    """Advance ``x`` by ``h`` with theta_target linear across the step (exact, any h)."""
    return model_for(p).step(x, u0, u1, h)
