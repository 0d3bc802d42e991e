"""FMU adapter of the 12-DOF passenger core: the slave class ``Passenger12DOF``.

Ports (``passenger_fmu.ports``): the seat port in (seat velocity and acceleration in vehicle
axes, body roll and pitch angle, rate and acceleration, yaw rate), the head port out (specific
force and angular velocity in head axes, head roll and pitch) with the seat reactions.
Every model parameter is exposed, including ``body_mass`` (the occupant scaling).
"""

from __future__ import annotations

from mscosim_slave.core_slave import CoreSlave
from passenger_fmu.core import INPUT_NAMES, OUTPUT_NAMES, OUTPUT_UNITS, PassengerModel
from passenger_fmu.params import PassengerParams
from passenger_fmu.ports import input_vars, output_vars, parameter_vars

_DEFAULTS = PassengerParams()

_OUTPUT_TEXT = {  # beyond the passenger port (passenger_fmu.ports.PORT_OUTPUT_TEXT)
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

    PARAMETERS = parameter_vars(_DEFAULTS, _unit)
    INPUTS = input_vars(INPUT_NAMES, notes={"seat_vy": "not used", "seat_vz": "not used"})
    OUTPUTS = output_vars(OUTPUT_NAMES, OUTPUT_UNITS, text=_OUTPUT_TEXT,
                          notes={"head_pitch": "= body pitch: fore-aft motion carried rigidly"},
                          start={"head_fz": _DEFAULTS.gravity, "head_fz_body": _DEFAULTS.gravity})

    def make_params(self, values: dict[str, float]) -> PassengerParams:
        return PassengerParams(**values).validate()

    def make_model(self, params: PassengerParams) -> PassengerModel:
        return PassengerModel(params)
