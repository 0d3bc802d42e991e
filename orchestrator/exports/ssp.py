"""Export a scenario as an SSP 1.0 archive (System Structure and Parameterization).

``mscosim export-ssp SCENARIO.toml -o system.ssp`` writes the scenario's System
(:mod:`orchestrator.exports.shipping`)::

    SystemStructure.ssd        the components in stepping order, their connections, a
                               DefaultExperiment with the communication step (libcosim's
                               annotation) and how mscosim runs it (method, initialisation
                               order, recorded columns: an annotation other tools ignore)
    resources/ScenarioCommands.fmu   the command source (scenario_commands_fmu/), or
    resources/Driver.fmu             the route driver for a scenario with a [route]
    resources/<Controller>.fmu, resources/ActuatorLimits.fmu   a scenario's [controller]
    resources/Vehicle.fmu      (RecordedVehicle.fmu for a motion replay)
    resources/Passenger12DOF.fmu   (or the scenario's passenger FMU)
    resources/SVC.fmu
    resources/<component>.ssv  every Real parameter of that component with its unit, the
                               scenario's values on top, bound on the component

The system is self-contained: the command table, the driver's road or the recorded motion
ships inside its FMU, so FMPy's ``simulate_ssp`` and libcosim run the archive with nothing
but its parameter sets, and :func:`read_system` reads it back into the System that
``mscosim run system.ssp`` runs (any SSP 1.0 archive of FMI 2.0 co-simulation FMUs).
``open_inputs=True`` (``--open-inputs``) writes the earlier archive instead: ``steer`` a
top-level input connector wired to ``vehicle.steer``, for the host to drive
(``simulate_ssp(..., input={"steer": f})``), and ``resources/steer.csv`` with the scenario's
steering (time s, steer rad).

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
* every link adds one step of delay (the System is built for it: the command source leads
  by one step) and every connector starts at 0 before the first step (the SVC holds its
  state until its first non-zero input, the command source and the driver take the car's
  initial speed as a parameter). With open inputs, the top-level input is sampled at ``t``
  and reaches the vehicle one step later, so the vehicle sees ``steer(t - h)`` where the
  orchestrator's masters give it ``steer(t + h)`` (two steps): ``lead=2*h`` compensates that.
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
from orchestrator.cosim.system import JACOBI, Component, Connection, System
from orchestrator.errors import UserError
from orchestrator.exports.shipping import export_system, parameter_rows, payload
from orchestrator.inputs.scenario import Scenario

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

#: Resource paths inside the archive.
STEER_CSV = "resources/steer.csv"
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
"""The namespace of libcosim's (Open Simulation Platform's) annotations."""
MSCOSIM_NS = "https://mscosim.org/SSP/Run"
"""The namespace of the annotation that tells mscosim how it runs the system."""
MSCOSIM_ANNOTATION = "org.mscosim.run"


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


def ssd_xml(system: System, bound: set[str], system_name: str = "MotionSickness") -> bytes:
    """The SystemStructure.ssd of a System (its FMUs under resources/); the components
    ``bound`` have a parameter set."""
    from lxml import etree

    from orchestrator.cosim.fmu_instance import load_model_description

    ssd, ssc = f"{{{SSD_NS}}}", f"{{{SSC_NS}}}"
    root = etree.Element(ssd + "SystemStructureDescription",
                         nsmap={"ssd": SSD_NS, "ssc": SSC_NS, "osp": OSP_NS, "ms": MSCOSIM_NS},
                         version="1.0", name=system.name, generationTool="mscosim")
    el_system = etree.SubElement(root, ssd + "System", name=system_name,
                                 description=system.description or system.name)
    units: set[str] = set()

    def connector(parent, name: str, kind: str, unit: str) -> None:
        c = etree.SubElement(parent, ssd + "Connector", name=name, kind=kind)
        etree.SubElement(c, ssc + "Real", unit=unit)
        units.add(unit)

    if system.inputs:  # the open inputs, driven by the host
        connectors = etree.SubElement(el_system, ssd + "Connectors")
        for name, unit in system.inputs:
            connector(connectors, name, "input", unit)
    elements = etree.SubElement(el_system, ssd + "Elements")
    for comp in system.components:
        variables = load_model_description(comp.fmu).modelVariables
        unit_of = {v.name: v.unit or "1" for v in variables}
        el = etree.SubElement(elements, ssd + "Component", name=comp.name,
                              source=f"resources/{comp.fmu.name}",
                              type="application/x-fmu-sharedlibrary")
        # Only the connected inputs: FMPy's reader pairs every input connector with a
        # connection and fails on one left open.
        cons = etree.SubElement(el, ssd + "Connectors")
        for lk in system.into(comp.name):
            connector(cons, lk.dst_var, "input", unit_of[lk.dst_var])
        for v in variables:
            if v.causality == "output":
                connector(cons, v.name, "output", unit_of[v.name])
        if comp.name in bound:
            bindings = etree.SubElement(el, ssd + "ParameterBindings")
            etree.SubElement(bindings, ssd + "ParameterBinding",
                             source=parameters_ssv(comp.name))
    cons = etree.SubElement(el_system, ssd + "Connections")
    for lk in system.connections:
        attrs = {"startConnector": lk.src_var, "endElement": lk.dst,
                 "endConnector": lk.dst_var}
        if lk.src is not None:
            attrs["startElement"] = lk.src
        etree.SubElement(cons, ssd + "Connection", attrs)
    _unit_elements(root, units, SSD_NS)
    experiment = etree.SubElement(root, ssd + "DefaultExperiment", startTime="0.0",
                                  stopTime=repr(float(system.stop_time)))
    notes = etree.SubElement(experiment, ssd + "Annotations")
    note = etree.SubElement(notes, ssc + "Annotation", type="com.opensimulationplatform")
    # libcosim reads the annotation as a property tree: no attribute on osp:Algorithm, so its
    # namespace is declared on the root.
    algorithm = etree.SubElement(note, f"{{{OSP_NS}}}Algorithm")
    etree.SubElement(algorithm, f"{{{OSP_NS}}}FixedStepAlgorithm",
                     baseStepSize=repr(float(system.step)))
    _run_annotation(etree.SubElement(notes, ssc + "Annotation", type=MSCOSIM_ANNOTATION),
                    system)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def _run_annotation(parent, system: System) -> None:
    """How mscosim runs the system: what the SSD itself cannot say."""
    from lxml import etree

    ms = f"{{{MSCOSIM_NS}}}"
    run = etree.SubElement(parent, ms + "Run", method=system.method,
                           initialization=" ".join(system.init_order()),
                           outputInterval=repr(float(system.output_interval or system.step)))
    for column, comp, var in system.outputs:  # the annotation holds one element
        etree.SubElement(run, ms + "Record", column=column, component=comp, variable=var)


def steer_csv(scenario: Scenario) -> bytes:
    """The steering angle on the scenario's step grid, as CSV (time s, steer rad)."""
    from orchestrator.cosim.scenario_system import prepare_steering

    scenario = prepare_steering(scenario)
    t = np.arange(int(round(scenario.duration / scenario.step)) + 1) * scenario.step
    steer = scenario.steering.signal(scenario.base_dir)(t)
    buf = io.StringIO()
    pd.DataFrame({"time": t, "steer": steer}).to_csv(buf, index=False, float_format="%.9g")
    return buf.getvalue().encode()


def write_ssp(system: System, out: Path, extra: dict[str, bytes] | None = None) -> Path:
    """Write ``system`` as an SSP archive to ``out`` and check it with FMPy's reader."""
    from orchestrator.build import fmu_build

    rows = parameter_rows(system)
    bound = {c for c, _, _, _ in rows}  # a component without parameters has no set
    entries = {"SystemStructure.ssd": ssd_xml(system, bound), **(extra or {})}
    for comp in system.components:
        if comp.name in bound:
            entries[parameters_ssv(comp.name)] = ssv_xml(
                [(name, value, unit) for c, name, value, unit in rows if c == comp.name],
                f"{system.name} {comp.name}")
        entries[f"resources/{comp.fmu.name}"] = payload(comp)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    return fmu_build.write_archive_atomically(out, entries, validate_ssp)


def export_ssp(scenario: Scenario, out: Path, fmu_dir: Path | None = None,
               build: bool = True, open_inputs: bool = False) -> Path:
    """Write the SSP archive of ``scenario`` to ``out`` (module docstring)."""
    system = export_system(scenario, fmu_dir, build, open_inputs)
    extra = {STEER_CSV: steer_csv(scenario)} if open_inputs else {}
    return write_ssp(system, out, extra)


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


def _parameters(path: Path) -> dict[str, dict[str, float]]:
    """Each component's Real parameters from the archive's bound parameter sets."""
    from fmpy.ssp.ssd import find_components, read_ssd

    out: dict[str, dict[str, float]] = {}
    for comp in find_components(read_ssd(str(path), validate=False).system):
        values = out.setdefault(comp.name, {})
        for part in (s for b in comp.parameterBindings for s in b.parameterValues):
            for p in part.parameters:
                if p.type == "Real":
                    values[p.name] = float(p.value)
    return out


def _ssd_root(path: Path):
    from lxml import etree

    try:
        with zipfile.ZipFile(path) as zf:
            return etree.fromstring(zf.read("SystemStructure.ssd"))
    except (OSError, zipfile.BadZipFile, KeyError) as exc:
        raise UserError(f"{path} is not an SSP archive with a SystemStructure.ssd ({exc}); "
                        "give a .ssp file such as `mscosim export-ssp` writes") from None
    except etree.XMLSyntaxError as exc:
        raise UserError(f"{path}: SystemStructure.ssd is not valid XML ({exc})") from None


def _step_of(root, path: Path, step: float | None) -> float:
    found = root.find(f".//{{{OSP_NS}}}FixedStepAlgorithm")
    if step is not None:
        return float(step)
    if found is not None and found.get("baseStepSize"):
        return float(found.get("baseStepSize"))
    raise UserError(f"{path} states no communication step (libcosim's FixedStepAlgorithm "
                    "annotation); give one with --step")


def _interval(run, h: float) -> float:
    """The annotation's output interval where it is a multiple of the step ``h``, else h."""
    every = float(run.get("outputInterval")) / h if run is not None else 1.0
    return round(every) * h if round(every) >= 1 and abs(every - round(every)) < 1e-9 else h


def _links(system) -> tuple[Connection, ...]:
    """The connections of an SSD's System element (those to a component)."""
    ssd = f"{{{SSD_NS}}}"
    return tuple(Connection(c.get("startElement"), c.get("startConnector"),
                            c.get("endElement"), c.get("endConnector"))
                 for c in system.iterfind(f"{ssd}Connections/{ssd}Connection")
                 if c.get("endElement"))


def _records(root) -> tuple[tuple[str, str, str], ...]:
    """(column, component, variable) recorded, from mscosim's annotation (empty without)."""
    return tuple((r.get("column"), r.get("component"), r.get("variable"))
                 for r in root.iterfind(f".//{{{MSCOSIM_NS}}}Record"))


def read_system(path: Path, into: Path, step: float | None = None) -> System:
    """The System of an SSP 1.0 archive of FMI 2.0 co-simulation FMUs, its FMUs extracted
    under ``into`` (which must outlive the run). mscosim's own archives say how they are run
    (method, initialisation order, recorded columns); another tool's run Jacobi in the
    order of their elements, every output recorded as ``component.output``."""
    path = Path(path)
    root = _ssd_root(path)
    ssd = f"{{{SSD_NS}}}"
    system = root.find(ssd + "System")
    if system is None or system.find(f"{ssd}Elements/{ssd}System") is not None:
        raise UserError(f"{path}: mscosim runs a flat system of components (no nested "
                        "systems)")
    with zipfile.ZipFile(path) as zf:
        zf.extractall(into)
    params = _parameters(path)
    comps = []
    for el in system.iterfind(f"{ssd}Elements/{ssd}Component"):
        fmu = Path(into) / el.get("source", "")
        if not fmu.is_file():
            raise UserError(f"{path}: component {el.get('name')} refers to "
                            f"{el.get('source')}, which the archive does not hold")
        comps.append(Component(el.get("name"), fmu, "", params.get(el.get("name"), {})))
    links = _links(system)
    inputs = tuple((c.get("name"), "") for c in system.iterfind(f"{ssd}Connectors/"
                                                                 f"{ssd}Connector")
                   if c.get("kind") == "input")
    experiment = root.find(ssd + "DefaultExperiment")
    stop = float(experiment.get("stopTime")) if experiment is not None else None
    if stop is None:
        raise UserError(f"{path} has no DefaultExperiment stopTime; mscosim needs the end")
    ms = f"{{{MSCOSIM_NS}}}"
    run = root.find(f".//{ms}Run")
    h = _step_of(root, path, step)
    return System(
        name=root.get("name") or path.stem, components=tuple(comps), connections=links,
        step=h, stop_time=stop, method=run.get("method") if run is not None else JACOBI,
        initialization=tuple(run.get("initialization").split()) if run is not None else (),
        outputs=_records(root), output_interval=_interval(run, h),
        inputs=inputs, description=system.get("description", "")).validate()


def steer_input(scenario: Scenario, lead: float = 0.0) -> Callable[[float], float]:
    """steer(t + lead) in rad, as simulate_ssp's ``input`` wants it (a function of time)."""
    from orchestrator.cosim.scenario_system import prepare_steering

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
    # The recorded columns under the names the orchestrator's results give them (the SSD
    # says which: no need to extract the FMUs again).
    root = _ssd_root(path)
    return alias_columns(df, _records(root), _links(root.find(f"{{{SSD_NS}}}System")))


def alias_columns(df: pd.DataFrame, records: tuple[tuple[str, str, str], ...],
                  links: tuple[Connection, ...]) -> pd.DataFrame:
    """Add the recorded columns (column, component, variable) to a frame of
    ``component.output`` columns (a recorded input is its source's output)."""
    source = {(lk.dst, lk.dst_var): (lk.src, lk.src_var) for lk in links}
    for column, comp, var in records:
        comp, var = source.get((comp, var), (comp, var))
        if f"{comp}.{var}" in df and column not in df:
            df[column] = df[f"{comp}.{var}"]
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
    print(f"run it with `mscosim run {out}`, fmpy.ssp.simulation.simulate_ssp or libcosim "
          "(docs/ssp.md)")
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


__all__ = ["export_ssp", "write_ssp", "read_system", "validate_ssp", "simulate",
           "read_parameter_set", "steer_input", "register"]
