"""Do-nothing FMUs with the ports of Vehicle, Passenger12DOF and SVC: the floor of the design.

Each is a :class:`mscosim_slave.core_slave.CoreSlave` (the project's fast value accessors, the
same variables, units and start values) whose ``doStep`` does nothing, built with the same
pythonfmu pipeline (orchestrator/build/fmu_build.py). The master, FMPy and pythonfmu then do all
the per-step work they do for the real FMUs, and the physics none.
"""

from __future__ import annotations

from pathlib import Path

from orchestrator.build.fmu_build import FmuSpec, build_fmu

_SLAVE = '''"""Do-nothing FMU with the ports of {identifier}.fmu (benchmarks/floor_fmus.py)."""

from mscosim_slave.core_slave import CoreSlave, Var


class {identifier}(CoreSlave):
    """The ports of {identifier}.fmu; doStep does nothing."""

    author = "mscosim"
    description = "do-nothing FMU with the ports of {identifier}.fmu (benchmark floor)"

    PARAMETERS = {parameters}
    INPUTS = {inputs}
    OUTPUTS = {outputs}

    def exit_initialization_mode(self) -> None:
        pass

    def do_step(self, current_time: float, step_size: float) -> bool:
        return True
'''


def _slave_classes() -> dict[str, type]:
    from passenger_fmu.passenger12dof_slave import Passenger12DOF
    from svc_fmu.svc_slave import SVC
    from vehicle_fmu.vehicle_slave import Vehicle

    return {"vehicle": Vehicle, "passenger": Passenger12DOF, "svc": SVC}


def build_floor_fmus(out_dir: Path) -> dict[str, Path]:
    """Build the three do-nothing FMUs into ``out_dir``; returns their paths by role."""
    out_dir = Path(out_dir)
    paths = {}
    for role, cls in _slave_classes().items():
        identifier = cls.__name__
        package = out_dir / "src" / f"floor_{role}"
        package.mkdir(parents=True, exist_ok=True)
        (package / "__init__.py").write_text("")
        (package / f"floor_{role}_slave.py").write_text(_SLAVE.format(
            identifier=identifier, parameters=repr(cls.PARAMETERS), inputs=repr(cls.INPUTS),
            outputs=repr(cls.OUTPUTS)))
        spec = FmuSpec(identifier, f"floor_{role}", f"floor_{role}_slave.py", 0.01, 20.0,
                       source_dir=str(package))
        paths[role] = build_fmu(spec, out_dir / "fmus")
    return paths
