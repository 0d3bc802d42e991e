"""6-DOF subjective-vertical-conflict (SVC) motion-sickness model: physics core and FMU."""

from .equations import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    derivatives,
    initial_state,
    outputs,
    rest_input,
)
from .integrator import SVCStepper, step
from .params import IN1, PARAMETER_SETS, WFD2018, SVCParams, parameter_set

__all__ = [
    "IN1", "INPUT_NAMES", "OUTPUT_NAMES", "PARAMETER_SETS", "STATE_NAMES", "SVCParams",
    "SVCStepper", "WFD2018", "derivatives", "initial_state", "outputs", "parameter_set",
    "rest_input", "step",
]
