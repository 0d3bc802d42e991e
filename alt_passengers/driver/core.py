r"""Physics core of the anticipating passenger (a driver) who tilts the head into the turn
and against braking and accelerating.

Knows nothing about FMI (see docs/architecture.md for the contract).

Model
-----
Wada et al. (2012) report that drivers tilt the head toward the centre of a turn, while
passive passengers' heads roll outward (as the 12-DOF passenger's does: in a left turn,
seat_ay > 0, its head rolls right side down, head_roll_rel > 0 in ISO 8855). Here the body is
the rigid passenger of ``alt_passengers.rigid`` and the head rolls relative to the body toward

    theta_target = -gain * atan2(seat_ay, g)

with seat_ay the seat's lateral inertial acceleration in body axes (gravity excluded, so the
body's own roll does not enter: the target is the direction of the gravito-inertial vertical
of a level car). Left turn: seat_ay > 0, theta_target < 0, the head tilts left, into the turn.
``gain`` = 1 (default) aligns the head, relative to the body, with that gravito-inertial
vertical; 0 gives the rigid passenger. The head follows the target through a first-order lag
of time constant ``tau`` (head actuation):

    tau theta' = theta_target(u) - theta.

The same anticipation acts fore and aft: the head pitches relative to the body (beta, nose
down positive, right-hand about y left) so that its up axis follows the fore-aft specific
force (seat_ax, ., g) of a level car,

    beta_target = pitch_gain * atan2(seat_ax, g),    pitch_tau beta' = beta_target(u) - beta.

Braking (seat_ax < 0): the gravito-inertial force tilts forward-down, the specific force
backward-up, and the head pitches back, nose up (beta < 0); accelerating, nose down.
``pitch_gain`` and ``pitch_tau`` are their own parameters; their defaults equal the roll's
(gain 1, 0.2 s): the project has no measurement of drivers' head pitch under braking, and
the same vestibulo-collic anticipation is assumed on both axes. ``pitch_gain`` = 0 gives the
rigid head in pitch.

``step`` integrates both lags exactly with their targets linear across the step (first-order
hold, closed form with expm1), so any step is stable; the targets are evaluated at u0 and u1.

Outputs. The rigid passenger's head specific force in body axes (alt_passengers.rigid.core),
f_b = (seat_ax - g sin(theta_p) + (pitch_acc + roll_rate yaw_rate) head_height,
seat_ay + g cos(theta_p) sin(phi) - roll_acc head_height, seat_az + g cos(theta_p) cos(phi))
(theta_p the body pitch), goes to head axes through the head's pitch beta about the body's y
axis, then its roll theta about its own x axis (passenger_fmu.seat_motion.head_axes), exactly;
the head rotates about its centre (head_y_rel = 0). head_roll = phi + theta and head_pitch =
theta_p + beta (small-angle sums), head_roll_rel = theta, with theta' = (theta_target -
theta) / tau and beta' = (beta_target - beta) / pitch_tau. With gain = pitch_gain = 1 a
steady turn or braking leaves no lateral or fore-aft specific force in head axes. Seat
reactions are the rigid passenger's.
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
from passenger_fmu.core import contract_functions
from passenger_fmu.seat_motion import U_AX, U_AY

Array = NDArray[np.float64]

STATE_NAMES: tuple[str, ...] = ("theta", "beta")
"""Head roll and head pitch relative to the body (rad)."""


@dataclass(frozen=True)
class _HeadTilt:
    """The head's tilt into the turn: the fields of :class:`DriverParams` ahead of the body."""

    gain: float = parameter(1.0, "1",
                            "head tilt into the turn as a fraction of the gravito-inertial tilt "
                            "atan(seat_ay/g) (1: head aligned with it, 0: rigid head)")
    tau: float = parameter(0.2, "s",
                           "time constant of the head actuation lag (assumed, not fitted)")
    pitch_gain: float = parameter(
        1.0, "1", "head pitch against the fore-aft acceleration as a fraction of the "
        "gravito-inertial tilt atan(seat_ax/g) (1: aligned, 0: rigid; assumed equal to gain)")
    pitch_tau: float = parameter(
        0.2, "s", "time constant of the head pitch lag (assumed equal to tau, not fitted)")


@dataclass(frozen=True)
class DriverParams(RigidParams, _HeadTilt):
    """Parameters of the anticipating passenger (SI units). Body defaults: the 12-DOF default
    occupant lumped into one rigid body (alt_passengers.rigid.RigidParams). Fields: gain, tau, then
    the body's."""

    POSITIVE: ClassVar[tuple[str, ...]] = ("tau", "pitch_tau", *RigidParams.POSITIVE)

    def check_model(self) -> None:
        for name in ("gain", "pitch_gain"):
            if not 0.0 <= getattr(self, name) <= 2.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be within [0, 2] (1: "
                                 "head aligned with the gravito-inertial vertical)")


def _lag_coefficients(h: float, tau: float) -> tuple[float, float, float]:
    """(Phi, G0, G1) of tau x' = target - x over ``h`` with the target linear across it."""
    one_minus_phi = -math.expm1(-h / tau)
    g1 = 1.0 - tau * one_minus_phi / h
    return (1.0 - one_minus_phi, one_minus_phi - g1, g1)


class DriverModel:
    """The anticipating passenger for one validated parameter set."""

    def __init__(self, p: DriverParams) -> None:
        self.params = p.validate()
        self._last_h = math.nan
        self._coef = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def target(self, u: ArrayLike) -> float:
        """theta_target = -gain atan2(seat_ay, g), rad."""
        p = self.params
        return -p.gain * math.atan2(float(u[U_AY]), p.gravity)

    def pitch_target(self, u: ArrayLike) -> float:
        """beta_target = pitch_gain atan2(seat_ax, g), rad (nose down positive)."""
        p = self.params
        return p.pitch_gain * math.atan2(float(u[U_AX]), p.gravity)

    def initial_state(self) -> Array:
        return np.zeros(2)

    def derivatives(self, x: ArrayLike, u: ArrayLike) -> Array:
        p = self.params
        return np.array([(self.target(u) - float(x[0])) / p.tau,
                         (self.pitch_target(u) - float(x[1])) / p.pitch_tau])

    def discrete(self, h: float) -> tuple[tuple[float, float, float], ...]:
        """((Phi, G0, G1) of the roll lag, the same of the pitch lag): x(h) = Phi x(0)
        + G0 target0 + G1 target1."""
        if h != self._last_h:
            if not (h > 0.0 and math.isfinite(h)):
                raise ValueError(f"passenger step size h={h!r} s must be finite and > 0")
            p = self.params
            self._coef = (_lag_coefficients(h, p.tau), _lag_coefficients(h, p.pitch_tau))
            self._last_h = h
        return self._coef

    def step(self, x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float) -> Array:
        (phi, g0, g1), (phi_p, g0_p, g1_p) = self.discrete(float(h))
        return np.array([
            phi * float(x[0]) + g0 * self.target(u0) + g1 * self.target(u1),
            phi_p * float(x[1]) + g0_p * self.pitch_target(u0) + g1_p * self.pitch_target(u1),
        ])

    def outputs(self, x: ArrayLike, u: ArrayLike) -> Array:
        u = np.asarray(u, dtype=float)
        p = self.params
        th, beta = float(x[0]), float(x[1])
        return rolled_head_outputs(u, p, th, (self.target(u) - th) / p.tau, beta,
                                   (self.pitch_target(u) - beta) / p.pitch_tau)


# -- module-level functions of the contract (docs/architecture.md) -----------------------
model_for, initial_state, derivatives, outputs, step = contract_functions(DriverModel)

# INPUT_NAMES, OUTPUT_NAMES, OUTPUT_UNITS: the port of the rigid passenger, whose body this is.
__all__ = ["INPUT_NAMES", "OUTPUT_NAMES", "OUTPUT_UNITS", "STATE_NAMES", "DriverParams",
           "DriverModel", "model_for", "initial_state", "derivatives", "outputs", "step"]
