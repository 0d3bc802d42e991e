"""FMU adapter of the rigid passenger core: the slave class ``PassengerRigid``.

Ports follow the passenger port of docs/fmus.md: the seat port in, the head port and the seat
reactions out (tables of :mod:`alt_passengers.rigid.body_slave`). The head moves with the seat (see
:mod:`alt_passengers.rigid.core`).
"""

from __future__ import annotations

from alt_passengers.rigid.body_slave import port_tables
from alt_passengers.rigid.core import RigidModel, RigidParams
from mscosim_slave.core_slave import CoreSlave


class PassengerRigid(CoreSlave):
    """Rigid passenger: the head moves with the seat, at a head height above it."""

    author = "mscosim"
    description = (
        "Rigid passenger fixed to the vehicle body at the seat point, head at a head height "
        "above it: the baseline without body dynamics"
    )

    PARAMETERS, INPUTS, OUTPUTS = port_tables(RigidParams(), {
        "head_roll": "= body roll",
        "head_pitch": "= body pitch",
        "head_roll_rel": "0: rigid",
        "head_y_rel": "0: rigid",
    })

    # Defined here, not shared: they keep this module's globals alive across pythonfmu's
    # instantiations (see alt_passengers.rigid.body_slave).
    def make_params(self, values: dict[str, float]) -> RigidParams:
        return RigidParams(**values).validate()

    def make_model(self, params: RigidParams) -> RigidModel:
        return RigidModel(params)
