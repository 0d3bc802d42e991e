"""FMU adapter of the active anti-roll controller: the slave class ``ActiveRollController``."""

from __future__ import annotations

from controller_fmus.active_roll.core import ActiveRollModel, ActiveRollParams
from controller_fmus.common.slave_tables import INPUTS, OUTPUTS, parameter_vars
from mscosim_slave.core_slave import CoreSlave

_TEXT = {
    "k_roll": ("N.m/rad", "roll-angle gain (negative: roll into the curve)"),
    "c_roll": ("N.m.s/rad", "roll-rate gain"),
    "roll_moment_peak": ("N.m", "actuator: largest moment"),
    "roll_moment_rate": ("N.m/s", "actuator: largest moment rate"),
    "roll_moment_bandwidth_hz": ("1/s", "(Hz) actuator: first-order bandwidth"),
}


class ActiveRollController(CoreSlave):
    """Roll angle and roll-rate feedback through a limited anti-roll actuator."""

    author = "mscosim"
    description = ("Active anti-roll controller: M = -(k_roll roll + c_roll roll_rate), "
                   "limited in magnitude, rate and bandwidth; seat_tilt_cmd = 0")

    PARAMETERS = parameter_vars(ActiveRollParams(), _TEXT)
    INPUTS = INPUTS
    OUTPUTS = OUTPUTS

    # Defined here, not shared (see alt_passengers.rigid.body_slave).
    def make_params(self, values: dict[str, float]) -> ActiveRollParams:
        return ActiveRollParams(**values).validate()

    def make_model(self, params: ActiveRollParams) -> ActiveRollModel:
        return ActiveRollModel(params)
