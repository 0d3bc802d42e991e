"""One co-simulation FMU that holds the system: FMPy's container FMU (``fmpy.container_fmu``).

``mscosim container -o MotionSickness.fmu [SCENARIO.toml]`` writes an FMI 2.0 co-simulation FMU
whose binary is FMPy's generic container (a Rust library shipped with FMPy >= 0.3.28). It
extracts the FMUs of the scenario's System (:mod:`orchestrator.exports.shipping`, the one the
master runs) under ``resources/``: by default the command source (``ScenarioCommands.fmu``,
or ``Driver.fmu`` for a scenario with a ``[route]``), a controller and the car's limits if the
scenario has one, Vehicle.fmu, the passenger FMU and SVC.fmu, wired as the master wires
them. It exposes

* no input (self-contained), or with ``open_inputs`` (``--open-inputs``) ``steer`` (rad);
* every output of the FMUs (``lat_acc``, ``roll``, ``head_roll``, ``msi``, ``conflict``...; a
  name two FMUs share, such as the source's ``steer``, is prefixed ``<role>.``);
* every Real FMU parameter as a parameter ``<component>.<name>`` whose start value is the
  scenario's value (or the FMU's default); change one with ``simulate_fmu(start_values=...)``.

The container's master (``doFixedStep`` in FMPy's ``native/container-fmu/.../lib.rs``) steps
every component with its current inputs, then copies all connections: a Jacobi scheme with a
fixed internal step (``fixedInternalStepSize`` = the scenario's step; the host's step must be a
multiple of it). Compare it with ``run_scenario(..., method="jacobi")``. Container inputs are
passed straight to the vehicle when the host sets them, so a host that sets ``steer(t)`` before
``doStep(t, h)`` (FMPy's ``simulate_fmu`` does) gives the vehicle its input one step later than
the orchestrator (which sets ``steer(t + h)``); :func:`steer_signal` takes a ``lead`` for that.

The nested FMUs are pythonfmu FMUs: they run in the host's Python (as anywhere in FMPy). A
non-Python host needs libpython loadable (see docs/fmus.md, "Non-Python hosts").
"""

from __future__ import annotations

import argparse
import hashlib
import tempfile
import uuid
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator import arguments as A
from orchestrator.cosim.system import System
from orchestrator.exports.shipping import export_system, parameter_rows, payload
from orchestrator.inputs.scenario import Scenario

MODEL_NAME = "MotionSickness"


def configuration(system: System, files: dict[str, Path]):
    """The fmpy.container_fmu Configuration of a System whose FMUs (as shipped) are the
    files ``files`` by component."""
    from fmpy import read_model_description
    from fmpy.container_fmu.config import Component, Configuration

    from orchestrator.cosim.scenario_system import output_columns

    names = system.names()
    mds = {n: read_model_description(str(files[n])) for n in names}
    comps = {n: Component(name=n, filename=Path(files[n]), modelDescription=mds[n])
             for n in names}
    var = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
    variables, mappings = _interface(system, comps, var)
    outputs = []
    for comp, columns in output_columns(
        {n: [v.name for v in md.modelVariables if v.causality == "output"]
         for n, md in mds.items()}).items():
        for inner_name, name in columns.items():
            inner = var[comp][inner_name]
            v = _variable(name, "output", inner.unit, f"{comp}: {inner.description or inner_name}")
            variables.append(v)
            mappings[v] = [(comps[comp], inner)]
            outputs.append(v)
    md = _model_description(system, mds, files, variables, outputs)
    return Configuration(parallelDoStep=False, modelDescription=md,
                         components=[comps[n] for n in names],
                         connections=_connections(system, comps, var),
                         variableMappings=mappings)


def _variable(name: str, causality: str, unit: str | None, description: str,
              start: str | None = None):
    from fmpy.model_description import ModelVariable

    if causality == "parameter":
        return ModelVariable(name=name, type="Real", causality="parameter", variability="fixed",
                             initial="exact", description=description, unit=unit, start=start,
                             canHandleMultipleSetPerTimeInstant=False)
    if causality == "input":
        return ModelVariable(name=name, type="Real", causality="input", variability="continuous",
                             description=description, unit=unit, start=start)
    return ModelVariable(name=name, type="Real", causality="output", variability="continuous",
                         initial="calculated", description=description, unit=unit,
                         canHandleMultipleSetPerTimeInstant=False)


def _interface(system: System, comps: dict, var: dict) -> tuple[list, dict]:
    """time, the open inputs and the parameters, with their mappings to the components."""
    from fmpy.model_description import ModelVariable

    variables = [ModelVariable(name="time", type="Real", causality="independent",
                               variability="continuous", description="simulation time",
                               canHandleMultipleSetPerTimeInstant=False)]
    mappings: dict = {}
    for name, unit in system.inputs:
        targets = [(comps[lk.dst], var[lk.dst][lk.dst_var]) for lk in system.connections
                   if lk.src is None and lk.src_var == name]
        v = _variable(name, "input", unit, targets[0][1].description, start="0.0")
        variables.append(v)
        mappings[v] = targets
    for comp, pname, value, unit in parameter_rows(system):
        inner = var[comp][pname]
        v = _variable(f"{comp}.{pname}", "parameter", unit, inner.description,
                      start=repr(float(value)))
        variables.append(v)
        mappings[v] = [(comps[comp], inner)]
    return variables, mappings


def _connections(system: System, comps: dict, var: dict) -> list:
    """One Connection per pair of components, every link between them."""
    from attrs import evolve
    from fmpy.container_fmu.config import Connection

    pairs: dict[tuple[str, str], list] = {}
    for lk in system.connections:
        if lk.src is not None:
            pairs.setdefault((lk.src, lk.dst), []).append(lk)

    # fmpy.container_fmu writes a connection's type from its first connector as is, and the
    # container library knows only FMI 3 type names: "Real" (FMI 2) must be passed as
    # "Float64" or the container refuses container.json at instantiation.
    def f64(v):
        return evolve(v, type="Float64")

    return [Connection(comps[src], [f64(var[src][lk.src_var]) for lk in links], comps[dst],
                       [f64(var[dst][lk.dst_var]) for lk in links])
            for (src, dst), links in pairs.items()]


def _model_description(system: System, mds: dict, files: dict, variables: list,
                       outputs: list):
    from fmpy.model_description import (
        BaseUnit,
        CoSimulation,
        DefaultExperiment,
        ModelDescription,
        Unit,
        Unknown,
    )

    from orchestrator.units import base_units

    unit_defs = []
    for u in sorted({v.unit for v in variables if v.unit}):
        factor, exps = base_units(u)
        unit_defs.append(Unit(name=u, baseUnit=BaseUnit(factor=factor, **exps)))
    digest = hashlib.sha256()
    for name in system.names():
        digest.update(mds[name].guid.encode())
        digest.update(hashlib.sha256(Path(files[name]).read_bytes()).digest())
    for v in variables:
        digest.update(f"{v.name}={v.start}\n".encode())
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, digest.hexdigest())) + "}"
    md = ModelDescription(
        fmiVersion="2.0", modelName=MODEL_NAME, instantiationToken=guid,
        description=f"{' -> '.join(system.names())} ({system.name}), FMPy container FMU",
        generationTool="mscosim (fmpy.container_fmu)",
        unitDefinitions=unit_defs,
        defaultExperiment=DefaultExperiment(startTime="0.0", stopTime=repr(system.stop_time),
                                            stepSize=repr(system.step)),
        coSimulation=CoSimulation(modelIdentifier="container_fmu",
                                  fixedInternalStepSize=system.step),
        modelVariables=variables,
    )
    md.outputs = [Unknown(variable=v) for v in outputs]
    md.initialUnknowns = [Unknown(variable=v) for v in outputs]
    return md


def build_container(scenario: Scenario, out: Path, fmu_dir: Path | None = None,
                    build: bool = True, open_inputs: bool = False) -> Path:
    """Write the container FMU of ``scenario`` to ``out``."""
    from fmpy.container_fmu.cli import create_container_fmu

    system = export_system(scenario, fmu_dir, build, open_inputs)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mscosim_container_") as tmp:
        files = {}
        for comp in system.components:  # the FMUs as shipped (a source carries its table)
            files[comp.name] = Path(tmp) / "fmus" / comp.fmu.name
            files[comp.name].parent.mkdir(exist_ok=True)
            files[comp.name].write_bytes(payload(comp))
        config = configuration(system, files)
        unzipdir = Path(tmp) / "container"
        unzipdir.mkdir()  # create_container_fmu wipes and recreates this folder
        target = Path(tmp) / "container.fmu"
        create_container_fmu(config, unzipdir, target)
        _repack(target, out)
    return out


def _repack(src: Path, dst: Path) -> None:
    """Copy the archive sorted, with fixed dates, and without the stray ``Container.zip``
    that ``create_container_fmu`` (FMPy 0.3.32) zips into the FMU (it builds the archive
    inside the folder it archives)."""
    from orchestrator.build.fmu_build import write_archive_atomically

    with zipfile.ZipFile(src) as zin:
        entries = {i.filename: zin.read(i) for i in zin.infolist()
                   if not i.is_dir() and i.filename != "Container.zip"}
    write_archive_atomically(dst, entries)


def steer_signal(scenario: Scenario, step: float | None = None, lead: float = 0.0
                 ) -> np.ndarray:
    """The steering (rad) as FMPy's ``simulate_fmu(input=...)`` wants it: a structured array
    (time, steer) on the step grid, holding ``steer(t + lead)`` at ``t``."""
    from orchestrator.cosim.scenario_system import prepare_steering

    scenario = prepare_steering(scenario)
    h = scenario.step if step is None else step
    t = np.arange(int(round(scenario.duration / h)) + 2) * h
    values = scenario.steering.signal(scenario.base_dir)(t + lead)
    return np.array(list(zip(t, values)), dtype=[("time", np.float64), ("steer", np.float64)])


def simulate(path: Path, scenario: Scenario, step: float | None = None, lead: float = 0.0,
             outputs: list[str] | None = None, start_values: dict | None = None
             ) -> pd.DataFrame:
    """Run the container FMU with ``fmpy.simulate_fmu``; an open-input container gets the
    scenario's steering (shifted by ``lead``), a self-contained one no input."""
    from fmpy import read_model_description, simulate_fmu

    h = scenario.step if step is None else step
    md = read_model_description(str(path), validate=False)
    has_steer = any(v.name == "steer" and v.causality == "input" for v in md.modelVariables)
    result = simulate_fmu(str(path), start_time=0.0, stop_time=scenario.duration,
                          step_size=h, output_interval=h, fmi_type="CoSimulation",
                          input=steer_signal(scenario, h, lead) if has_steer else None,
                          output=outputs, start_values=start_values or {})
    return pd.DataFrame({name: result[name] for name in result.dtype.names})


# -- command line ---------------------------------------------------------------------------

def _cmd_container(args: argparse.Namespace) -> int:
    from orchestrator.exports.output_paths import check_output_file
    from orchestrator.inputs.scenario import load
    from orchestrator.studies.reproduce import scenario_path

    scenario = load(args.scenario or scenario_path("CASE2-2"))
    if args.step:
        scenario = scenario.replace(step=args.step,
                                    output_interval=max(args.step, scenario.output_interval))
    check_output_file(args.out, "-o")
    out = build_container(scenario, args.out, args.fmus,
                          open_inputs=args.open_inputs)
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(out))
    how = "input steer (rad)" if args.open_inputs else "self-contained (no input)"
    print(f"wrote {out}: FMI 2.0 co-simulation, {how}, fixed internal step "
          f"{scenario.step:g} s, parameters of {scenario.name}")
    print("fmpy validate: " + ("no problems found" if not problems else "; ".join(problems)))
    return 0 if not problems else 1


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("container", help="combine the three FMUs into one container FMU")
    p.add_argument("scenario", nargs="?", type=A.SCENARIO,
                   help="scenario whose parameters become the start values (default CASE2-2)")
    p.add_argument("-o", "--out", required=True, type=A.out_file("-o", ".fmu"),
                   help="FMU to write, e.g. MotionSickness.fmu")
    A.add_step(p, "internal step (default the scenario's)")
    A.add_fmus(p)
    p.add_argument("--open-inputs", action="store_true",
                   help="expose steer as an input for the host to drive, instead of the "
                        "command source inside the container")
    p.set_defaults(func=_cmd_container)
