"""FMU adapter of the passive controller: the slave class ``PassiveController``."""

from __future__ import annotations

from controller_fmus.common.slave_tables import INPUTS, OUTPUTS
from controller_fmus.passive.core import PassiveModel, PassiveParams
from mscosim_slave.core_slave import CoreSlave


class PassiveController(CoreSlave):
    """Both commands 0: the passive car."""

    author = "mscosim"
    description = "Passive controller: roll_moment_cmd = seat_tilt_cmd = 0 (the baseline)"

    PARAMETERS = ()
    INPUTS = INPUTS
    OUTPUTS = OUTPUTS

    # Defined here, not shared: they keep this module's globals alive across pythonfmu's
    # instantiations (see alt_passengers.rigid.body_slave).
    def make_params(self, values: dict[str, float]) -> PassiveParams:
        return PassiveParams().validate()

    def make_model(self, params: PassiveParams) -> PassiveModel:
        return PassiveModel(params)
