"""One co-simulation FMU that holds the three: FMPy's container FMU (``fmpy.container_fmu``).

``mscosim container -o MotionSickness.fmu [SCENARIO.toml]`` writes an FMI 2.0 co-simulation FMU
whose binary is FMPy's generic container (a Rust library shipped with FMPy >= 0.3.28). It
extracts Vehicle.fmu, the passenger FMU and SVC.fmu under ``resources/``, wires them with the
one-way connections of :mod:`orchestrator.cosim.connections` and exposes

* ``steer`` (rad) as its only input;
* every output of the three FMUs (``lat_acc``, ``roll``, ``head_roll``, ``msi``,
  ``conflict``...; a name two FMUs share would be prefixed ``<role>.``);
* every FMU parameter as a parameter ``<role>.<name>`` whose start value is the scenario's
  value (or the FMU's default); change one with ``simulate_fmu(start_values=...)``.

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

from orchestrator.cosim import connections as conn
from orchestrator.cosim.connections import ROLES
from orchestrator.inputs.scenario import Scenario

MODEL_NAME = "MotionSickness"


def configuration(scenario: Scenario, fmus: dict[str, Path]):
    """The fmpy.container_fmu Configuration of the three FMUs for ``scenario``."""
    from attrs import evolve
    from fmpy import read_model_description
    from fmpy.container_fmu.config import Component, Configuration, Connection
    from fmpy.model_description import (
        BaseUnit,
        CoSimulation,
        DefaultExperiment,
        ModelDescription,
        ModelVariable,
        Unit,
        Unknown,
    )

    from orchestrator.cosim.master import output_columns
    from orchestrator.exports.ssp import parameter_table
    from orchestrator.units import base_units

    mds = {role: read_model_description(str(fmus[role])) for role in ROLES}
    comps = {role: Component(name=role, filename=Path(fmus[role]), modelDescription=mds[role])
             for role in ROLES}
    var = {role: {v.name: v for v in md.modelVariables} for role, md in mds.items()}

    variables = [ModelVariable(name="time", type="Real", causality="independent",
                               variability="continuous", description="simulation time",
                               canHandleMultipleSetPerTimeInstant=False)]
    mappings: dict = {}

    def add(v, targets) -> None:
        variables.append(v)
        mappings[v] = targets

    steer = var["vehicle"]["steer"]
    add(ModelVariable(name="steer", type="Real", causality="input", variability="continuous",
                      description=steer.description, unit="rad", start="0.0"),
        [(comps["vehicle"], steer)])
    for name, value, unit in parameter_table(scenario, fmus):
        role, pname = name.split(".", 1)
        inner = var[role][pname]
        add(ModelVariable(name=name, type="Real", causality="parameter", variability="fixed",
                          initial="exact", description=inner.description, unit=unit,
                          start=repr(float(value)), canHandleMultipleSetPerTimeInstant=False),
            [(comps[role], inner)])
    outputs = []
    for role, names in output_columns(
        {role: [v.name for v in md.modelVariables if v.causality == "output"]
         for role, md in mds.items()}).items():
        for inner_name, name in names.items():
            inner = var[role][inner_name]
            v = ModelVariable(name=name, type="Real", causality="output",
                              variability="continuous", initial="calculated",
                              description=f"{role}: {inner.description or inner_name}",
                              unit=inner.unit, canHandleMultipleSetPerTimeInstant=False)
            add(v, [(comps[role], inner)])
            outputs.append(v)

    def link(src: str, dst: str, pairs) -> Connection:
        # fmpy.container_fmu writes a connection's type from its first connector as is, and
        # the container library knows only FMI 3 type names: "Real" (FMI 2) must be passed
        # as "Float64" or the container refuses container.json at instantiation.
        def f64(v):
            return evolve(v, type="Float64")

        return Connection(comps[src], [f64(var[src][s]) for s, _ in pairs], comps[dst],
                          [f64(var[dst][d]) for _, d in pairs])

    links = [link("vehicle", "passenger", conn.VEHICLE_TO_PASSENGER),
             link("passenger", "svc", conn.PASSENGER_TO_SVC)]

    units = sorted({v.unit for v in variables if v.unit})
    unit_defs = []
    for u in units:
        factor, exps = base_units(u)
        unit_defs.append(Unit(name=u, baseUnit=BaseUnit(factor=factor, **exps)))
    digest = hashlib.sha256()
    for role in ROLES:
        digest.update(mds[role].guid.encode())
    for v in variables:
        digest.update(f"{v.name}={v.start}\n".encode())
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, digest.hexdigest())) + "}"
    md = ModelDescription(
        fmiVersion="2.0", modelName=MODEL_NAME, instantiationToken=guid,
        description=f"vehicle -> passenger -> SVC ({scenario.name}), FMPy container FMU",
        generationTool="mscosim (fmpy.container_fmu)",
        unitDefinitions=unit_defs,
        defaultExperiment=DefaultExperiment(startTime="0.0", stopTime=repr(scenario.duration),
                                            stepSize=repr(scenario.step)),
        coSimulation=CoSimulation(modelIdentifier="container_fmu",
                                  fixedInternalStepSize=scenario.step),
        modelVariables=variables,
    )
    md.outputs = [Unknown(variable=v) for v in outputs]
    md.initialUnknowns = [Unknown(variable=v) for v in outputs]
    return Configuration(parallelDoStep=False, modelDescription=md,
                         components=[comps[r] for r in ROLES], connections=links,
                         variableMappings=mappings)


def build_container(scenario: Scenario, out: Path, fmu_dir: Path | None = None,
                    build: bool = True) -> Path:
    """Write the container FMU of ``scenario`` to ``out``."""
    from fmpy.container_fmu.cli import create_container_fmu

    from orchestrator.exports.ssp import export_inputs

    scenario, fmus = export_inputs(scenario, fmu_dir, build)
    config = configuration(scenario, fmus)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mscosim_container_") as tmp:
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
    from orchestrator.build.fmu_build import write_archive

    with zipfile.ZipFile(src) as zin:
        entries = {i.filename: zin.read(i) for i in zin.infolist()
                   if not i.is_dir() and i.filename != "Container.zip"}
    part = dst.with_name(dst.name + ".part")
    write_archive(part, entries)
    part.replace(dst)


def steer_signal(scenario: Scenario, step: float | None = None, lead: float = 0.0
                 ) -> np.ndarray:
    """The steering (rad) as FMPy's ``simulate_fmu(input=...)`` wants it: a structured array
    (time, steer) on the step grid, holding ``steer(t + lead)`` at ``t``."""
    from orchestrator.cosim.master import prepare_steering

    scenario = prepare_steering(scenario)
    h = scenario.step if step is None else step
    t = np.arange(int(round(scenario.duration / h)) + 2) * h
    values = scenario.steering.signal(scenario.base_dir)(t + lead)
    return np.array(list(zip(t, values)), dtype=[("time", np.float64), ("steer", np.float64)])


def simulate(path: Path, scenario: Scenario, step: float | None = None, lead: float = 0.0,
             outputs: list[str] | None = None, start_values: dict | None = None
             ) -> pd.DataFrame:
    """Run the container FMU with ``fmpy.simulate_fmu``, steering from the scenario."""
    from fmpy import simulate_fmu

    h = scenario.step if step is None else step
    result = simulate_fmu(str(path), start_time=0.0, stop_time=scenario.duration,
                          step_size=h, output_interval=h, fmi_type="CoSimulation",
                          input=steer_signal(scenario, h, lead), output=outputs,
                          start_values=start_values or {})
    return pd.DataFrame({name: result[name] for name in result.dtype.names})


# -- command line ---------------------------------------------------------------------------

def _cmd_container(args: argparse.Namespace) -> int:
    from orchestrator.inputs.scenario import load
    from orchestrator.studies.reproduce import scenario_path

    scenario = load(args.scenario or scenario_path("CASE2-2"))
    if args.step:
        scenario = scenario.replace(step=args.step,
                                    output_interval=max(args.step, scenario.output_interval))
    out = build_container(scenario, Path(args.out), Path(args.fmus) if args.fmus else None)
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(out))
    print(f"wrote {out}: FMI 2.0 co-simulation, input steer (rad), fixed internal step "
          f"{scenario.step:g} s, parameters of {scenario.name}")
    print("fmpy validate: " + ("no problems found" if not problems else "; ".join(problems)))
    return 0 if not problems else 1


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("container", help="combine the three FMUs into one container FMU")
    p.add_argument("scenario", nargs="?",
                   help="scenario whose parameters become the start values (default CASE2-2)")
    p.add_argument("-o", "--out", required=True, help="FMU to write, e.g. MotionSickness.fmu")
    p.add_argument("--step", type=float, help="internal step (s, default the scenario's)")
    p.add_argument("--fmus", help="folder of the FMUs (default: fmus/, built when stale)")
    p.set_defaults(func=_cmd_container)
