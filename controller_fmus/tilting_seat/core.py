"""Tilting-seat controller core.

The seat rolls relative to the body about x through the seat point. The lateral specific force
the body-fixed seat feels is f_y = a_y + g sin(phi), the vertical f_z = a_z + g cos(phi) (a the
seat's inertial acceleration in body axes, phi the body roll); a seat tilted by theta feels
f_y cos(theta) + f_z sin(theta) sideways, which is zero for theta = -atan(f_y / f_z). The
demand is ``compensation`` times that angle (1 = full compensation in a steady turn, body roll
included; tilting trains compensate about half, Förstberg 2000), low-pass filtered at
``filter_hz`` (first order, exact over the step), then delivered through an actuator with
magnitude, rate and bandwidth limits (:mod:`controller_fmus.common.actuator`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller_fmus.common.actuator import ActuatorLimits, actuator_step
from controller_fmus.common.core import Array, U, command_outputs


@dataclass(frozen=True)
class TiltingSeatParams:
    """Compensation, filter and actuator limits (SI)."""

    compensation: float = 0.5
    """-. Fraction of the lateral specific force tilted away: 0.5, the partial compensation
    that lowered sickness in tilting trains (Förstberg 2000: about 50-55 %)."""
    filter_hz: float = 2.0
    """Hz. Corner of the demand's low-pass filter: chosen to pass the seed's 0.3 Hz weaving with
    8.5 deg of lag while cutting the roll mode's (1.5 Hz and up) ripple."""
    tilt_peak: float = 0.5
    """rad. Largest tilt (28.6 deg). Chosen so full compensation follows CASE2-2 (about
    0.47 rad amplitude at its 0.5 g); tilting trains tilt the car body by up to about 8 deg,
    so this is a study value, not a product's."""
    tilt_rate: float = 1.5
    """rad/s. Largest tilt rate (86 deg/s): CASE2-2 at full compensation needs 0.9 rad/s."""
    tilt_bandwidth_hz: float = 3.0
    """Hz. Actuator bandwidth (first-order corner), chosen well above the 0.3 Hz weaving."""
    gravity: float = 9.81
    """m/s2. Gravitational acceleration (the vehicle's value)."""

    def limits(self) -> ActuatorLimits:
        return ActuatorLimits(self.tilt_peak, self.tilt_rate, self.tilt_bandwidth_hz)

    def validate(self) -> TiltingSeatParams:
        if not (math.isfinite(self.compensation) and -2.0 <= self.compensation <= 2.0):
            raise ValueError(f"compensation = {self.compensation!r} must lie in [-2, 2] "
                             "(1 = full compensation)")
        for name in ("filter_hz", "gravity"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} = {getattr(self, name)!r} must be finite and > 0")
        self.limits().validate("tilt")
        return self


def tilt_demand(p: TiltingSeatParams, u: Array) -> float:
    """Demanded tilt (rad) from the vehicle's outputs ``u``: -compensation atan(f_y / f_z)."""
    phi = float(u[U["roll"]])
    f_y = float(u[U["seat_ay"]]) + p.gravity * math.sin(phi)
    f_z = float(u[U["seat_az"]]) + p.gravity * math.cos(phi)
    return -p.compensation * math.atan2(f_y, f_z)


class TiltingSeatModel:
    """State (roll moment 0, delivered tilt, filtered demand)."""

    def __init__(self, params: TiltingSeatParams) -> None:
        self.params = params
        self._lim = params.limits()

    def initial_state(self) -> Array:
        return np.zeros(3)

    def step(self, x: Array, u0: Array, u1: Array, h: float) -> Array:
        p = self.params
        alpha = 1.0 - math.exp(-2.0 * math.pi * p.filter_hz * h)
        filtered = float(x[2]) + alpha * (tilt_demand(p, u1) - float(x[2]))
        return np.array([0.0, actuator_step(float(x[1]), filtered, self._lim, h), filtered])

    def outputs(self, x: Array, u: Array) -> Array:
        return command_outputs(x)
