r"""Physics core of the recorded vehicle: a measured car motion played back at the seat.

Knows nothing about FMI (docs/architecture.md). The vehicle role without a vehicle model: the
motion comes from an IMU log, already turned into vehicle axes, resampled on the
communication grid and tabulated by ``orchestrator.recordings.imu_replay`` (docs/recorded.md); this
core reads the table at the current time and moves the measurement from the sensor to the seat.

Table (the String parameter ``recording`` of the FMU, CSV text, SI units, vehicle axes ISO 8855
x forward, y left, z up): ``time`` (s), the specific force at the sensor ``f_x, f_y, f_z``
(m/s^2, gravity included: (0, 0, +g) at rest on level ground), the body's angular velocity
``w_x, w_y, w_z`` (rad/s; roll, pitch and yaw rate), its angular acceleration
``dw_x, dw_y, dw_z`` (rad/s^2), the body's ``roll`` and ``pitch`` (rad, roll positive right
side down, pitch positive nose down) and the forward ``speed`` (m/s). Between rows the table is
interpolated linearly (the same first-order hold the FMUs apply to their inputs).

Rigid lever arm. The body is rigid; a point at r from the sensor (body axes) accelerates by
a_P = a_S + alpha x r + omega x (omega x r), and gravity is the same at both points, so the
specific force moves the same way:

    f_P = f_S + alpha x r + omega x (omega x r).

Gravity. The seat port carries inertial accelerations with gravity excluded (vehicle_fmu.seat);
the passenger adds back g (-sin theta, cos theta sin phi, cos theta cos phi) from the port's
roll and pitch (passenger_fmu.seat_motion). The core therefore outputs

    seat_a = f_seat - g (-sin theta, cos theta sin phi, cos theta cos phi),

so the passenger feels exactly the measured specific force whatever the attitude estimate:
roll and pitch only decide how it is split between gravity and acceleration (the head_roll and
head_pitch outputs and the ISO 2631 dose see the split; the SVC model sees only the sum).

The only state is the time, so ``step`` is exact for any step size.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mscosim_slave.csv_table import read_table

Array = NDArray[np.float64]

TABLE_COLUMNS: tuple[str, ...] = (
    "time", "f_x", "f_y", "f_z", "w_x", "w_y", "w_z", "dw_x", "dw_y", "dw_z", "roll", "pitch",
    "speed",
)
"""Columns of the motion table, in this order (units in the module docstring)."""

INPUT_NAMES: tuple[str, ...] = ("steer", "ext_force_y", "ext_force_z", "ext_moment_x")
"""The vehicle role's inputs; declared for the port contract, not used (the motion is given)."""

OUTPUT_NAMES: tuple[str, ...] = (
    "seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate", "roll_acc", "yaw_rate",
    "lat_acc", "lat_vel", "seat_ax", "pitch", "pitch_rate", "pitch_acc", "speed", "long_acc",
    "yaw_acc", "heave_acc", "seat_fx", "seat_fy", "seat_fz",
)
STATE_NAMES: tuple[str, ...] = ("time",)


def parameter(default: float, unit: str, doc: str) -> Any:
    """A parameter field: default, SI unit and description (the FMU variable's)."""
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class RecordedParams:
    """Where the sensor and the seat are, and gravity (SI units, vehicle axes from the CG).

    The seat defaults are those of ``vehicle_fmu.params.VehicleParams`` (the seed's
    right-hand front seat), so a scenario puts the passenger where the vehicle model does.
    ``initial_speed`` and ``mu`` exist for the vehicle role's contract only.
    """

    seat_x: float = parameter(0.1, "m", "seat point ahead of the CG")
    seat_y: float = parameter(-0.37, "m", "seat point left of the CG (negative: right seat)")
    seat_z: float = parameter(0.0, "m", "seat point above the CG")
    sensor_x: float = parameter(0.0, "m", "IMU ahead of the CG")
    sensor_y: float = parameter(0.0, "m", "IMU left of the CG")
    sensor_z: float = parameter(0.0, "m", "IMU above the CG")
    gravity: float = parameter(9.81, "m/s2", "gravity the passenger adds back from roll and "
                               "pitch (any value: it cancels in the seat's specific force)")
    initial_speed: float = parameter(0.0, "m/s", "not used: the speed is recorded")
    mu: float = parameter(0.9, "1", "not used: no tyres")

    def validate(self) -> RecordedParams:
        """Return self; raise ValueError naming the first non-finite or unphysical field."""
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"{f.name}={value!r} must be a finite number "
                                 f"({f.metadata['unit']})")
        if not self.gravity > 0.0:
            raise ValueError(f"gravity={self.gravity!r} must be > 0 m/s2")
        return self

    @property
    def lever_arm(self) -> Array:
        """r from the sensor to the seat point (m, body axes)."""
        return np.array([self.seat_x - self.sensor_x, self.seat_y - self.sensor_y,
                         self.seat_z - self.sensor_z])

    @property
    def sensor_to_cg(self) -> Array:
        return -np.array([self.sensor_x, self.sensor_y, self.sensor_z])


def transfer(f: Array, omega: Array, alpha: Array, r: Array) -> Array:
    """Specific force (m/s^2) at the point r (m) from the sensor, rigid body:
    f + alpha x r + omega x (omega x r). Works row-wise on (n, 3) arrays too."""
    return f + np.cross(alpha, r) + np.cross(omega, np.cross(omega, r))


def gravity_body(roll: Any, pitch: Any, g: float) -> Array:
    """Reaction to gravity in body axes (m/s^2): g (-sin theta, cos theta sin phi,
    cos theta cos phi); the last axis holds the components."""
    roll, pitch = np.asarray(roll, dtype=float), np.asarray(pitch, dtype=float)
    c = g * np.cos(pitch)
    return np.stack([-g * np.sin(pitch), c * np.sin(roll), c * np.cos(roll)], axis=-1)


@dataclass(frozen=True)
class MotionTable:
    """The recorded motion on increasing times (columns of :data:`TABLE_COLUMNS`)."""

    data: Array

    def to_text(self) -> str:
        buf = io.StringIO()
        # 10 significant digits: 1e-10 relative, far below any IMU's resolution.
        np.savetxt(buf, self.data, fmt="%.10g", delimiter=",", header=",".join(TABLE_COLUMNS),
                   comments="")
        return buf.getvalue()

    @classmethod
    def from_text(cls, text: str) -> MotionTable:
        """Parse the CSV text of :meth:`to_text`; ValueError names what is wrong."""
        if not text.strip():
            raise ValueError("the recording parameter is empty; set it to the motion table "
                             f"(CSV with columns {', '.join(TABLE_COLUMNS)})")
        lines = text.strip().splitlines()
        _, data = read_table(lines, "motion table", (TABLE_COLUMNS,))
        if not np.isfinite(data).all():
            row = int(np.argwhere(~np.isfinite(data))[0][0])
            raise ValueError(f"motion table row {row + 1} is not finite")
        if (np.diff(data[:, 0]) <= 0).any():
            raise ValueError("motion table times must increase")
        return cls(data)

    def at(self, t: float) -> Array:
        """The row at time t (s), linear between rows, held beyond the ends."""
        times = self.data[:, 0]
        i = int(np.searchsorted(times, t, side="right")) - 1
        i = min(max(i, 0), len(times) - 2)
        w = min(max((t - times[i]) / (times[i + 1] - times[i]), 0.0), 1.0)
        return self.data[i] + w * (self.data[i + 1] - self.data[i])


class RecordedModel:
    """The core with its parameters and table bound (what the FMU adapter steps)."""

    def __init__(self, params: RecordedParams, table: MotionTable) -> None:
        self.params = params.validate()
        self.table = table

    def initial_state(self) -> Array:
        return np.array([float(self.table.data[0, 0])])

    def step(self, x: Array, u0: Array, u1: Array, h: float) -> Array:
        return np.array([float(x[0]) + h])

    def outputs(self, x: Array, u: Array) -> Array:
        return outputs_at(self.table.at(float(x[0])), self.params)


def _moved(f: Any, w: Any, a: Any, r: Any) -> tuple[float, float, float]:
    """:func:`transfer` for one point in scalar arithmetic (np.cross costs about 10 us a
    call, which matters at every communication step)."""
    p, q, s = w
    x, y, z = r
    dot, w2 = p * x + q * y + s * z, p * p + q * q + s * s
    return (f[0] + a[1] * z - a[2] * y + p * dot - w2 * x,
            f[1] + a[2] * x - a[0] * z + q * dot - w2 * y,
            f[2] + a[0] * y - a[1] * x + s * dot - w2 * z)


def outputs_at(row: Array, p: RecordedParams) -> Array:
    """Output vector (order of OUTPUT_NAMES) for one table row."""
    values = row.tolist()
    f, w, a = values[1:4], values[4:7], values[7:10]
    roll, pitch, speed = values[10], values[11], values[12]
    g = p.gravity
    gc = g * math.cos(pitch)
    g_b = (-g * math.sin(pitch), gc * math.sin(roll), gc * math.cos(roll))
    f_seat = _moved(f, w, a, p.lever_arm.tolist())
    seat = [fs - gb for fs, gb in zip(f_seat, g_b)]
    cg = [fc - gb for fc, gb in zip(_moved(f, w, a, p.sensor_to_cg.tolist()), g_b)]
    return np.array([
        0.0, 0.0, seat[1], seat[2], roll, w[0], a[0], w[2],
        cg[1], 0.0, seat[0], pitch, w[1], a[1], speed, cg[0],
        a[2], cg[2], *f_seat,
    ])
