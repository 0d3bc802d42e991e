"""FMU adapter of the tilting-seat controller: the slave class ``TiltingSeatController``."""

from __future__ import annotations

from controller_fmus.common.slave_tables import INPUTS, OUTPUTS, parameter_vars
from controller_fmus.tilting_seat.core import TiltingSeatModel, TiltingSeatParams
from mscosim_slave.core_slave import CoreSlave

_TEXT = {
    "compensation": ("1", "fraction of the lateral specific force tilted away (1 = full)"),
    "filter_hz": ("1/s", "(Hz) corner of the demand's first-order low-pass filter"),
    "tilt_peak": ("rad", "actuator: largest tilt"),
    "tilt_rate": ("rad/s", "actuator: largest tilt rate"),
    "tilt_bandwidth_hz": ("1/s", "(Hz) actuator: first-order bandwidth"),
    "gravity": ("m/s2", "gravitational acceleration"),
}


class TiltingSeatController(CoreSlave):
    """Tilts the seat into the curve by a fraction of the lateral specific force."""

    author = "mscosim"
    description = ("Tilting-seat controller: seat_tilt_cmd = -compensation atan(f_y/f_z), "
                   "low-pass filtered, limited in magnitude, rate and bandwidth; "
                   "roll_moment_cmd = 0")

    PARAMETERS = parameter_vars(TiltingSeatParams(), _TEXT)
    INPUTS = INPUTS
    OUTPUTS = OUTPUTS

    # Defined here, not shared (see alt_passengers.rigid.body_slave).
    def make_params(self, values: dict[str, float]) -> TiltingSeatParams:
        return TiltingSeatParams(**values).validate()

    def make_model(self, params: TiltingSeatParams) -> TiltingSeatModel:
        return TiltingSeatModel(params)
