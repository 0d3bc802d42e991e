"""Passive controller core: both commands stay exactly 0, so a ride with it reproduces the ride
without a controller bit for bit (the baseline every other controller is compared with)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controller_fmus.common.core import Array, command_outputs


@dataclass(frozen=True)
class PassiveParams:
    """No parameters: the passive car has no actuator."""

    def validate(self) -> PassiveParams:
        return self


class PassiveModel:
    def __init__(self, params: PassiveParams) -> None:
        self.params = params

    def initial_state(self) -> Array:
        return np.zeros(2)

    def step(self, x: Array, u0: Array, u1: Array, h: float) -> Array:
        return x

    def outputs(self, x: Array, u: Array) -> Array:
        return command_outputs(x)
