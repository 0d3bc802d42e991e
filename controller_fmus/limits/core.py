"""The car's actuator limits: the commands a controller sends, clipped to what the car takes.

A controller FMU states its own actuator's limits (controller_fmus.common.actuator); the car
has its own, which a third-party controller may exceed. This core sits between the two: it
passes each demand through, clipped to +-its maximum, and integrates the time during which
any demand was clipped (the summary's ``actuator_clipped_s``). No state but that clock: the
outputs follow the inputs within the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

INPUT_NAMES = ("roll_moment_demand", "seat_tilt_demand")
OUTPUT_NAMES = ("roll_moment_cmd", "seat_tilt_cmd", "clipped_time")


@dataclass(frozen=True)
class LimitsParams:
    """The largest |command| the car accepts."""

    roll_moment_max: float = 4_000.0
    """N.m. Chosen: 1.35 times the moment that holds the body flat at 0.5 g,
    m_s (h_cg - h_rc) 0.5 g = 2.96 kN.m, a bound on what two axle stabilisers deliver."""
    seat_tilt_max: float = 0.5
    """rad. The tilting seat's stroke (28.6 deg), chosen to follow CASE2-2's 0.5 g at full
    compensation (docs/controllers.md)."""

    def validate(self) -> LimitsParams:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{f.name} = {value!r} must be finite and > 0")
        return self


class LimitsModel:
    """State: [clipped time (s)]."""

    def __init__(self, params: LimitsParams) -> None:
        self.p = params
        self._max = np.array([params.roll_moment_max, params.seat_tilt_max])

    def initial_state(self) -> Array:
        return np.zeros(1)

    def step(self, x: Array, u0: Array, u1: Array, h: float) -> Array:
        clipped = bool(np.any(np.abs(u1) > self._max))
        return x + h if clipped else x.copy()

    def outputs(self, x: Array, u: Array) -> Array:
        return np.array([*np.clip(u, -self._max, self._max), x[0]])
