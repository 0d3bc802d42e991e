"""The part every reference controller core shares: the state layout and the step frame.

State ``x`` = (delivered roll moment N.m, delivered seat tilt rad, controller's own states...);
the outputs are the first two. ``step`` is fed the inputs ``u1``: the vehicle's outputs at the
start of the step (the master samples them), and the demand computed from them passes through
the actuator model of :mod:`controller_fmus.common.actuator`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from controller_fmus.common.ports import INPUT_NAMES

Array = NDArray[np.float64]

U = {name: i for i, name in enumerate(INPUT_NAMES)}
"""Index of each input in an input vector (order of controller_fmus.common.ports.INPUT_NAMES)."""


def command_outputs(x: Array) -> Array:
    """(roll_moment_cmd, seat_tilt_cmd) of a state."""
    return np.array([x[0], x[1]])
