"""Recorded vehicle: an IMU log's motion played back at the seat (RecordedVehicle.fmu)."""

from .core import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    TABLE_COLUMNS,
    MotionTable,
    RecordedModel,
    RecordedParams,
    gravity_body,
    outputs_at,
    transfer,
)

__all__ = [
    "INPUT_NAMES", "OUTPUT_NAMES", "STATE_NAMES", "TABLE_COLUMNS", "MotionTable",
    "RecordedModel", "RecordedParams", "gravity_body", "outputs_at", "transfer",
]
