"""FMU variable tables of the passenger port, shared by the adapters of every passenger FMU
(the 12-DOF passenger here and the alternative passengers). The port's names in order are
:data:`passenger_fmu.seat_motion.SEAT_PORT` (inputs) and the passengers' ``OUTPUT_NAMES``;
the connection table and the role contract the checker enforces are in
``orchestrator.cosim.connections``.

The seat-port inputs with their units and descriptions and the descriptions of the head-port
and seat-reaction outputs are written once here; a slave adds only what its model changes (an
input it does not use, the wording of an output its model defines differently, extra outputs).
An FMU adapter that imports this module bundles ``passenger_fmu`` (``FmuSpec.extra_packages``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping
from types import MappingProxyType
from typing import Any

from mscosim_slave.core_slave import Var

_NONE: Mapping[str, Any] = MappingProxyType({})

SEAT_INPUTS: dict[str, tuple[str, str]] = {
    "seat_vy": ("m/s", "seat lateral velocity, vehicle axes"),
    "seat_vz": ("m/s", "seat vertical velocity, vehicle axes"),
    "seat_ay": ("m/s2", "seat lateral inertial acceleration, vehicle axes, gravity excluded"),
    "seat_az": ("m/s2", "seat vertical inertial acceleration, vehicle axes, gravity excluded"),
    "roll": ("rad", "vehicle body roll angle (positive right side down)"),
    "roll_rate": ("rad/s", "vehicle body roll rate"),
    "roll_acc": ("rad/s2", "vehicle body roll acceleration"),
    "yaw_rate": ("rad/s", "vehicle yaw rate"),
    "seat_ax": ("m/s2",
                "seat longitudinal inertial acceleration, vehicle axes, gravity excluded"),
    "pitch": ("rad", "vehicle body pitch angle (positive nose down)"),
    "pitch_rate": ("rad/s", "vehicle body pitch rate"),
    "pitch_acc": ("rad/s2", "vehicle body pitch acceleration"),
}
"""(unit, description) of each seat-port input, in the port's order."""

PORT_OUTPUT_TEXT: dict[str, str] = {
    "head_fx": "specific force at the head, x, head axes",
    "head_fy": "specific force at the head, y, head axes",
    "head_fz": "specific force at the head, z, head axes (9.81 upright at rest)",
    "head_wx": "head angular velocity about x, head axes",
    "head_wy": "head angular velocity about y, head axes",
    "head_wz": "head angular velocity about z, head axes",
    "head_roll": "head roll relative to the gravity vertical",
    "head_pitch": "head pitch relative to the gravity vertical (positive nose down)",
    "head_roll_rel": "head roll relative to the vehicle body",
    "head_y_rel": "head lateral displacement relative to the seat",
    "seat_force_y": "lateral force the passenger exerts on the seat, vehicle axes",
    "seat_force_z": "vertical force the passenger exerts on the seat (-weight at rest)",
    "seat_moment_x": "roll moment the passenger exerts on the seat, about the seat point",
}
"""Description of each head-port and seat-reaction output."""


def _noted(text: str, note: str | None) -> str:
    return text if note is None else f"{text} ({note})"


def input_vars(names: Iterable[str], notes: Mapping[str, str] = _NONE) -> tuple[Var, ...]:
    """The seat-port inputs ``names``; ``notes`` adds a remark in parentheses to a description
    (``{"seat_vz": "not used"}``)."""
    return tuple(Var(n, SEAT_INPUTS[n][0], _noted(SEAT_INPUTS[n][1], notes.get(n)))
                 for n in names)


def output_vars(names: Iterable[str], units: Mapping[str, str], *,
                text: Mapping[str, str] = _NONE, notes: Mapping[str, str] = _NONE,
                start: Mapping[str, float] = _NONE) -> tuple[Var, ...]:
    """The outputs ``names`` with their ``units``: described by ``text`` where given (outputs
    beyond the port), else by :data:`PORT_OUTPUT_TEXT`, with the remark of ``notes`` in
    parentheses where given; starting at ``start`` where given, else at 0."""
    return tuple(
        Var(n, units[n], _noted(text[n] if n in text else PORT_OUTPUT_TEXT[n], notes.get(n)),
            start.get(n, 0.0))
        for n in names
    )


def parameter_vars(defaults: Any, unit: Callable[[str], str] = str) -> tuple[Var, ...]:
    """One parameter per field of the parameter dataclass instance ``defaults``: the unit
    (through ``unit``) and doc of the field's metadata, the default value as the start."""
    return tuple(
        Var(f.name, unit(f.metadata["unit"]), f.metadata["doc"], getattr(defaults, f.name))
        for f in dataclasses.fields(defaults)
    )
