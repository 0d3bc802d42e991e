"""FMU adapter of the 12-DOF passenger core: the slave class ``Passenger12DOF``.

Ports follow ``shared/reference/interfaces.md``: the seat port in (seat velocity and
acceleration in vehicle axes, body roll angle, rate and acceleration, yaw rate), the head port
out (specific force and angular velocity in head axes, head roll) with the seat reactions.
Every model parameter is exposed, including ``body_mass`` (the occupant scaling).
"""

from __future__ import annotations

import dataclasses

from fmi_slave.core_slave import CoreSlave, Var
from passenger_fmu.core import INPUT_NAMES, OUTPUT_NAMES, OUTPUT_UNITS, PassengerModel
from passenger_fmu.params import PassengerParams

_DEFAULTS = PassengerParams()

_INPUTS = {
    "seat_vy": ("m/s", "seat lateral velocity, vehicle axes"),
    "seat_vz": ("m/s", "seat vertical velocity, vehicle axes"),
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
    "head_roll_rel": "head roll relative to the vehicle body",
    "head_y_rel": "head lateral displacement relative to the seat",
    "seat_force_y": "lateral force the passenger exerts on the seat, vehicle axes",
    "seat_force_z": "vertical force the passenger exerts on the seat (-weight at rest)",
    "seat_moment_x": "roll moment the passenger exerts on the seat, about the seat point",
    "head_z_rel": "head vertical displacement from its static position",
    "pelvis_y_rel": "pelvis lateral displacement relative to the seat",
    "pelvis_roll_rel": "pelvis roll relative to the vehicle body",
    "lower_torso_roll_rel": "lower-torso roll relative to the vehicle body",
    "upper_torso_roll_rel": "upper-torso roll relative to the vehicle body",
    "head_fy_body": "specific force at the head, y, vehicle axes",
    "head_fz_body": "specific force at the head, z, vehicle axes",
}


def _unit(text: str) -> str:
    return text.replace("*", ".")


class Passenger12DOF(CoreSlave):
    """12-DOF seated passenger (after Wu & Qiu 2020): seat motion in, head motion out."""

    author = "mscosim"
    description = (
        "12-DOF seated passenger (pelvis, lower torso, upper torso, head; lateral, vertical "
        "and roll each) after Wu & Qiu 2020, driven by the seat port, giving head motion"
    )

    PARAMETERS = tuple(
        Var(f.name, _unit(f.metadata["unit"]), f.metadata["doc"], getattr(_DEFAULTS, f.name))
        for f in dataclasses.fields(PassengerParams)
    )
    INPUTS = tuple(Var(n, *_INPUTS[n]) for n in INPUT_NAMES)
    OUTPUTS = tuple(
        Var(n, OUTPUT_UNITS[n], _OUTPUT_TEXT[n],
            _DEFAULTS.gravity if n in ("head_fz", "head_fz_body") else 0.0)
        for n in OUTPUT_NAMES
    )

    def make_params(self, values: dict[str, float]) -> PassengerParams:
        return PassengerParams(**values).validate()

    def make_model(self, params: PassengerParams) -> PassengerModel:
        return PassengerModel(params)
