"""FMU adapter of the head-roll passenger core: the slave class ``PassengerHeadRoll``.

Ports follow the passenger port of docs/fmus.md: the seat port in, the head port and the seat
reactions out (tables of :mod:`alt_passengers.rigid.body_slave`). The head rolls relative to the
body by a second-order lag of the seat's lateral specific force (see
:mod:`alt_passengers.headroll.core`).
"""

from __future__ import annotations

from alt_passengers.headroll.core import HeadRollModel, HeadRollParams
from alt_passengers.rigid.body_slave import ROLLED_HEAD_NOTES, port_tables
from mscosim_slave.core_slave import CoreSlave


class PassengerHeadRoll(CoreSlave):
    """Rigid passenger whose head rolls by a second-order lag of the lateral specific force."""

    author = "mscosim"
    description = (
        "Low-order head-roll passenger: rigid body at the seat, head roll relative to the body "
        "K wn^2/(s^2 + 2 zeta wn s + wn^2) times the seat lateral specific force, fitted to "
        "the 12-DOF passenger"
    )

    PARAMETERS, INPUTS, OUTPUTS = port_tables(HeadRollParams(), {
        **ROLLED_HEAD_NOTES, "head_roll_rel": "lag of the lateral specific force",
        "head_pitch": "= body pitch"})

    # Defined here, not shared: they keep this module's globals alive across pythonfmu's
    # instantiations (see alt_passengers.rigid.body_slave).
    def make_params(self, values: dict[str, float]) -> HeadRollParams:
        return HeadRollParams(**values).validate()

    def make_model(self, params: HeadRollParams) -> HeadRollModel:
        return HeadRollModel(params)
