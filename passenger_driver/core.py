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
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passenger_fmu.core import contract_functions
from passenger_rigid.core import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    U_AY,
    RigidParams,
    parameter,
    rolled_head_outputs,
)

Array = NDArray[np.float64]

STATE_NAMES: tuple[str, ...] = ("theta",)
"""Head roll relative to the body (rad)."""


@dataclass(frozen=True)
class _HeadTilt:
    """The head's tilt into the turn: the fields of :class:`DriverParams` ahead of the body."""

    gain: float = parameter(1.0, "1",
                            "head tilt into the turn as a fraction of the gravito-inertial tilt "
                            "atan(seat_ay/g) (1: head aligned with it, 0: rigid head)")
    tau: float = parameter(0.2, "s",
                           "time constant of the head actuation lag (assumed, not fitted)")


@dataclass(frozen=True)
class DriverParams(RigidParams, _HeadTilt):
    """Parameters of the anticipating passenger (SI units). Body defaults: the 12-DOF default
    occupant lumped into one rigid body (passenger_rigid.RigidParams). Fields: gain, tau, then
    the body's."""

    POSITIVE: ClassVar[tuple[str, ...]] = ("tau", *RigidParams.POSITIVE)

    def check_model(self) -> None:
        if not 0.0 <= self.gain <= 2.0:
            raise ValueError(f"gain={self.gain!r} must be within [0, 2] (1: head aligned with "
                             "the gravito-inertial vertical)")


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
        u = np.asarray(u, dtype=float)
        th = float(x[0])
        return rolled_head_outputs(u, self.params, th, (self.target(u) - th) / self.params.tau)


# -- module-level functions of the contract (docs/architecture.md) -----------------------
model_for, initial_state, derivatives, outputs, step = contract_functions(DriverModel)

# INPUT_NAMES, OUTPUT_NAMES, OUTPUT_UNITS: the port of the rigid passenger, whose body this is.
__all__ = ["INPUT_NAMES", "OUTPUT_NAMES", "OUTPUT_UNITS", "STATE_NAMES", "DriverParams",
           "DriverModel", "model_for", "initial_state", "derivatives", "outputs", "step"]
