r"""Physics core of the head-roll passenger: a rigid passenger whose head rolls by a
second-order lag of the lateral specific force.

Knows nothing about FMI (see docs/architecture.md for the contract).

Model
-----
The body is the rigid passenger of ``alt_passengers.rigid`` (one rigid body fixed to the vehicle
body at the seat point, the head at ``head_height`` above it). The head rolls relative to the
body by theta (positive right side down, ISO 8855, as the 12-DOF passenger's ``head_roll_rel``)
driven by the seat's lateral specific force in body axes, f_y = seat_ay + g cos(theta_p)
sin(phi) (theta_p the body pitch):

    theta(s) / f_y(s) = K omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)

(K in rad per m/s^2). K > 0 is the passive outward lean: in a left turn (f_y > 0) the head
rolls right side down, as in the 12-DOF passenger. The defaults are a least-squares fit to the
12-DOF passenger's head_roll_rel / f_y response over 0.05-2 Hz (``alt_passengers.headroll.fit``,
``FIT_PROVENANCE``); the roll-acceleration input of the 12-DOF model is not represented.

State x = (theta, theta'), x' = A x + B f_y with A = [[0, 1], [-omega_n^2, -2 zeta omega_n]],
B = (0, K omega_n^2). ``step`` integrates it exactly with f_y linear across the step
(first-order hold, one expm of the augmented matrix, cached per step size), so any step is
stable; f_y is evaluated from u0 and u1 (sin phi exact at both ends).

Outputs. The head's specific force in body axes is the rigid passenger's (alt_passengers.rigid),
f_b = (seat_ax - g sin(theta_p) + (pitch_acc + roll_rate yaw_rate) head_height,
f_y - roll_acc head_height, seat_az + g cos(theta_p) cos(phi)): the fore-aft and pitch motion
reach the head rigidly (the head does not pitch relative to the body, head_pitch = theta_p).
The head rotates about its own centre (no translation: head_y_rel = 0); head axes are body
axes rolled by theta, so exactly

    head_f = (f_bx, cos(theta) f_by + sin(theta) f_bz, -sin(theta) f_by + cos(theta) f_bz),
    head_w = (roll_rate + theta', cos(theta) pitch_rate + sin(theta) yaw_rate,
              -sin(theta) pitch_rate + cos(theta) yaw_rate),
    head_roll = phi + theta, head_roll_rel = theta.

Seat reactions are the rigid passenger's (the head's own roll reaction is neglected).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from alt_passengers.rigid.core import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    RigidParams,
    parameter,
    rolled_head_outputs,
)
from passenger_fmu.core import contract_functions, foh_discretize
from passenger_fmu.seat_motion import U_AY, lateral_gravity

Array = NDArray[np.float64]

STATE_NAMES: tuple[str, ...] = ("theta", "theta_dot")
"""Head roll relative to the body (rad) and its rate (rad/s)."""

FIT_PROVENANCE = (
    "K, omega_n, zeta: least-squares fit (alt_passengers.headroll.fit.fit, relative complex "
    "residuals at 60 log-spaced frequencies over 0.05-2 Hz) to the 12-DOF passenger's "
    "head_roll_rel per unit seat lateral specific force, body level, default 75 kg occupant "
    "(passenger_fmu defaults of 2026-12-16, the refit with the pelvis sliding limit); rms "
    "relative error 0.11, largest 0.40 near 2 Hz where the 12-DOF higher modes add phase. "
    "tests/test_passengers_alt.py reruns the fit."
)


@dataclass(frozen=True)
class _HeadRollResponse:
    """The fitted head-roll response: the fields of :class:`HeadRollParams` ahead of the body."""

    K: float = parameter(0.07217390859356593, "rad.s2/m",
                         "static head roll relative to the body per unit lateral specific force "
                         "(fitted to the 12-DOF passenger)")
    omega_n: float = parameter(5.5041995045430525, "rad/s",
                               "natural angular frequency of the head-roll response (fitted)")
    zeta: float = parameter(0.2867402974665267, "1",
                            "damping ratio of the head-roll response (fitted)")


@dataclass(frozen=True)
class HeadRollParams(RigidParams, _HeadRollResponse):
    """Parameters of the head-roll passenger (SI units); see FIT_PROVENANCE for K, omega_n,
    zeta, and alt_passengers.rigid.RigidParams for the body (12-DOF default occupant lumped).
    Fields: K, omega_n, zeta, then the body's."""

    POSITIVE: ClassVar[tuple[str, ...]] = ("omega_n", "zeta", *RigidParams.POSITIVE)

    def check_model(self) -> None:
        if abs(self.K) * self.gravity > 1.0:
            raise ValueError(f"K={self.K!r} rad.s2/m gives more than 1 rad of head roll per g; "
                             "use |K| <= 1/gravity")


class HeadRollModel:
    """The head-roll passenger for one validated parameter set."""

    def __init__(self, p: HeadRollParams) -> None:
        self.params = p.validate()
        wn = p.omega_n
        self.A = np.array([[0.0, 1.0], [-wn * wn, -2.0 * p.zeta * wn]])
        self.B = np.array([[0.0], [p.K * wn * wn]])
        self._disc: dict[float, tuple[Array, Array]] = {}

    def lateral_force(self, u: ArrayLike) -> float:
        """f_y = seat_ay + g cos(theta) sin(phi), the seat's lateral specific force in body
        axes."""
        return float(u[U_AY]) + lateral_gravity(u, self.params.gravity)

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
        return rolled_head_outputs(np.asarray(u, dtype=float), self.params, float(x[0]),
                                   float(x[1]))


# -- module-level functions of the contract (docs/architecture.md) -----------------------
model_for, initial_state, derivatives, outputs, step = contract_functions(HeadRollModel)

# INPUT_NAMES, OUTPUT_NAMES, OUTPUT_UNITS: the port of the rigid passenger, whose body this is.
__all__ = ["INPUT_NAMES", "OUTPUT_NAMES", "OUTPUT_UNITS", "STATE_NAMES", "FIT_PROVENANCE",
           "HeadRollParams", "HeadRollModel", "foh_discretize",
           "model_for", "initial_state", "derivatives", "outputs", "step"]
