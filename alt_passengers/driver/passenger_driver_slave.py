"""FMU adapter of the anticipating-passenger core: the slave class ``PassengerDriver``.

Ports follow the passenger port of docs/fmus.md: the seat port in, the head port and the seat
reactions out (tables of :mod:`alt_passengers.rigid.body_slave`). The head tilts into the turn,
-gain atan(seat_ay/g), and pitches against braking and accelerating, pitch_gain
atan(seat_ax/g), each through a first-order lag (see :mod:`alt_passengers.driver.core`).
"""

from __future__ import annotations

from alt_passengers.driver.core import DriverModel, DriverParams
from alt_passengers.rigid.body_slave import ROLLED_HEAD_NOTES, port_tables
from mscosim_slave.core_slave import CoreSlave


class PassengerDriver(CoreSlave):
    """Anticipating passenger (a driver): the head tilts toward the centre of the turn and
    pitches back when braking."""

    author = "mscosim"
    description = (
        "Anticipating passenger (driver, after Wada et al. 2012): rigid body at the seat, head "
        "rolled into the turn by -gain atan(seat_ay/g) through a first-order lag tau, and "
        "pitched by pitch_gain atan(seat_ax/g) through a lag pitch_tau (nose up when braking)"
    )

    PARAMETERS, INPUTS, OUTPUTS = port_tables(DriverParams(), {
        **ROLLED_HEAD_NOTES, "head_roll_rel": "into the turn",
        "head_pitch": "body pitch plus the head's pitch against the fore-aft acceleration"})

    # Defined here, not shared: they keep this module's globals alive across pythonfmu's
    # instantiations (see alt_passengers.rigid.body_slave).
    def make_params(self, values: dict[str, float]) -> DriverParams:
        return DriverParams(**values).validate()

    def make_model(self, params: DriverParams) -> DriverModel:
        return DriverModel(params)
