"""FMU variable tables of the controller port for the controller slaves.

Each slave defines ``make_params`` and ``make_model`` in its own script (pythonfmu 0.7.0 keeps
a slave module's globals alive only through the functions the script defines; see
alt_passengers.rigid.body_slave).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from controller_fmus.common.ports import CONTROLLER_INPUTS, CONTROLLER_OUTPUTS
from mscosim_slave.core_slave import Var

INPUTS: tuple[Var, ...] = tuple(Var(n, u, d) for n, (u, d) in CONTROLLER_INPUTS.items())
OUTPUTS: tuple[Var, ...] = tuple(Var(n, u, d) for n, (u, d) in CONTROLLER_OUTPUTS.items())


def parameter_vars(defaults: Any, text: dict[str, tuple[str, str]]) -> tuple[Var, ...]:
    """A Var per field of the parameter dataclass ``defaults``: (unit, description) from
    ``text``, start value from the default."""
    return tuple(Var(f.name, text[f.name][0], text[f.name][1],
                     float(getattr(defaults, f.name)))
                 for f in dataclasses.fields(defaults))
