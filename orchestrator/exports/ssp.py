"""Export a scenario as an SSP 1.0 archive (System Structure and Parameterization).

``mscosim export-ssp SCENARIO.toml -o system.ssp`` writes::

    SystemStructure.ssd        the components, their one-way wiring, a DefaultExperiment
                               with the communication step (libcosim's annotation)
    resources/ScenarioCommands.fmu   the command source (scenario_commands_fmu/), or
    resources/Driver.fmu             the route driver for a scenario with a [route]
    resources/Vehicle.fmu      the FMUs as built by ``mscosim build``
    resources/Passenger12DOF.fmu   (or the scenario's passenger FMU)
    resources/SVC.fmu
    resources/<role>.ssv       every Real parameter of that component with its unit, the
                               scenario's values on top, bound on the component

The system is self-contained (:mod:`orchestrator.exports.system`): the command source's table
(the steering, the speed profile) or the driver's road ships inside its FMU, so FMPy's
``simulate_ssp`` runs the archive with nothing but its parameter set. ``open_inputs=True``
(``--open-inputs``) writes the earlier archive instead: ``steer`` a top-level input connector
wired to ``vehicle.steer``, for the host to drive (``simulate_ssp(..., input={"steer": f})``),
and ``resources/steer.csv`` with the scenario's steering (time s, steer rad).

What other SSP masters need, and so what the archive keeps to: parameter sets bound on each
component (libcosim ignores a system-level binding without a word), no connection to a
connector of the system itself (libcosim cannot read a connection without both elements; the
outputs are the components' own), the step in libcosim's ``osp:FixedStepAlgorithm``
annotation (without it libcosim has no algorithm and crashes).

Only the connected inputs of each FMU appear as connectors: FMPy's reader pairs every input
connector with a connection and fails on one left open. The vehicle's seat-reaction inputs
(``ext_force_y``, ``ext_force_z``, ``ext_moment_x``) therefore stay undeclared and keep their start
value 0 (the one-way, "active bond" coupling of :mod:`orchestrator.cosim.connections`).

FMPy's master (``fmpy.ssp.simulation.simulate_ssp``) is a plain Jacobi loop: every component
steps with the inputs of the previous communication point, then the connections are applied.
Two consequences, handled by :func:`simulate`:

* a result row labelled ``t`` holds the outputs at ``t + h`` (read after ``doStep(t, h)``), and
  there is no row for ``t = 0``;
* every link adds one step of delay and every connector starts at 0 before the first step
  (the SVC's ``f_z`` sees 0 instead of 9.81 m/s^2 for one step, the driver a car at rest).
  With open inputs, the top-level input is sampled at ``t`` and reaches the vehicle one step
  later, so the vehicle sees ``steer(t - h)`` where the orchestrator's masters give it
  ``steer(t + h)`` (two steps): ``lead=2*h`` compensates that.
"""

from __future__ import annotations

import argparse
import io
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator import arguments as A
from orchestrator.errors import UserError
from orchestrator.exports.system import SYSTEM_OUTPUTS, ExportSystem, build_system, parameter_rows
from orchestrator.inputs.scenario import Scenario

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

#: Resource paths inside the archive.
STEER_CSV = "resources/steer.csv"
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
"""The namespace of libcosim's (Open Simulation Platform's) annotations."""


def parameters_ssv(role: str) -> str:
    """The archive path of a component's parameter set."""
    return f"resources/{role}.ssv"


# -- XML ------------------------------------------------------------------------------------

def _unit_elements(parent, units: set[str], prefix: str) -> None:
    from lxml import etree

    from orchestrator.units import base_unit_attributes

    holder = etree.SubElement(parent, f"{{{prefix}}}Units")
    for unit in sorted(units):
        el = etree.SubElement(holder, f"{{{SSC_NS}}}Unit", name=unit)
        etree.SubElement(el, f"{{{SSC_NS}}}BaseUnit", base_unit_attributes(unit))


def ssv_xml(rows: list[tuple[str, float, str]], name: str) -> bytes:
    """A SystemStructureParameterValues document of ``rows`` (name, value, unit)."""
    from lxml import etree

    root = etree.Element(f"{{{SSV_NS}}}ParameterSet", nsmap={"ssv": SSV_NS, "ssc": SSC_NS},
                         version="1.0", name=name)
    params = etree.SubElement(root, f"{{{SSV_NS}}}Parameters")
    for pname, value, unit in rows:
        p = etree.SubElement(params, f"{{{SSV_NS}}}Parameter", name=pname)
        etree.SubElement(p, f"{{{SSV_NS}}}Real", value=repr(float(value)), unit=unit)
    _unit_elements(root, {u for _, _, u in rows}, SSV_NS)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def ssd_xml(system: ExportSystem, system_name: str = "MotionSickness") -> bytes:
    """The SystemStructure.ssd of an exported system (components under resources/)."""
    from fmpy import read_model_description
    from lxml import etree

    scenario = system.scenario
    ssd, ssc = f"{{{SSD_NS}}}", f"{{{SSC_NS}}}"
    root = etree.Element(ssd + "SystemStructureDescription",
                         nsmap={"ssd": SSD_NS, "ssc": SSC_NS, "osp": OSP_NS},
                         version="1.0", name=scenario.name, generationTool="mscosim")
    el_system = etree.SubElement(root, ssd + "System", name=system_name,
                                 description=scenario.description or scenario.name)
    units: set[str] = set()

    def connector(parent, name: str, kind: str, unit: str) -> None:
        c = etree.SubElement(parent, ssd + "Connector", name=name, kind=kind)
        etree.SubElement(c, ssc + "Real", unit=unit)
        units.add(unit)

    mds = {role: read_model_description(str(system.fmus[role]), validate=False)
           for role in system.roles}
    var_units = {role: {v.name: (v.unit or "1") for v in md.modelVariables}
                 for role, md in mds.items()}
    # The top-level interface: the open inputs (if any).
    if system.inputs:
        connectors = etree.SubElement(el_system, ssd + "Connectors")
        for name, unit in system.inputs:
            connector(connectors, name, "input", unit)

    elements = etree.SubElement(el_system, ssd + "Elements")
    for role in system.roles:
        comp = etree.SubElement(elements, ssd + "Component", name=role,
                                source=f"resources/{system.file_name(role)}",
                                type="application/x-fmu-sharedlibrary")
        cons = etree.SubElement(comp, ssd + "Connectors")
        for name in system.connected_inputs(role):
            connector(cons, name, "input", var_units[role][name])
        for v in mds[role].modelVariables:
            if v.causality == "output":
                connector(cons, v.name, "output", var_units[role][v.name])
        bindings = etree.SubElement(comp, ssd + "ParameterBindings")
        etree.SubElement(bindings, ssd + "ParameterBinding", source=parameters_ssv(role))

    cons = etree.SubElement(el_system, ssd + "Connections")
    for link in system.links:
        if link.dst_role is None:  # a system output: read from the component instead
            continue
        attrs = {"startConnector": link.src, "endConnector": link.dst}
        if link.src_role:
            attrs["startElement"] = link.src_role
        if link.dst_role:
            attrs["endElement"] = link.dst_role
        etree.SubElement(cons, ssd + "Connection", attrs)

    _unit_elements(root, units, SSD_NS)
    experiment = etree.SubElement(root, ssd + "DefaultExperiment", startTime="0.0",
                                  stopTime=repr(float(scenario.duration)))
    note = etree.SubElement(etree.SubElement(experiment, ssd + "Annotations"),
                            ssc + "Annotation", type="com.opensimulationplatform")
    # libcosim reads the annotation as a property tree: no attribute on osp:Algorithm, so its
    # namespace is declared on the root.
    algorithm = etree.SubElement(note, f"{{{OSP_NS}}}Algorithm")
    etree.SubElement(algorithm, f"{{{OSP_NS}}}FixedStepAlgorithm",
                     baseStepSize=repr(float(scenario.step)))
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def steer_csv(scenario: Scenario) -> bytes:
    """The steering angle on the scenario's step grid, as CSV (time s, steer rad)."""
    t = np.arange(int(round(scenario.duration / scenario.step)) + 1) * scenario.step
    steer = scenario.steering.signal(scenario.base_dir)(t)
    buf = io.StringIO()
    pd.DataFrame({"time": t, "steer": steer}).to_csv(buf, index=False, float_format="%.9g")
    return buf.getvalue().encode()


def export_ssp(scenario: Scenario, out: Path, fmu_dir: Path | None = None,
               build: bool = True, open_inputs: bool = False) -> Path:
    """Write the SSP archive of ``scenario`` to ``out`` and check it with FMPy's reader."""
    from orchestrator.build import fmu_build

    system = build_system(scenario, fmu_dir, build, open_inputs)
    scenario = system.scenario
    rows = parameter_rows(system)
    entries = {"SystemStructure.ssd": ssd_xml(system)}
    for role in system.roles:
        prefix = f"{role}."
        entries[parameters_ssv(role)] = ssv_xml(
            [(name[len(prefix):], value, unit) for name, value, unit in rows
             if name.startswith(prefix)], f"{scenario.name} {role}")
    if open_inputs:
        entries[STEER_CSV] = steer_csv(scenario)
    for role in system.roles:
        entries[f"resources/{system.file_name(role)}"] = system.payload[role]
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    return fmu_build.write_archive_atomically(out, entries, validate_ssp)


def validate_ssp(path: Path) -> None:
    """Read the archive back with FMPy: schema validation of the .ssd and the .ssv, plus the
    connection resolution FMPy's master does before it starts (raises on a problem)."""
    from fmpy.ssp.simulation import add_path
    from fmpy.ssp.ssd import find_components, get_connections, read_ssd

    ssd = read_ssd(str(path), validate=True)  # also reads and validates the bound .ssv
    add_path(ssd.system)
    get_connections(ssd.system)
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
    missing = [c.source for c in find_components(ssd.system) if c.source not in names]
    if missing:
        raise UserError(f"{path}: components refer to missing files {', '.join(missing)}")


def read_parameter_set(path: Path):
    """The components' parameter sets bound in the archive, as one FMPy ParameterSet with
    ``<component>.<name>`` names (simulate_ssp applies only the set it is given)."""
    from fmpy.ssp.ssd import find_components, read_ssd

    merged = None
    for comp in find_components(read_ssd(str(path), validate=False).system):
        # read_ssd has read each binding's .ssv already.
        for part in (s for b in comp.parameterBindings for s in b.parameterValues):
            for p in part.parameters:
                p.name = f"{comp.name}.{p.name}"
            if merged is None:
                merged = part
            else:
                merged.parameters += part.parameters
    return merged


def steer_input(scenario: Scenario, lead: float = 0.0) -> Callable[[float], float]:
    """steer(t + lead) in rad, as simulate_ssp's ``input`` wants it (a function of time)."""
    from orchestrator.cosim.master import prepare_steering

    scenario = prepare_steering(scenario)
    signal = scenario.steering.signal(scenario.base_dir)
    return lambda t: float(signal(np.asarray(t + lead, dtype=float)))


def simulate(path: Path, scenario: Scenario, step: float, stop_time: float | None = None,
             lead: float = 0.0) -> pd.DataFrame:
    """Run the archive with ``fmpy.ssp.simulation.simulate_ssp`` and the bound parameter set.

    Returns a DataFrame on the true time grid: FMPy's row ``t`` (outputs after
    ``doStep(t, h)``) becomes time ``t + h``; FMPy's loop may add one step past the stop time
    through rounding, which is dropped. A self-contained archive runs without input; an
    open-input one gets the scenario's steering, shifted by ``lead`` (see the module doc).
    """
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd

    stop = float(scenario.duration if stop_time is None else stop_time)
    n = int(round(stop / step))
    inputs = {c.name for c in read_ssd(str(path), validate=False).system.connectors
              if c.kind == "input"}
    feed = {"steer": steer_input(scenario, lead)} if "steer" in inputs else {}
    result = simulate_ssp(str(path), start_time=0.0, stop_time=(n - 0.5) * step,
                          step_size=step, parameter_set=read_parameter_set(path), input=feed)
    df = pd.DataFrame({name: result[name] for name in result.dtype.names})
    df["time"] = (np.arange(len(df)) + 1) * step
    # The recorded outputs under their own names, as the orchestrator's results have them.
    for role, name in (*SYSTEM_OUTPUTS, ("vehicle", "speed"), ("driver", "tracking_error")):
        if f"{role}.{name}" in df and name not in df:
            df[name] = df[f"{role}.{name}"]
    return df


# -- command line ---------------------------------------------------------------------------

def _cmd_export_ssp(args: argparse.Namespace) -> int:
    from fmpy.ssp.ssd import find_components, read_ssd

    from orchestrator.exports.output_paths import check_output_file
    from orchestrator.inputs.scenario import load

    scenario = load(args.scenario)
    if args.duration:
        scenario = scenario.replace(duration=args.duration)
    check_output_file(args.out, "-o")
    out = export_ssp(scenario, args.out, args.fmus,
                     open_inputs=args.open_inputs)
    names = [c.name for c in find_components(read_ssd(str(out), validate=False).system)]
    how = (f"open input steer (rad), the steering in {STEER_CSV}" if args.open_inputs
           else "self-contained: no input")
    print(f"wrote {out} (SSP 1.0: {', '.join(names)}; {how}; each component's parameters "
          f"in {parameters_ssv('<component>')}); read back with FMPy: valid")
    print("run it with orchestrator.exports.ssp.simulate, fmpy.ssp.simulation.simulate_ssp or "
          "libcosim (docs/ssp.md)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export-ssp", help="write a scenario as an SSP 1.0 archive (.ssp)")
    p.add_argument("scenario", type=A.SCENARIO, help="scenario file, e.g. "
                   "scenarios/case2-2.toml")
    p.add_argument("-o", "--out", required=True, type=A.out_file("-o", ".ssp"),
                   help="archive to write, e.g. system.ssp")
    A.add_duration(p, "override the ride length")
    A.add_fmus(p)
    p.add_argument("--open-inputs", action="store_true",
                   help="leave steer as an input of the system for the host to drive, "
                        "instead of the command source inside the archive")
    p.set_defaults(func=_cmd_export_ssp)


__all__ = ["SYSTEM_OUTPUTS", "export_ssp", "validate_ssp", "simulate", "read_parameter_set",
           "steer_input", "register"]
