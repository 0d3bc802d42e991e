"""A scenario's recording in the master: which FMU plays the vehicle, its parameters and
motion table, and what the summary gains (docs/recorded.md).

Motion replay runs ``RecordedVehicle.fmu`` in the vehicle role, its String parameter
``recording`` set to the motion table before initialisation (as the driver's route is), so
the master loop is the usual one. Vehicle-level replay runs ``Vehicle.fmu`` with the recorded
steering and speed (orchestrator.recordings.recording) and compares its motion with the IMU
afterwards.
"""

from __future__ import annotations

from typing import Any

from orchestrator.errors import UserError

SEAT_KEYS = ("seat_x", "seat_y", "seat_z")


def _motion(scenario: Any) -> bool:
    return scenario.recording is not None and scenario.recording.mode == "motion"


def vehicle_fmu_name(scenario: Any) -> str:
    return "RecordedVehicle.fmu" if _motion(scenario) else "Vehicle.fmu"


def vehicle_parameters(scenario: Any) -> dict[str, float]:
    """The vehicle role's parameters: the scenario's, or for a motion replay the seat
    position ([vehicle] seat_x/y/z, the only keys its loader lets through) and the sensor
    position ([recording])."""
    if not _motion(scenario):
        return dict(scenario.vehicle)
    x, y, z = scenario.recording.sensor_position
    return {**{k: scenario.vehicle[k] for k in SEAT_KEYS if k in scenario.vehicle},
            "sensor_x": x, "sensor_y": y, "sensor_z": z}


def prepare_vehicle(fmu: Any, scenario: Any) -> None:
    """Set the RecordedVehicle's motion table (before initialisation)."""
    if not _motion(scenario):
        return
    from orchestrator.recordings.imu_replay import motion_table

    spec = scenario.recording
    var = fmu.variables.get("recording")
    if var is None or var.type != "String":
        raise UserError(f"{fmu.path.name} has no String parameter 'recording' for the motion "
                        "table; use RecordedVehicle.fmu (docs/recorded.md)")
    table = motion_table(spec, spec.log(), scenario.duration, scenario.step)
    fmu.raw.setString([var.valueReference], [table.to_text()])


def finish(result: Any) -> None:
    """Add the mounting, the repair notes and (vehicle-level replay with an IMU) the
    comparison with the recording to the result."""
    from orchestrator.recordings.imu_replay import compare, mounting_summary

    spec = result.scenario.recording
    result.summary.update(mounting_summary(spec, spec.log()))
    if spec.mode == "vehicle" and spec.has_imu and len(result.df) > 2:
        summary, columns = compare(result.df, result.scenario)
        result.summary.update(summary)
        for name, values in columns.items():
            result.df[name] = values
