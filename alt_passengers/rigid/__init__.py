"""Rigid passenger (head fixed to the body above the seat point): core and FMU adapter."""

from .core import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    STATE_NAMES,
    RigidModel,
    RigidParams,
    derivatives,
    initial_state,
    outputs,
    step,
)

__all__ = [
    "INPUT_NAMES", "OUTPUT_NAMES", "OUTPUT_UNITS", "STATE_NAMES", "RigidModel", "RigidParams",
    "derivatives", "initial_state", "outputs", "step",
]
