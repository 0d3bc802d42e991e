"""The system an export hands to another tool: components, wiring, parameters, open inputs.

Both exports (the SSP archive, :mod:`orchestrator.exports.ssp`; the container FMU,
:mod:`orchestrator.exports.container`) describe the same system, built here:

* **self-contained** (the default): a command source steps with the three FMUs, so the
  system runs with no input from the host. A scenario with a ``[route]`` gets the route
  driver (``Driver.fmu``, closed loop: the vehicle's pose in, ``steer`` and ``ax_cmd`` out),
  its road shipped as ``resources/route.csv`` inside the driver FMU; any other scenario gets
  ``ScenarioCommands.fmu`` (scenario_commands_fmu/): its steering and, with a ``[speed]``
  profile, the speed controller of the master (``ax_cmd`` from the vehicle's ``speed``), the
  table shipped as ``resources/commands.csv`` inside that FMU. Both FMUs read those files
  only when their String parameter is empty: FMPy's SSP master sets no String parameters
  (a file in the FMU serves both exports alike).
* **open inputs**: the vehicle's ``steer`` is an input of the system, which the host drives
  (the archive of earlier versions); a scenario whose speed or steering is closed-loop (a
  ``[speed]`` profile, a ``[route]``) cannot be exported that way and is refused.

The command source's ``lead`` is set to one communication step: FMPy's masters (SSP and
container) are Jacobi and give a source's output to the vehicle one step after it was
computed (scenario_commands_fmu/core.py). The driver keeps its parameters: its commands reach the
vehicle one step later than in the orchestrator (which steps the driver first and hands its
commands to the vehicle in the same step), a part of the loop's delay docs/ssp.md measures.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from orchestrator.cosim import connections as conn
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import Scenario

COMMANDS_FMU = "ScenarioCommands.fmu"
COMMANDS_TABLE = "resources/commands.csv"
ROUTE_TABLE = "resources/route.csv"
RECORDING_TABLE = "resources/recording.csv"

#: Outputs exposed as outputs of the system itself (every FMU output stays a connector of its
#: component); the source's are added when there is one.
SYSTEM_OUTPUTS: tuple[tuple[str, str], ...] = (
    ("vehicle", "lat_acc"), ("vehicle", "roll"), ("vehicle", "yaw_rate"),
    ("passenger", "head_roll"), ("passenger", "head_roll_rel"),
    ("svc", "msi"), ("svc", "conflict"),
)


@dataclass(frozen=True)
class Link:
    """One connection; ``src_role`` None is an input of the system, ``dst_role`` None an
    output of the system."""

    src_role: str | None
    src: str
    dst_role: str | None
    dst: str


@dataclass
class ExportSystem:
    """What both exports write: see the module docstring."""

    scenario: Scenario
    roles: tuple[str, ...]
    """Components, the command source (if any) first, then ``connections.ROLES``."""
    fmus: dict[str, Path]
    """Role -> the FMU file as built."""
    payload: dict[str, bytes]
    """Role -> the FMU as shipped (the source with its table added)."""
    links: list[Link]
    parameters: dict[str, dict[str, float]]
    """Role -> parameter values set by the scenario (the rest keep the FMU's start values)."""
    source: str | None = None
    """``"commands"``, ``"driver"`` or None (open inputs)."""
    inputs: list[tuple[str, str]] = field(default_factory=list)
    """System inputs (name, unit)."""
    outputs: list[tuple[str, str]] = field(default_factory=list)
    """System outputs (role, name)."""

    def file_name(self, role: str) -> str:
        return self.fmus[role].name

    def connected_inputs(self, role: str) -> list[str]:
        return [lk.dst for lk in self.links if lk.dst_role == role]


def with_resource(fmu: Path, name: str, data: bytes) -> bytes:
    """The bytes of ``fmu`` with the entry ``name`` added (or replaced), repacked sorted
    with fixed dates like every archive the build writes."""
    from orchestrator.build.fmu_build import write_archive

    with zipfile.ZipFile(fmu) as zf:
        entries = {i.filename: zf.read(i) for i in zf.infolist() if not i.is_dir()}
    entries[name] = data
    buf = io.BytesIO()
    write_archive(buf, entries)  # type: ignore[arg-type] - zipfile takes a file object too
    return buf.getvalue()


def command_table(scenario: Scenario) -> bytes:
    """The scenario's steering (and speed controller's reference) on its step grid, one step
    past the end (a Jacobi master's lead reads it there)."""
    from orchestrator.cosim.master import _speed_controller
    from scenario_commands_fmu.core import CommandTable

    h = scenario.step
    times = np.arange(int(round(scenario.duration / h)) + 2) * h
    steer = scenario.steering.signal(scenario.base_dir)(times)
    ctrl = _speed_controller(scenario, times)
    if ctrl is None:
        table = CommandTable(times, np.asarray(steer, dtype=float))
    else:
        table = CommandTable(times, np.asarray(steer, dtype=float), np.array(ctrl.v),
                             np.array(ctrl.ff))
    return table.to_text().encode()


def _motion_replay(scenario: Scenario) -> bool:
    return scenario.recording is not None and scenario.recording.mode == "motion"


def _motion_table(scenario: Scenario) -> bytes:
    """A motion replay's table for RecordedVehicle.fmu (docs/recorded.md)."""
    from orchestrator.recordings.imu_replay import motion_table

    spec = scenario.recording
    table = motion_table(spec, spec.log(), scenario.duration, scenario.step)
    return table.to_text().encode()


def _refuse(scenario: Scenario, open_inputs: bool) -> None:
    if scenario.coupling != "one-way":
        raise UserError(f"{scenario.source or scenario.name}: coupling = {scenario.coupling!r}; "
                        "only the one-way wiring is exported (vehicle -> passenger -> SVC); "
                        "set coupling = \"one-way\"")
    if scenario.controller_fmu:
        raise UserError(f"{scenario.source or scenario.name}: a [controller] is not part of "
                        "the exported system; drop the [controller] table or run it with "
                        "`mscosim run`")
    if open_inputs and _motion_replay(scenario):
        raise UserError(f"{scenario.source or scenario.name}: a motion replay has no steering "
                        "input to leave open (the recorded vehicle carries its motion); export "
                        "it without --open-inputs")
    if open_inputs and (scenario.route is not None or scenario.speed is not None):
        what = "[route]" if scenario.route is not None else "[speed] profile"
        raise UserError(f"{scenario.source or scenario.name}: a {what} is closed-loop (the "
                        "commands depend on the vehicle's motion) and cannot be left to the "
                        "host; export it without --open-inputs (self-contained)")


def _source(scenario: Scenario, fmu_dir: Path) -> tuple[str, Path, bytes, dict[str, float]]:
    """(role, FMU file, FMU bytes with the table, parameters) of the command source."""
    from orchestrator.cosim.fmu_files import resolve_fmu

    initial_speed = float(scenario.vehicle_params().initial_speed)
    if scenario.route is not None:
        from orchestrator.cosim.driver_link import driver_path
        from orchestrator.inputs.route_scenario import CAR_PARAMETERS

        path = driver_path(scenario, fmu_dir)
        from fmpy import read_model_description

        names = {v.name for v in read_model_description(str(path)).modelVariables}
        params = {k: float(v) for k, v in scenario.route.driver.items()
                  if k in names or k not in CAR_PARAMETERS}
        if "initial_speed" in names:  # FMPy's masters start the speed input at 0
            params["initial_speed"] = initial_speed
        return ("driver", path, with_resource(path, ROUTE_TABLE, scenario.route.table.encode()),
                params)
    path = resolve_fmu(COMMANDS_FMU, fmu_dir)
    params = {"lead": scenario.step, "initial_speed": initial_speed}
    if scenario.speed is not None:
        params["speed_gain"] = scenario.speed.gain
    return "commands", path, with_resource(path, COMMANDS_TABLE, command_table(scenario)), params


def _source_links(source: str, vehicle_inputs: set[str], scenario: Scenario,
                  path: Path) -> list[Link]:
    if source == "driver":
        from fmpy import read_model_description

        driver_outputs = {v.name for v in read_model_description(str(path)).modelVariables
                          if v.causality == "output"}
        links = [Link("vehicle", s, "driver", d) for s, d in conn.VEHICLE_TO_DRIVER]
        return links + [Link("driver", s, "vehicle", d) for s, d in conn.driver_links(
            vehicle_inputs, driver_outputs, conn.route_climbs(scenario.route.table))]
    links = [Link("commands", "steer", "vehicle", "steer")]
    if scenario.speed is not None:
        links += [Link("vehicle", "speed", "commands", "speed"),
                  Link("commands", "ax_cmd", "vehicle", "ax_cmd")]
    return links


def build_system(scenario: Scenario, fmu_dir: Path | None = None, build: bool = True,
                 open_inputs: bool = False) -> ExportSystem:
    """The exported system of ``scenario`` (FMUs built first when ``build``)."""
    from fmpy import read_model_description

    from orchestrator.build import fmu_build
    from orchestrator.cosim.master import prepare_steering, role_fmus, role_parameters

    _refuse(scenario, open_inputs)
    scenario = prepare_steering(scenario)
    fmu_dir = Path(fmu_dir) if fmu_dir is not None else fmu_build.default_fmu_dir()
    if build:
        fmu_build.ensure_fmus(fmu_dir)
    fmus = role_fmus(scenario, fmu_dir)
    params = role_parameters(scenario)
    payload = {role: fmus[role].read_bytes() for role in conn.ROLES}
    vehicle_vars = read_model_description(str(fmus["vehicle"])).modelVariables
    vehicle_inputs = {v.name for v in vehicle_vars if v.causality == "input"}
    vehicle_outputs = {v.name for v in vehicle_vars if v.causality == "output"}
    links: list[Link] = []
    inputs: list[tuple[str, str]] = []
    outputs = list(SYSTEM_OUTPUTS)
    source = None
    if _motion_replay(scenario):  # the recorded vehicle carries its motion, needs no source
        payload["vehicle"] = with_resource(fmus["vehicle"], RECORDING_TABLE,
                                           _motion_table(scenario))
    elif open_inputs:
        inputs.append(("steer", "rad"))
        links.append(Link(None, "steer", "vehicle", "steer"))
    else:
        source, path, data, values = _source(scenario, fmu_dir)
        fmus = {source: path, **fmus}
        payload[source] = data
        params[source] = values
        links += _source_links(source, vehicle_inputs, scenario, path)
        outputs.append(("vehicle", "speed"))
        if source == "driver":
            outputs.append(("driver", "tracking_error"))
    links += [Link("vehicle", s, "passenger", d) for s, (_, d) in
              zip(conn.seat_port_sources(vehicle_outputs), conn.VEHICLE_TO_PASSENGER)]
    links += [Link("passenger", s, "svc", d) for s, d in conn.PASSENGER_TO_SVC]
    links += [Link(role, name, None, name) for role, name in outputs]
    # Both formats file each FMU under its name (the container under its stem).
    stems = [p.stem for p in fmus.values()]
    if len(set(stems)) != len(stems):
        raise UserError(f"two roles use FMUs of the same name ({', '.join(stems)}); rename one")
    return ExportSystem(scenario=scenario, roles=tuple(fmus), fmus=fmus, payload=payload,
                        links=links, parameters={r: params[r] for r in fmus}, source=source,
                        inputs=inputs, outputs=outputs)


def parameter_rows(system: ExportSystem) -> list[tuple[str, float, str]]:
    """(``role.name``, value, unit) of every Real FMU parameter: the scenario's value where
    it gives one, else the FMU's start value. A value the FMU has no parameter for is an
    error (another tool would silently ignore it). String parameters (the driver's route)
    are left out: their content ships as a resource of the FMU."""
    from fmpy import read_model_description

    rows: list[tuple[str, float, str]] = []
    for role in system.roles:
        path = system.fmus[role]
        md = read_model_description(str(path), validate=False)
        params = {v.name: v for v in md.modelVariables if v.causality == "parameter"}
        values = system.parameters.get(role, {})
        unknown = sorted(set(values) - set(params))
        if unknown:
            raise UserError(f"{path.name} has no parameter {', '.join(unknown)} "
                            f"(given by the scenario for the {role})")
        for name, var in params.items():
            if var.type != "Real":
                continue
            value = float(values[name]) if name in values else float(var.start)
            rows.append((f"{role}.{name}", value, var.unit or "1"))
    return rows
