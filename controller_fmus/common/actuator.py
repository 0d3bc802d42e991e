"""An actuator between a controller's demand and what it delivers: saturation, first-order
bandwidth and rate limit (the three limits every reference controller states).

The delivered value y follows the demand clipped to +-peak through a first-order lag of corner
frequency ``bandwidth_hz`` (exact discretisation over the step), and moves at most ``rate``
per second. All three act in the controller, so the command the vehicle receives is what an
actuator with those limits could deliver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ActuatorLimits:
    """Magnitude (unit of the command), rate (unit/s) and bandwidth (Hz) of one actuator."""

    peak: float
    rate: float
    bandwidth_hz: float

    def validate(self, name: str) -> ActuatorLimits:
        for field, value in (("peak", self.peak), ("rate", self.rate),
                             ("bandwidth_hz", self.bandwidth_hz)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name}_{field} = {value!r} must be finite and > 0")
        return self


def actuator_step(y: float, demand: float, lim: ActuatorLimits, h: float) -> float:
    """The delivered value one step of ``h`` s later, starting from ``y``."""
    target = min(max(demand, -lim.peak), lim.peak)
    dy = (target - y) * (1.0 - math.exp(-2.0 * math.pi * lim.bandwidth_hz * h))
    step = lim.rate * h
    return y + min(max(dy, -step), step)
