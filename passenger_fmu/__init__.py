"""12-DOF seated-passenger model (after Wu & Qiu 2020): physics core and FMU adapter."""

from .core import (
    DOF_NAMES,
    INPUT_NAMES,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    STATE_NAMES,
    PassengerModel,
    derivatives,
    initial_state,
    model_for,
    outputs,
    rest_input,
    step,
)
from .params import PARAMETER_FILE, PassengerParams, default_params

__all__ = [
    "DOF_NAMES", "INPUT_NAMES", "OUTPUT_NAMES", "OUTPUT_UNITS", "PARAMETER_FILE",
    "STATE_NAMES", "PassengerModel", "PassengerParams", "default_params", "derivatives",
    "initial_state", "model_for", "outputs", "rest_input", "step",
]
