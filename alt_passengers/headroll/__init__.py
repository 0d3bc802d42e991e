"""Head-roll passenger (rigid body, head rolled by a fitted second-order lag of the lateral
specific force): core and FMU adapter."""

from .core import (
    FIT_PROVENANCE,
    INPUT_NAMES,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    STATE_NAMES,
    HeadRollModel,
    HeadRollParams,
    derivatives,
    initial_state,
    model_for,
    outputs,
    step,
)

__all__ = [
    "FIT_PROVENANCE", "INPUT_NAMES", "OUTPUT_NAMES", "OUTPUT_UNITS", "STATE_NAMES",
    "HeadRollModel", "HeadRollParams", "derivatives", "initial_state", "model_for", "outputs",
    "step",
]
