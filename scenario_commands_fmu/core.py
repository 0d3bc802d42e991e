"""The commands of a scenario without a route: its steering and its speed profile.

A scenario's steering (docs/scenarios.md) is a known function of time, and its speed profile
is followed by the master's speed controller (orchestrator/inputs/speed_profile.py)

    ax_cmd = a_ff(t) + k_speed (v_ref(t) - U),   a_ff = a_ref + tau_ax da_ref/dt,

with U the vehicle's speed of the step before. This core holds both as a table sampled on the
scenario's step grid (columns ``time, steer`` or ``time, steer, speed, accel``: s, rad, m/s,
m/s^2; ``accel`` is a_ff) and evaluates it at the end of each step, ``t + h + lead``. Linear
interpolation between grid points is exact where the master samples (the grid points), so
the FMU gives a host the numbers the orchestrator's master computes.

``lead`` shifts the table forward: a Jacobi master (FMPy's SSP master, its container FMU)
hands a source's output to the vehicle one step after the source computed it, and the
vehicle takes its inputs as end-of-step values; ``lead = h`` puts the command the
orchestrator gives the vehicle for [t, t + h] into that step (docs/ssp.md). The state is the
clock: the core step gets the step length, not the time.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

from mscosim_slave.csv_table import read_table

Array = NDArray[np.float64]

INPUT_NAMES = ("speed",)
OUTPUT_NAMES = ("steer", "ax_cmd")
STEER_COLUMNS = ("time", "steer")
SPEED_COLUMNS = ("time", "steer", "speed", "accel")


@dataclass(frozen=True)
class CommandsParams:
    """Command source parameters (SI units)."""

    speed_gain: float = 0.5
    """1/s. Speed-error gain of the speed controller, the master's default
    (orchestrator/inputs/speed_profile.py DEFAULT_GAIN: a 2 s time constant)."""
    lead: float = 0.0
    """s. Time shift of the table: 0 for a master that feeds the vehicle in the same step,
    one communication step for a Jacobi master (module docstring)."""
    initial_speed: float = 0.0
    """m/s. The vehicle's speed at t = 0, taken in the first step instead of the ``speed``
    input when > 0: FMPy's SSP master starts its connections at 0 and its container copies
    them before the vehicle has computed its outputs, so the first step would see a car at
    rest and command k_speed v_ref of acceleration. 0 trusts the input."""

    def validate(self) -> CommandsParams:
        for f in fields(self):
            value = getattr(self, f.name)
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"{f.name} = {value} must be finite and >= 0")
        return self


@dataclass(frozen=True)
class CommandTable:
    """Commands on a time grid; ``speed`` and ``accel`` are None without a speed profile."""

    time: Array
    steer: Array
    speed: Array | None = None
    accel: Array | None = None

    def to_text(self) -> str:
        cols = [self.time, self.steer]
        header = STEER_COLUMNS
        if self.speed is not None and self.accel is not None:
            cols += [self.speed, self.accel]
            header = SPEED_COLUMNS
        buf = io.StringIO()
        # repr precision: the FMU must reproduce the master's numbers, not round them.
        np.savetxt(buf, np.column_stack(cols), fmt="%.17g", delimiter=",",
                   header=",".join(header), comments="")
        return buf.getvalue()

    @classmethod
    def from_text(cls, text: str) -> CommandTable:
        """Parse :meth:`to_text`'s CSV; ValueError names what is wrong."""
        lines = text.strip().splitlines()
        if not lines:
            raise ValueError("the command table is empty; set the String parameter 'table' or "
                             "ship resources/commands.csv (columns "
                             f"{','.join(STEER_COLUMNS)} or {','.join(SPEED_COLUMNS)})")
        header, data = read_table(lines, "command table", (STEER_COLUMNS, SPEED_COLUMNS))
        if not np.isfinite(data).all():
            raise ValueError("command table has a value that is not finite")
        if not np.all(np.diff(data[:, 0]) > 0):
            raise ValueError("command table: time must increase")
        cols = [data[:, i].copy() for i in range(data.shape[1])]
        return cls(*cols)


def _next_time(t: float, h: float) -> float:
    """t + h, on the fixed-step grid k h where t is on it: a clock summed step by step drifts
    off the table's grid points by rounding, and interpolating there would change the
    commands' last bits against a master that samples the grid."""
    k = round(t / h)
    return (k + 1) * h if abs(k * h - t) <= 1e-9 * h else t + h


class CommandsModel:
    """The command source. State: [t, U], the clock (s) from the start of the experiment and
    the vehicle speed fed back (m/s): the input of the step, the initial speed in the first."""

    def __init__(self, params: CommandsParams, table: CommandTable) -> None:
        self.p = params
        self.table = table
        # The grid as lists: a master samples the table's own points, where a lookup gives
        # what np.interp gives there (the point's value) at a fraction of the cost.
        self._time = table.time.tolist()
        self._dt = self._time[1] - self._time[0] if len(self._time) > 1 else 1.0
        self._cols = [c.tolist() if c is not None else None
                      for c in (table.steer, table.accel, table.speed)]

    def initial_state(self) -> Array:
        return np.array([0.0, self.p.initial_speed])

    def step(self, x: Array, u0: Array, u1: Array, h: float) -> Array:
        # x[1]: the speed the controller feeds back, the input from the second step on.
        first = x[0] == 0.0 and self.p.initial_speed > 0
        return np.array([_next_time(float(x[0]), h), x[1] if first else u1[0]])

    def _value(self, column: int, t: float) -> float:
        values = self._cols[column]
        i = round(t / self._dt)
        if 0 <= i < len(self._time) and self._time[i] == t:
            return values[i]
        array = (self.table.steer, self.table.accel, self.table.speed)[column]
        return float(np.interp(t, self.table.time, array))

    def _commands(self, t: float, speed: float) -> tuple[float, float]:
        """(steer, ax_cmd) at table time ``t`` with the fed-back ``speed``."""
        steer = self._value(0, t)
        if self._cols[1] is None:
            return steer, 0.0
        ax = self._value(1, t) + self.p.speed_gain * (self._value(2, t) - speed)
        return steer, ax

    def outputs(self, x: Array, u: Array) -> Array:
        # At initialisation (no step yet, no initial_speed) the input is all there is.
        speed = float(x[1]) if x[0] > 0.0 or self.p.initial_speed > 0 else float(u[0])
        return np.array(self._commands(float(x[0]) + self.p.lead, speed))

    def kernel(self, h: float):
        """The fused step (mscosim_slave.core_slave.FusedModel): plain Python on floats, the
        numbers of :meth:`step` and :meth:`outputs`."""
        return self._advance, ()

    def _advance(self, ops: tuple[()], io: tuple, h: float) -> float:
        x, u0, u1, _, y = io
        u = float(u1[0])
        if u - u != 0.0:
            return math.nan
        t0 = float(x[0])
        speed = float(x[1]) if t0 == 0.0 and self.p.initial_speed > 0 else u
        t = _next_time(t0, h)
        y[0], y[1] = self._commands(t + self.p.lead, speed)
        x[0], x[1] = t, speed
        u0[0] = u
        return t + speed
