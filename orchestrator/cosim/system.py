"""A co-simulation system as data: components, connections, the step, the order, the outputs.

One ``System`` describes what runs, whoever runs it: :mod:`orchestrator.cosim.master` steps
it, :mod:`orchestrator.exports.ssp` and :mod:`orchestrator.exports.container` write it, and
:func:`orchestrator.exports.ssp.read_system` reads an SSP archive back into one.
:func:`orchestrator.cosim.scenario_system.system_of` builds it from a scenario (the one place
where the roles are wired). The split follows libcosim's: a system structure as data, an
algorithm that steps it, observers that record.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from orchestrator.errors import UserError

GAUSS_SEIDEL = "gauss-seidel"
JACOBI = "jacobi"
METHODS = (GAUSS_SEIDEL, JACOBI)


@dataclass(frozen=True)
class Component:
    """One FMU instance of the system."""

    name: str
    """Instance name, unique in the system (the role's name for the shipped systems)."""
    fmu: Path
    role: str = ""
    """The port contract it plays (orchestrator.cosim.connections.ROLE_PORTS); "" for none."""
    parameters: Mapping[str, float] = field(default_factory=dict)
    """Real parameters set before initialisation (the rest keep the FMU's start values)."""
    strings: Mapping[str, str] = field(default_factory=dict)
    """String parameters (a table's text) set before initialisation. The exports ship each
    as a resource file of the FMU instead (orchestrator.exports.writers.STRING_RESOURCES):
    FMPy's and libcosim's SSP masters set no String parameters."""


@dataclass(frozen=True)
class Connection:
    """An output of one component feeding an input of another. ``src`` None is an input of
    the system itself (a host drives it; the master refuses such a system)."""

    src: str | None
    src_var: str
    dst: str
    dst_var: str
    relative: bool = False
    """Feed the output's change since initialisation, not its value (the passenger's seat
    reaction in two-way coupling: the car's mass already carries its occupants)."""


@dataclass(frozen=True)
class System:
    """Components in stepping order, their connections, and how to run and record them."""

    name: str
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]
    step: float
    """s. The communication step."""
    stop_time: float
    """s. The experiment's end (it starts at 0)."""
    method: str = GAUSS_SEIDEL
    """Gauss-Seidel: each component in turn, fed its upstream outputs at the new time (the
    outputs of components later in the order are those of the step before). Jacobi: every
    component fed the outputs of the step before, as FMPy's and libcosim's masters do."""
    initialization: tuple[str, ...] = ()
    """Components in the order they are initialised, each fed the outputs of those before it
    (default: the stepping order)."""
    outputs: tuple[tuple[str, str, str], ...] = ()
    """(column, component, variable) recorded; a variable may be an input (the value the
    master fed it). Empty: every output, as ``component.variable``."""
    output_interval: float | None = None
    """s. Time between recorded rows (a multiple of ``step``; default ``step``)."""
    inputs: tuple[tuple[str, str], ...] = ()
    """(name, unit) of the system's own inputs (a host drives them)."""
    description: str = ""

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise UserError(f"system {self.name} has no component {name!r} (it has "
                        f"{', '.join(c.name for c in self.components)})")

    def names(self) -> list[str]:
        return [c.name for c in self.components]

    def into(self, name: str) -> list[Connection]:
        """The connections feeding component ``name``, in the system's order."""
        return [c for c in self.connections if c.dst == name]

    def init_order(self) -> list[str]:
        return list(self.initialization or self.names())

    def recorded(self) -> tuple[tuple[str, str, str], ...]:
        """The recorded (column, component, variable); needs the FMUs' outputs when empty."""
        if self.outputs:
            return self.outputs
        from orchestrator.cosim.fmu_instance import load_model_description

        return tuple((f"{c.name}.{v.name}", c.name, v.name) for c in self.components
                     for v in load_model_description(c.fmu).modelVariables
                     if v.causality == "output")

    def validate(self) -> System:
        """Refuse a system that cannot run, naming the problem."""
        names = self.names()
        if len(set(names)) != len(names):
            raise UserError(f"system {self.name}: two components share a name ({names})")
        if self.method not in METHODS:
            raise UserError(f"unknown master method {self.method!r}; use {GAUSS_SEIDEL} or "
                            f"{JACOBI}")
        if not self.step > 0 or not self.stop_time > 0:
            raise UserError(f"system {self.name}: step {self.step} s and stop time "
                            f"{self.stop_time} s must be > 0")
        every = (self.output_interval or self.step) / self.step
        if abs(every - round(every)) > 1e-9 or round(every) < 1:
            raise UserError(f"system {self.name}: the output interval "
                            f"{self.output_interval} s is not a multiple of the step "
                            f"{self.step} s")
        known = set(names) | {None}
        for c in self.connections:
            if c.src not in known or c.dst not in known:
                raise UserError(f"system {self.name}: connection {c.src}.{c.src_var} -> "
                                f"{c.dst}.{c.dst_var} names a component it does not have")
        if sorted(self.init_order()) != sorted(names):
            raise UserError(f"system {self.name}: the initialisation order "
                            f"{self.init_order()} must list each component once")
        return self
