"""The ``[passenger]``, ``[svc]`` and ``[controller]`` tables: which FMU plays the role and the
parameters the scenario sets on it."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from orchestrator.inputs.fields import check_keys, fmu_path, numbers


@dataclass(frozen=True)
class PassengerTable:
    fmu: str = "Passenger12DOF.fmu"
    parameters: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class SvcTable:
    parameter_set: str = "IN1"
    """A named SVC parameter set (svc_fmu.params.PARAMETER_SETS)."""
    parameters: Mapping[str, float] = field(default_factory=dict)
    """Values on top of the set."""


@dataclass(frozen=True)
class ControllerTable:
    fmu: str = ""
    """Empty: no controller."""
    parameters: Mapping[str, float] = field(default_factory=dict)


def parse_passenger(source: str, data: Mapping[str, Any]) -> PassengerTable:
    check_keys(source, "passenger", dict(data), {"fmu", "parameters"})
    fmu = fmu_path(source, "passenger.fmu", data["fmu"], "Passenger12DOF.fmu") \
        if "fmu" in data else PassengerTable.fmu
    return PassengerTable(fmu, numbers(source, "passenger.parameters",
                                       data.get("parameters", {})))


def parse_svc(source: str, data: Mapping[str, Any]) -> SvcTable:
    check_keys(source, "svc", dict(data), {"parameter_set", "parameters"})
    return SvcTable(str(data.get("parameter_set", "IN1")),
                    numbers(source, "svc.parameters", data.get("parameters", {})))


def parse_controller(source: str, data: Mapping[str, Any]) -> ControllerTable:
    check_keys(source, "controller", dict(data), {"fmu", "parameters"})
    return ControllerTable(
        fmu_path(source, "controller.fmu", data.get("fmu"), "ActiveRollController.fmu"),
        numbers(source, "controller.parameters", data.get("parameters", {})))
