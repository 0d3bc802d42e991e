"""FMU adapter of the anticipating-passenger core: the slave class ``PassengerDriver``.

Ports follow ``shared/reference/interfaces.md``: the seat port in, the head port and the seat
reactions out. The head tilts into the turn, -gain atan(seat_ay/g) through a first-order lag
(see :mod:`passenger_driver.core`).
"""

from __future__ import annotations

import dataclasses

from fmi_slave.core_slave import CoreSlave, Var
from passenger_driver.core import INPUT_NAMES, OUTPUT_NAMES, OUTPUT_UNITS, DriverModel, DriverParams

_DEFAULTS = DriverParams()

_INPUTS = {
    "seat_vy": ("m/s", "seat lateral velocity, vehicle axes"),
    "seat_vz": ("m/s", "seat vertical velocity, vehicle axes (not used)"),
    "seat_ay": ("m/s2", "seat lateral inertial acceleration, vehicle axes, gravity excluded"),
    "seat_az": ("m/s2", "seat vertical inertial acceleration, vehicle axes, gravity excluded"),
    "roll": ("rad", "vehicle body roll angle (positive right side down)"),
    "roll_rate": ("rad/s", "vehicle body roll rate"),
    "roll_acc": ("rad/s2", "vehicle body roll acceleration"),
    "yaw_rate": ("rad/s", "vehicle yaw rate"),
}

_OUTPUT_TEXT = {
    "head_fx": "specific force at the head, x, head axes",
    "head_fy": "specific force at the head, y, head axes",
    "head_fz": "specific force at the head, z, head axes (9.81 upright at rest)",
    "head_wx": "head angular velocity about x, head axes",
    "head_wy": "head angular velocity about y, head axes",
    "head_wz": "head angular velocity about z, head axes",
    "head_roll": "head roll relative to the gravity vertical",
    "head_roll_rel": "head roll relative to the vehicle body (into the turn)",
    "head_y_rel": "head lateral displacement relative to the seat (0: head rolls about its centre)",
    "seat_force_y": "lateral force the passenger exerts on the seat, vehicle axes",
    "seat_force_z": "vertical force the passenger exerts on the seat (-weight at rest)",
    "seat_moment_x": "roll moment the passenger exerts on the seat, about the seat point",
}


class PassengerDriver(CoreSlave):
    """Anticipating passenger (a driver): the head tilts toward the centre of the turn."""

    author = "mscosim"
    description = (
        "Anticipating passenger (driver, after Wada et al. 2012): rigid body at the seat, head "
        "rolled into the turn by -gain atan(seat_ay/g) through a first-order lag tau"
    )

    PARAMETERS = tuple(
        Var(f.name, f.metadata["unit"], f.metadata["doc"], getattr(_DEFAULTS, f.name))
        for f in dataclasses.fields(DriverParams)
    )
    INPUTS = tuple(Var(n, *_INPUTS[n]) for n in INPUT_NAMES)
    OUTPUTS = tuple(
        Var(n, OUTPUT_UNITS[n], _OUTPUT_TEXT[n],
            _DEFAULTS.gravity if n == "head_fz" else
            -_DEFAULTS.mass * _DEFAULTS.gravity if n == "seat_force_z" else 0.0)
        for n in OUTPUT_NAMES
    )

    def make_params(self, values: dict[str, float]) -> DriverParams:
        return DriverParams(**values).validate()

    def make_model(self, params: DriverParams) -> DriverModel:
        return DriverModel(params)
