"""The optional controller in the loop: scenario table, wiring, limits, seat tilt and effort.

A controller FMU (role ``controller``, ports in :mod:`orchestrator.cosim.connections`) is a sampled
controller: at each communication step the master sets its inputs to the vehicle's outputs of
the step before (the vehicle state at t_k), steps it to t_k + h, and feeds its commands to the
vehicle for the step t_k -> t_k + h. The loop therefore has one communication step of delay
(0.05 s at the seed's step), as a digital controller sampling at the step would; Gauss-Seidel
order with the controller first would be the same, and the vehicle cannot be stepped before
its command is known without a rollback pythonfmu FMUs lack.

- ``roll_moment_cmd`` and ``seat_tilt_cmd`` are connected to the vehicle inputs of those
  names. The vehicle carries the tilting seat (vehicle_fmu/seat.py, docs/vehicle.md): it tilts
  the seat about its tilt axis, derives the tilt's rate and acceleration and gives the seat
  port in the tilted seat's axes (``tilted_*`` outputs), which the master hands the passenger
  (:func:`orchestrator.cosim.connections.seat_port_sources`). A vehicle FMU without the
  ``seat_tilt_cmd`` input cannot tilt: a non-zero tilt command then stops the ride.
- Commands beyond the vehicle's stated limits (:data:`VEHICLE_LIMITS`) are clipped and the
  clipped time is reported (``actuator_clipped_s``); a NaN command stops the ride with a
  message naming the controller, and the rows computed so far are kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from orchestrator.cosim import connections as conn
from orchestrator.errors import UserError

VEHICLE_LIMITS: dict[str, float] = {
    "roll_moment_cmd": 4_000.0,
    "seat_tilt_cmd": 0.5,
}
"""Largest |command| the car accepts: N.m for the anti-roll moment (chosen: 1.35 times the
moment that holds the body flat at 0.5 g, m_s (h_cg - h_rc) 0.5 g = 2.96 kN.m, a bound on
what two axle stabilisers deliver), rad for the seat tilt (28.6 deg, the tilting seat's
stroke, chosen in docs/controllers.md to follow CASE2-2's 0.5 g at full compensation)."""

class ControllerError(RuntimeError):
    """A controller's command the master refuses (NaN)."""


def parse(source: str, table: Mapping[str, Any], numbers: Callable[..., dict[str, float]],
          where: Callable[[str, str], str]) -> dict[str, Any]:
    """Scenario fields of a ``[controller]`` table (``fmu`` and ``parameters = {...}``)."""
    for key in table:
        if key not in ("fmu", "parameters"):
            raise UserError(f"{where(source, 'controller.' + key)} is not a controller key; "
                            "use fmu and parameters")
    fmu = table.get("fmu")
    if not isinstance(fmu, str) or not fmu.endswith(".fmu"):
        raise UserError(f"{where(source, 'controller.fmu')} must be the path of an .fmu file "
                        f"(e.g. \"ActiveRollController.fmu\"), not {fmu!r}")
    return {"controller_fmu": fmu,
            "controller": numbers(source, "controller.parameters", table.get("parameters", {}))}


class ControllerLoop:
    """The master's side of a controller FMU: wiring and limits."""

    def __init__(self, fmu: Any, name: str, vehicle_outputs: list[str],
                 vehicle_inputs: set[str], h: float) -> None:
        self.fmu, self.name, self.h = fmu, name, h
        idx = {n: i for i, n in enumerate(vehicle_outputs)}
        self._src = [idx[s] for s, _ in conn.VEHICLE_TO_CONTROLLER]
        self.commands = list(conn.CONTROLLER_COMMANDS)
        # Connected by name: only what the vehicle accepts.
        self.vehicle_inputs = [c for c in self.commands if c in vehicle_inputs]
        self._to_vehicle = [self.commands.index(c) for c in self.vehicle_inputs]
        self._dropped = [i for i, c in enumerate(self.commands) if c not in vehicle_inputs]
        self._set = fmu.real_setter(fmu.vrs([d for _, d in conn.VEHICLE_TO_CONTROLLER]))
        self._get = fmu.real_getter(fmu.vrs(self.commands))
        self._step = fmu.stepper()
        self._limits = [VEHICLE_LIMITS[c] for c in self.commands]
        self.clipped_steps = 0
        self.applied = [0.0] * len(self.commands)

    def start(self, yv: Sequence[float], stop: float) -> None:
        self._set([yv[i] for i in self._src])
        self.fmu.initialize(0.0, stop)
        self._apply(self._get(), 0.0)

    def step(self, t: float, yv: Sequence[float]) -> list[float]:
        """Step the controller on the vehicle outputs ``yv`` at ``t``; the vehicle's commands."""
        self._set([yv[i] for i in self._src])
        self._step(t, self.h)
        self._apply(self._get(), t + self.h)
        return [self.applied[i] for i in self._to_vehicle]

    def _apply(self, raw: list[float], t: float) -> None:
        for name, value in zip(self.commands, raw):
            if not math.isfinite(value):
                raise ControllerError(
                    f"controller {self.name} commanded {name} = {value} at t = {t:.6g} s; the "
                    "step is refused (fix the controller: its inputs were the vehicle's "
                    "outputs of the step before)")
        for i in self._dropped:
            if raw[i] != 0.0:
                raise ControllerError(
                    f"controller {self.name} commanded {self.commands[i]} = {raw[i]:.6g} at "
                    f"t = {t:.6g} s, but the vehicle FMU has no input of that name; use a "
                    "vehicle FMU with it (fmus/Vehicle.fmu) or a controller that leaves it 0")
        clipped = [min(max(v, -lim), lim) for v, lim in zip(raw, self._limits)]
        if clipped != raw:
            self.clipped_steps += 1
        self.applied = clipped

    def row(self) -> list[float]:
        return list(self.applied)

    @property
    def columns(self) -> list[str]:
        return list(self.commands)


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


def effort_summary(df: pd.DataFrame, clipped_steps: int, h: float) -> dict[str, Any]:
    """Actuator effort keys of summary.json (docs/controllers.md) and the head's lateral
    specific force; a seat's tilt torque is unknown, so the tilt reports angle statistics."""
    driven = [c for c in conn.CONTROLLER_COMMANDS
              if c in df and bool(np.any(df[c].to_numpy() != 0.0))]
    shown = driven or ["roll_moment_cmd"]
    out: dict[str, Any] = {"actuator_clipped_s": clipped_steps * h,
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

