"""Check that an FMU can play a role (vehicle, passenger, SVC): FMI kind, ports, units."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from orchestrator.cosim.connections import ROLE_PORTS, ROLE_STRINGS
from orchestrator.cosim.fmu_instance import load_model_description
from orchestrator.errors import UserError


@dataclass
class PortReport:
    """What an FMU offers against what its role needs."""

    path: Path
    role: str
    fmi: str = ""
    problems: list[str] = field(default_factory=list)
    extra: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def text(self) -> str:
        lines = [f"{self.path.name} as {self.role}: {self.fmi}"]
        lines += [f"  problem: {p}" for p in self.problems]
        if self.extra:
            lines.append(f"  extra variables (allowed): {', '.join(self.extra)}")
        lines.append("  OK" if self.ok else f"  {len(self.problems)} problem(s)")
        return "\n".join(lines)


def check_fmu(path: Path, role: str) -> PortReport:
    """Compare the FMU's variables with the port contract of ``role``."""
    if role not in ROLE_PORTS:
        raise UserError(f"unknown role {role!r}; choose one of {', '.join(ROLE_PORTS)}")
    path = Path(path)
    md = load_model_description(path)
    report = PortReport(path, role, f"FMI {md.fmiVersion} co-simulation, model "
                                    f"{md.coSimulation.modelIdentifier}")
    variables = {v.name: v for v in md.modelVariables}
    wanted = {name for name, _, _ in ROLE_PORTS[role]}
    for name, causality, unit in ROLE_PORTS[role]:
        var = variables.get(name)
        if var is None:
            report.problems.append(f"missing {causality} {name!r} [{unit}]")
            continue
        if var.causality != causality:
            report.problems.append(f"{name!r} is declared {var.causality}, the role needs "
                                   f"{causality}")
        if var.type != "Real":
            report.problems.append(f"{name!r} is {var.type}, the role needs Real")
        if (var.unit or "") != unit:
            report.problems.append(f"{name!r} has unit {var.unit or 'none'!r}, the role needs "
                                   f"{unit!r}")
    for name in ROLE_STRINGS.get(role, ()):
        var = variables.get(name)
        if var is None or var.type != "String" or var.causality != "parameter":
            report.problems.append(f"missing String parameter {name!r}")
    report.extra = sorted(n for n, v in variables.items()
                          if n not in wanted and v.causality in ("input", "output"))
    return report


def check_role(path: Path, role: str) -> None:
    """Raise a UserError with the report when the FMU does not fit the role."""
    report = check_fmu(path, role)
    if not report.ok:
        raise UserError(f"{path} cannot be the {role} FMU:\n{report.text()}")
