"""The vehicle core with its tilting seat (the model the Vehicle FMU steps).

Inputs are the core's (vehicle_fmu.dynamics.INPUT_NAMES) and ``seat_tilt_cmd`` (rad) last;
the state is the core's and (tilt rate, tilt acceleration); the outputs are the core's, then
:data:`TILT_OUTPUTS`, then the seat port in the tilted seat's axes (:data:`TILTED`,
vehicle_fmu.seat.tilted_seat_port). The tilt's rate is the slope of the command's first-order
hold over the step, and its acceleration the change of that slope from the step before over
the step (vehicle_fmu/vehicle_slave.py explains why).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mscosim_slave.jit import jit, nonfinite
from vehicle_fmu.dynamics import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    VehicleModel,
    _advance,
    _outputs,
)
from vehicle_fmu.params import VehicleParams
from vehicle_fmu.seat import SEAT_PORT, tilted_port, tilted_seat_port

#: The seat port the passenger gets: each SEAT_PORT name in the tilted seat's axes.
TILTED = tuple(f"tilted_{name}" for name in SEAT_PORT)
TILT_OUTPUTS = ("seat_tilt", "seat_tilt_rate", "seat_tilt_acc")
_PORT = tuple(OUTPUT_NAMES.index(n) for n in SEAT_PORT)
_SEAT_VX = OUTPUT_NAMES.index("seat_vx")
_YAW_ACC = OUTPUT_NAMES.index("yaw_acc")
_N_IN = len(INPUT_NAMES)  # the tilt command's index
_N_X = len(STATE_NAMES)  # the tilt rate's index; the tilt acceleration's is one more
_N_Y = len(OUTPUT_NAMES)  # the first tilt output's index; the tilted port starts 3 later


@jit
def _advance_seat(ops, io, h: float) -> float:
    """The FMU's step (TiltingSeatVehicle.kernel): the core's step and the tilt states from
    x into xn, then, if the new state is finite, its outputs into y, xn into x and u1 into
    u0. Returns a number that is not finite if a new state or an input is not."""
    k, d = ops
    x, u0, u1, xn, y = io
    total = _advance(k, x, u0, u1, h, 0, xn)
    tilt = u1[_N_IN]
    rate = (tilt - u0[_N_IN]) / h
    acc = (rate - x[_N_X]) / h
    xn[_N_X], xn[_N_X + 1] = rate, acc
    total += rate + acc + nonfinite(u1)
    if not math.isfinite(total):
        return total
    _outputs(k, xn, u1, y)
    y[_N_Y], y[_N_Y + 1], y[_N_Y + 2] = tilt, rate, acc
    o = _N_Y + 3
    if tilt == 0.0 and rate == 0.0 and acc == 0.0:  # a level seat: the port bit for bit
        for i in range(len(_PORT)):
            y[o + i] = y[_PORT[i]]
    else:
        p = _PORT
        port = tilted_port(y[p[0]], y[p[1]], y[p[2]], y[p[3]], y[p[4]], y[p[5]], y[p[6]],
                           y[p[7]], y[p[8]], y[p[9]], y[p[10]], y[p[11]], y[_SEAT_VX],
                           y[_YAW_ACC], tilt, rate, acc, d)
        for i in range(len(_PORT)):
            y[o + i] = port[i]
    x[:] = xn
    u0[:] = u1
    return total


class TiltingSeatVehicle:
    """The vehicle core with its tilting seat (module docstring)."""

    def __init__(self, params: VehicleParams) -> None:
        self.core = VehicleModel(params)
        self.axis_height = params.tilt_axis_height

    def initial_state(self) -> np.ndarray:
        return np.concatenate([self.core.initial_state(), np.zeros(2)])

    def step(self, x: np.ndarray, u0: np.ndarray, u1: np.ndarray, h: float) -> np.ndarray:
        xc = self.core.step(x[:-2], u0[:_N_IN], u1[:_N_IN], h)
        rate = (float(u1[-1]) - float(u0[-1])) / h
        return np.concatenate([xc, [rate, (rate - float(x[-2])) / h]])

    def outputs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        y = self.core.outputs(x[:-2], u[:_N_IN])
        tilt = [float(u[-1]), float(x[-2]), float(x[-1])]
        port = y[list(_PORT)]
        if tilt != [0.0, 0.0, 0.0]:  # a level seat passes the port on bit for bit
            port = np.array(tilted_seat_port(port.tolist(), float(y[_SEAT_VX]),
                                             float(y[_YAW_ACC]), *tilt, self.axis_height))
        return np.concatenate([y, tilt, port])

    def kernel(self, h: float) -> tuple[Any, tuple[Any, ...]]:
        """The FMU's fused step (mscosim_slave.core_slave.FusedModel); the same for every ``h``."""
        return _advance_seat, (self.core._k, float(self.axis_height))
