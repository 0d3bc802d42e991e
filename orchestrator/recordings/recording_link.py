"""What a recorded drive adds to a ride's result: the mounting, the repair notes and, for a
vehicle-level replay with an IMU, the comparison with the recording (docs/recorded.md).

Motion replay runs ``RecordedVehicle.fmu`` in the vehicle role, its motion table a String
parameter; vehicle-level replay runs ``Vehicle.fmu`` with the recorded steering and speed
(orchestrator.recordings.recording). Both are wired in orchestrator.cosim.scenario_system.
"""

from __future__ import annotations

from typing import Any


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
