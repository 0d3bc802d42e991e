"""The optional controller in the loop: the car's limits and the effort.

A controller FMU (role ``controller``, ports in :mod:`orchestrator.cosim.connections`) is a
sampled controller: stepped before the vehicle (orchestrator.cosim.scenario_system), it sees
the vehicle's outputs of the step before (the state at t_k) and its commands drive the
vehicle over t_k -> t_k + h: one communication step of delay (0.05 s at the seed's step), as
a digital controller sampling at the step would have.

- ``roll_moment_cmd`` and ``seat_tilt_cmd`` reach the vehicle inputs of those names through
  ``ActuatorLimits.fmu`` (controller_fmus/limits/), which clips them to the car's limits
  (:data:`VEHICLE_LIMITS`) and counts the clipped time (``actuator_clipped_s``). The vehicle
  carries the tilting seat (vehicle_fmu/seat.py, docs/vehicle.md) and gives the seat port in
  the tilted seat's axes (``tilted_*`` outputs), which feed the passenger
  (:func:`orchestrator.cosim.connections.seat_port_sources`). A vehicle FMU without the
  ``seat_tilt_cmd`` input cannot tilt: a non-zero tilt command then stops the ride.
- A NaN command stops the ride with a message naming the controller (the master refuses any
  output that is not finite); the rows computed so far are kept.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from controller_fmus.limits.core import LimitsParams
from orchestrator.cosim import connections as conn

VEHICLE_LIMITS: dict[str, float] = {
    "roll_moment_cmd": LimitsParams.roll_moment_max,
    "seat_tilt_cmd": LimitsParams.seat_tilt_max,
}
"""Largest |command| the car accepts (N.m, rad): ActuatorLimits.fmu's defaults, with their
reasons in controller_fmus/limits/core.py."""

#: The limiter's input for each controller command.
DEMANDS: dict[str, str] = {"roll_moment_cmd": "roll_moment_demand",
                           "seat_tilt_cmd": "seat_tilt_demand"}


def _stats(df: pd.DataFrame, column: str, rate_of: str | None = None) -> dict[str, float]:
    t = df["time"].to_numpy()
    y = df[column].to_numpy()
    rate = np.gradient(y, t) if len(t) > 1 else np.zeros_like(y)
    out = {"actuator_peak": float(np.max(np.abs(y))) if len(y) else 0.0,
           "actuator_rms": float(np.sqrt(np.mean(y * y))) if len(y) else 0.0,
           "actuator_peak_rate": float(np.max(np.abs(rate))) if len(y) else 0.0}
    if rate_of is not None and rate_of in df:
        # The moment acts between body and axles; the axles do not roll, so the relative
        # rate is the body's roll rate. Mean of the signed power: negative = absorbs energy.
        power = y * df[rate_of].to_numpy()
        out["actuator_power_mean"] = float(np.mean(power)) if len(y) else 0.0
        out["actuator_power_abs_mean"] = float(np.mean(np.abs(power))) if len(y) else 0.0
    return out


def effort_summary(df: pd.DataFrame, clipped_s: float) -> dict[str, Any]:
    """Actuator effort keys of summary.json (docs/controllers.md) and the head's lateral
    specific force; a seat's tilt torque is unknown, so the tilt reports angle statistics."""
    driven = [c for c in conn.CONTROLLER_COMMANDS
              if c in df and bool(np.any(df[c].to_numpy() != 0.0))]
    shown = driven or ["roll_moment_cmd"]
    out: dict[str, Any] = {"actuator_clipped_s": clipped_s,
                           "actuators_driven": driven}
    for command in shown:
        stats = _stats(df, command, "roll_rate" if command == "roll_moment_cmd" else None)
        suffix = ("_roll" if command == "roll_moment_cmd" else "_tilt") if len(shown) > 1 \
            else ""
        out.update({k + suffix: v for k, v in stats.items()})
    if "head_fy" in df and len(df):
        fy = df["head_fy"].to_numpy()
        out["head_fy_rms"] = float(np.sqrt(np.mean(fy * fy)))
        out["head_fy_peak"] = float(np.max(np.abs(fy)))
    return out

