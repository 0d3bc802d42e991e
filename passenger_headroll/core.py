r"""Physics core of the head-roll passenger: a rigid passenger whose head rolls by a
second-order lag of the lateral specific force.

Knows nothing about FMI (see docs/architecture.md for the contract).

Model
-----
The body is the rigid passenger of ``passenger_rigid`` (one rigid body fixed to the vehicle
body at the seat point, the head at ``head_height`` above it). The head rolls relative to the
body by theta (positive right side down, ISO 8855, as the 12-DOF passenger's ``head_roll_rel``)
driven by the seat's lateral specific force in body axes, f_y = seat_ay + g sin(phi):

    theta(s) / f_y(s) = K omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)

(K in rad per m/s^2). K > 0 is the passive outward lean: in a left turn (f_y > 0) the head
rolls right side down, as in the 12-DOF passenger. The defaults are a least-squares fit to the
12-DOF passenger's head_roll_rel / f_y response over 0.05-2 Hz (``passenger_headroll.fit``,
``FIT_PROVENANCE``); the roll-acceleration input of the 12-DOF model is not represented.

State x = (theta, theta'), x' = A x + B f_y with A = [[0, 1], [-omega_n^2, -2 zeta omega_n]],
B = (0, K omega_n^2). ``step`` integrates it exactly with f_y linear across the step
(first-order hold, one expm of the augmented matrix, cached per step size), so any step is
stable; f_y is evaluated from u0 and u1 (sin phi exact at both ends).

Outputs. The head's specific force in body axes is the rigid passenger's,
f_b = (-yaw_rate seat_vy, f_y - roll_acc head_height, seat_az + g cos phi) (tangential
roll-acceleration term kept, centripetal -roll_rate^2 head_height dropped, as in the 12-DOF
passenger). The head rotates about its own centre (no translation: head_y_rel = 0); head axes
are body axes rolled by theta, so exactly

    head_f = (f_bx, cos(theta) f_by + sin(theta) f_bz, -sin(theta) f_by + cos(theta) f_bz),
    head_w = (roll_rate + theta', yaw_rate sin(theta), yaw_rate cos(theta)),
    head_roll = phi + theta, head_roll_rel = theta.

Seat reactions are the rigid passenger's (the head's own roll reaction is neglected).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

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

STATE_NAMES: tuple[str, ...] = ("theta", "theta_dot")
"""Head roll relative to the body (rad) and its rate (rad/s)."""

U_VY, U_VZ, U_AY, U_AZ, U_ROLL, U_ROLL_RATE, U_ROLL_ACC, U_YAW_RATE = range(8)

FIT_PROVENANCE = (
    "K, omega_n, zeta: least-squares fit (passenger_headroll.fit.fit, relative complex "
    "residuals at 60 log-spaced frequencies over 0.05-2 Hz) to the 12-DOF passenger's "
    "head_roll_rel per unit seat lateral specific force, body level, default 75 kg occupant "
    "(passenger_fmu defaults of 2026-12-14); rms relative error 0.30, largest 1.06 at 2 Hz "
    "where the 12-DOF higher modes add phase. tests/test_passengers_alt.py reruns the fit."
)


def _p(default: float, unit: str, doc: str) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class HeadRollParams:
    """Parameters of the head-roll passenger (SI units); see FIT_PROVENANCE for K, omega_n,
    zeta, and passenger_rigid.RigidParams for the body (12-DOF default occupant lumped)."""

    K: float = _p(0.06993172018137188, "rad.s2/m",
                  "static head roll relative to the body per unit lateral specific force "
                  "(fitted to the 12-DOF passenger)")
    omega_n: float = _p(5.35412352956555, "rad/s",
                        "natural angular frequency of the head-roll response (fitted)")
    zeta: float = _p(0.20706650664345153, "1", "damping ratio of the head-roll response (fitted)")
    mass: float = _p(55.83, "kg", "mass the seat carries (12-DOF default supported mass)")
    cg_height: float = _p(0.3817468296614724, "m",
                          "centre-of-mass height above the seat point (12-DOF default)")
    roll_inertia: float = _p(3.8942044364128052, "kg.m2",
                             "roll moment of inertia about the centre of mass (12-DOF default)")
    head_height: float = _p(0.80475, "m",
                            "head (vestibular) height above the seat point (12-DOF head centre)")
    gravity: float = _p(9.81, "m/s2", "magnitude of gravity")

    def validate(self) -> HeadRollParams:
        """Return self; raise ValueError naming the first unphysical field."""
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"{f.name}={value!r} must be a finite number "
                                 f"({f.metadata['unit']})")
        for name in ("omega_n", "zeta", "mass", "gravity"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0 "
                                 f"({self.unit(name)})")
        for name in ("cg_height", "roll_inertia", "head_height"):
            if getattr(self, name) < 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0 "
                                 f"({self.unit(name)})")
        if abs(self.K) * self.gravity > 1.0:
            raise ValueError(f"K={self.K!r} rad.s2/m gives more than 1 rad of head roll per g; "
                             "use |K| <= 1/gravity")
        return self

    def unit(self, name: str) -> str:
        return next(f.metadata["unit"] for f in fields(self) if f.name == name)


def foh_discretize(a: Array, b: Array, h: float) -> tuple[Array, Array]:
    """Exact discretisation of x' = A x + B w, w linear from w0 to w1 over ``h``:
    (Phi, [G0 G1]) with x(h) = Phi x(0) + G0 w0 + G1 w1."""
    n, m = b.shape
    z = np.zeros((n + 2 * m, n + 2 * m))
    z[:n, :n] = a
    z[:n, n:n + m] = b
    z[n:n + m, n + m:] = np.eye(m)
    e = expm(z * h)
    phi = e[:n, :n]
    ga = e[:n, n:n + m]
    gb = e[:n, n + m:] / h
    return phi, np.hstack((ga - gb, gb))


class HeadRollModel:
    """The head-roll passenger for one validated parameter set."""

    def __init__(self, p: HeadRollParams) -> None:
        self.params = p.validate()
        wn = p.omega_n
        self.A = np.array([[0.0, 1.0], [-wn * wn, -2.0 * p.zeta * wn]])
        self.B = np.array([[0.0], [p.K * wn * wn]])
        self._disc: dict[float, tuple[Array, Array]] = {}

    def lateral_force(self, u: ArrayLike) -> float:
        """f_y = seat_ay + g sin(phi), the seat's lateral specific force in body axes."""
        return float(u[U_AY]) + self.params.gravity * math.sin(float(u[U_ROLL]))

    def initial_state(self) -> Array:
        return np.zeros(2)

    def derivatives(self, x: ArrayLike, u: ArrayLike) -> Array:
        return self.A @ np.asarray(x, dtype=float) + self.B[:, 0] * self.lateral_force(u)

    def discrete(self, h: float) -> tuple[Array, Array]:
        d = self._disc.get(h)
        if d is None:
            if not (h > 0.0 and math.isfinite(h)):
                raise ValueError(f"passenger step size h={h!r} s must be finite and > 0")
            d = foh_discretize(self.A, self.B, h)
            if len(self._disc) >= 64:
                self._disc.clear()
            self._disc[h] = d
        return d

    def step(self, x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float) -> Array:
        phi, gam = self.discrete(float(h))
        w = np.array([self.lateral_force(u0), self.lateral_force(u1)])
        return phi @ np.asarray(x, dtype=float) + gam @ w

    def outputs(self, x: ArrayLike, u: ArrayLike) -> Array:
        p = self.params
        u = np.asarray(u, dtype=float)
        th, th_dot = float(x[0]), float(x[1])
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
_models: dict[HeadRollParams, HeadRollModel] = {}


def model_for(p: HeadRollParams) -> HeadRollModel:
    model = _models.get(p)
    if model is None:
        if len(_models) >= 16:
            _models.clear()
        model = _models[p] = HeadRollModel(p)
    return model


def initial_state(p: HeadRollParams) -> Array:
    return model_for(p).initial_state()


def derivatives(x: ArrayLike, u: ArrayLike, p: HeadRollParams) -> Array:
    return model_for(p).derivatives(x, u)


def outputs(x: ArrayLike, u: ArrayLike, p: HeadRollParams) -> Array:
    """Outputs in the order of OUTPUT_NAMES."""
    return model_for(p).outputs(x, u)


def step(x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float, p: HeadRollParams) -> Array:
    """Advance ``x`` by ``h`` with f_y linear from f_y(u0) to f_y(u1) (exact, any h)."""
    return model_for(p).step(x, u0, u1, h)
