"""Active anti-roll ("flat ride") controller core.

Demand M = -(k_roll phi + c_roll p) on the body about +x (phi the body roll, positive right
side down, p its rate), delivered through an actuator with magnitude, rate and bandwidth
limits (:mod:`controller_fmus.common.actuator`). A positive k_roll adds roll stiffness: in a steady
turn the body roll falls from m_s h' a_y / K' to m_s h' a_y / (K' + k_roll), K' the passive
roll stiffness less the pendulum term m_s g h' (docs/controllers.md). A negative k_roll rolls
the body into the curve (|k_roll| > K' would need the moment to hold the body up, which the
magnitude limit bounds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller_fmus.common.actuator import ActuatorLimits, actuator_step
from controller_fmus.common.core import Array, U, command_outputs


@dataclass(frozen=True)
class ActiveRollParams:
    """Gains and actuator limits (SI)."""

    k_roll: float = 60_000.0
    """N.m/rad. Roll-angle gain. 60 kN.m/rad is about the sedan's own net roll stiffness
    K' = 67.9 kN.m/rad (docs/controllers.md), so it roughly halves the body roll."""
    c_roll: float = 3_000.0
    """N.m.s/rad. Roll-rate gain: adds damping to the roll mode (about 1.5 Hz); 3 kN.m.s/rad
    is of the order of the passive dampers' roll damping (c_susp track^2 / 2 per axle)."""
    roll_moment_peak: float = 3_000.0
    """N.m. Largest moment. Chosen: the moment that holds the sedan's body flat at 0.5 g is
    m_s (h_cg - h_rc) 0.5 g = 2.96 kN.m; electromechanical stabilisers of production cars
    are quoted at about 1 to 1.5 kN.m per axle, two axles."""
    roll_moment_rate: float = 20_000.0
    """N.m/s. Largest moment rate: full moment in 0.15 s (chosen, an electric motor with a
    gearbox; fast against the 0.3 Hz weaving of the seed's cases)."""
    roll_moment_bandwidth_hz: float = 5.0
    """Hz. Actuator bandwidth (first-order corner): chosen above the roll mode (about 1.5 Hz)
    so the loop can damp it."""

    def limits(self) -> ActuatorLimits:
        return ActuatorLimits(self.roll_moment_peak, self.roll_moment_rate,
                              self.roll_moment_bandwidth_hz)

    def validate(self) -> ActiveRollParams:
        for name in ("k_roll", "c_roll"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} = {getattr(self, name)!r} must be finite")
        self.limits().validate("roll_moment")
        return self


class ActiveRollModel:
    def __init__(self, params: ActiveRollParams) -> None:
        self.params = params
        self._lim = params.limits()

    def initial_state(self) -> Array:
        return np.zeros(2)

    def step(self, x: Array, u0: Array, u1: Array, h: float) -> Array:
        p = self.params
        demand = -(p.k_roll * float(u1[U["roll"]]) + p.c_roll * float(u1[U["roll_rate"]]))
        return np.array([actuator_step(float(x[0]), demand, self._lim, h), 0.0])

    def outputs(self, x: Array, u: Array) -> Array:
        return command_outputs(x)
