"""FMU variable tables of the passengers whose body is the rigid passenger's
(``alt_passengers.rigid``, ``alt_passengers.headroll``, ``alt_passengers.driver``).

Their ports are the passenger port of docs/fmus.md with the tables of
:mod:`passenger_fmu.ports` (seat_vy and seat_vz declared but not used), their parameters are
the fields of a :class:`~alt_passengers.rigid.core.RigidParams` (sub)class, and at rest the head
feels gravity and the seat carries the weight: :func:`port_tables` gives a slave its
PARAMETERS, INPUTS and OUTPUTS from its parameter defaults and the remarks its model adds to
the output descriptions.
An FMU whose slave imports this module bundles ``alt_passengers.rigid`` and ``passenger_fmu``
(``FmuSpec.extra_packages``).

Each slave still defines ``make_params`` and ``make_model`` itself, in its slave script, rather
than inheriting them: pythonfmu 0.7.0's loader (``findClass``) drops a reference to the slave
module's globals each time the FMU is instantiated, and the functions the script defines are
what keep those globals alive when the FMU is instantiated again in the same process (a slave
script without functions crashes at the second instantiation).
"""

from __future__ import annotations

from collections.abc import Mapping

from alt_passengers.rigid.core import INPUT_NAMES, OUTPUT_NAMES, OUTPUT_UNITS, RigidParams
from mscosim_slave.core_slave import Var
from passenger_fmu.ports import input_vars, output_vars, parameter_vars

ROLLED_HEAD_NOTES: dict[str, str] = {"head_y_rel": "0: head rolls about its centre"}
"""Output remark of a head that rolls about its own centre."""


def port_tables(
    defaults: RigidParams, notes: Mapping[str, str]
) -> tuple[tuple[Var, ...], tuple[Var, ...], tuple[Var, ...]]:
    """(PARAMETERS, INPUTS, OUTPUTS) of a passenger with the parameter defaults ``defaults``
    whose output descriptions carry the remarks ``notes``."""
    return (
        parameter_vars(defaults),
        input_vars(INPUT_NAMES, notes={"seat_vy": "not used", "seat_vz": "not used"}),
        output_vars(OUTPUT_NAMES, OUTPUT_UNITS, notes=notes, start={
            "head_fz": defaults.gravity, "seat_force_z": -defaults.mass * defaults.gravity}),
    )
