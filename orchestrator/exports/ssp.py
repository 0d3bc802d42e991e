"""Export a scenario as an SSP 1.0 archive (System Structure and Parameterization).

``mscosim export-ssp SCENARIO.toml -o system.ssp`` writes::

    SystemStructure.ssd        the three components, their one-way wiring, a DefaultExperiment
    resources/Vehicle.fmu      the FMUs as built by ``mscosim build``
    resources/Passenger12DOF.fmu   (or the scenario's passenger FMU)
    resources/SVC.fmu
    resources/parameters.ssv   every FMU parameter with its unit, the scenario's values on top
    resources/steer.csv        the scenario's steering angle (time s, steer rad) on its step grid

The steering. SSP 1.0 has no signal sources, so the system keeps ``steer`` as a top-level input
connector wired to ``vehicle.steer``. FMPy's ``simulate_ssp(..., input={"steer": f})`` feeds
such a connector from a Python function of time; another SSP tool reads it from
``resources/steer.csv`` or connects its own source. A source FMU would have tied the archive to
one steering and added a fourth pythonfmu FMU for a function FMPy already offers.

Only the connected inputs of each FMU appear as connectors: FMPy's reader pairs every input
connector with a connection and fails on one left open. The vehicle's seat-reaction inputs
(``ext_force_y``, ``ext_force_z``, ``ext_moment_x``) therefore stay undeclared and keep their start
value 0 (the one-way, "active bond" coupling of :mod:`orchestrator.cosim.connections`).

FMPy's master (``fmpy.ssp.simulation.simulate_ssp``) is a plain Jacobi loop: every component
steps with the inputs of the previous communication point, then the connections are applied.
Two consequences, handled by :func:`simulate`:

* a result row labelled ``t`` holds the outputs at ``t + h`` (read after ``doStep(t, h)``), and
  there is no row for ``t = 0``;
* the top-level input is sampled at ``t`` and reaches the vehicle one step later, so the
  vehicle sees ``steer(t - h)`` where the orchestrator's masters give it ``steer(t + h)``
  (two steps). ``lead=2*h`` compensates that; every connector starts at 0 before the first
  step (the SVC's ``f_z`` sees 0 instead of 9.81 m/s² for one step).
"""

from __future__ import annotations

import argparse
import io
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator.cosim import connections as conn
from orchestrator.cosim.connections import ROLES
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import Scenario

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

#: Resource paths inside the archive.
PARAMETERS_SSV = "resources/parameters.ssv"
STEER_CSV = "resources/steer.csv"

#: Outputs exposed as connectors of the top-level system (all FMU outputs are connectors of
#: their components as well).
SYSTEM_OUTPUTS: tuple[tuple[str, str], ...] = (
    ("vehicle", "lat_acc"), ("vehicle", "roll"), ("vehicle", "yaw_rate"),
    ("passenger", "head_roll"), ("passenger", "head_roll_rel"),
    ("svc", "msi"), ("svc", "conflict"),
)


def parameter_table(scenario: Scenario, fmus: dict[str, Path]) -> list[tuple[str, float, str]]:
    """(hierarchical name, value, unit) of every FMU parameter: the scenario's value where it
    gives one, else the FMU's start value. A scenario value the FMU has no parameter for is an
    error (it would be silently ignored by an SSP tool)."""
    from fmpy import read_model_description

    from orchestrator.cosim.master import role_parameters

    rows: list[tuple[str, float, str]] = []
    for role, values in role_parameters(scenario).items():
        md = read_model_description(str(fmus[role]), validate=False)
        params = {v.name: v for v in md.modelVariables if v.causality == "parameter"}
        unknown = sorted(set(values) - set(params))
        if unknown:
            raise UserError(f"{fmus[role].name} has no parameter {', '.join(unknown)} "
                            f"(given by the scenario for the {role})")
        for name, var in params.items():
            value = float(values[name]) if name in values else float(var.start)
            rows.append((f"{role}.{name}", value, var.unit or "1"))
    return rows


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


def ssd_xml(scenario: Scenario, fmus: dict[str, Path], system_name: str = "MotionSickness"
            ) -> bytes:
    """The SystemStructure.ssd of a scenario (components under resources/)."""
    from fmpy import read_model_description
    from lxml import etree

    ssd, ssc = f"{{{SSD_NS}}}", f"{{{SSC_NS}}}"
    root = etree.Element(ssd + "SystemStructureDescription",
                         nsmap={"ssd": SSD_NS, "ssc": SSC_NS}, version="1.0",
                         name=scenario.name, generationTool="mscosim")
    system = etree.SubElement(root, ssd + "System", name=system_name,
                              description=scenario.description or scenario.name)
    units: set[str] = set()

    def connector(parent, name: str, kind: str, unit: str) -> None:
        c = etree.SubElement(parent, ssd + "Connector", name=name, kind=kind)
        etree.SubElement(c, ssc + "Real", unit=unit)
        units.add(unit)

    mds = {role: read_model_description(str(fmus[role]), validate=False) for role in ROLES}
    var_units = {role: {v.name: (v.unit or "1") for v in md.modelVariables}
                 for role, md in mds.items()}
    inputs = {
        "vehicle": ["steer"],
        "passenger": [d for _, d in conn.VEHICLE_TO_PASSENGER],
        "svc": [d for _, d in conn.PASSENGER_TO_SVC],
    }
    # The top-level interface: the steering input and a few outputs.
    connectors = etree.SubElement(system, ssd + "Connectors")
    connector(connectors, "steer", "input", "rad")
    for role, name in SYSTEM_OUTPUTS:
        connector(connectors, name, "output", var_units[role][name])
    # ParameterBindings precede Elements in the schema (TElement before TSystem's sequence).
    bindings = etree.SubElement(system, ssd + "ParameterBindings")
    etree.SubElement(bindings, ssd + "ParameterBinding", source=PARAMETERS_SSV)

    elements = etree.SubElement(system, ssd + "Elements")
    for role in ROLES:
        comp = etree.SubElement(elements, ssd + "Component", name=role,
                                source=f"resources/{fmus[role].name}",
                                type="application/x-fmu-sharedlibrary")
        cons = etree.SubElement(comp, ssd + "Connectors")
        for name in inputs[role]:
            connector(cons, name, "input", var_units[role][name])
        for v in mds[role].modelVariables:
            if v.causality == "output":
                connector(cons, v.name, "output", var_units[role][v.name])

    links = [(None, "steer", "vehicle", "steer")]
    links += [("vehicle", s, "passenger", d) for s, d in conn.VEHICLE_TO_PASSENGER]
    links += [("passenger", s, "svc", d) for s, d in conn.PASSENGER_TO_SVC]
    links += [(role, name, None, name) for role, name in SYSTEM_OUTPUTS]
    cons = etree.SubElement(system, ssd + "Connections")
    for start_el, start_c, end_el, end_c in links:
        attrs = {"startConnector": start_c, "endConnector": end_c}
        if start_el:
            attrs["startElement"] = start_el
        if end_el:
            attrs["endElement"] = end_el
        etree.SubElement(cons, ssd + "Connection", attrs)

    _unit_elements(root, units, SSD_NS)
    etree.SubElement(root, ssd + "DefaultExperiment", startTime="0.0",
                     stopTime=repr(float(scenario.duration)))
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def steer_csv(scenario: Scenario) -> bytes:
    """The steering angle on the scenario's step grid, as CSV (time s, steer rad)."""
    t = np.arange(int(round(scenario.duration / scenario.step)) + 1) * scenario.step
    steer = scenario.steering.signal(scenario.base_dir)(t)
    buf = io.StringIO()
    pd.DataFrame({"time": t, "steer": steer}).to_csv(buf, index=False, float_format="%.9g")
    return buf.getvalue().encode()


def export_inputs(scenario: Scenario, fmu_dir: Path | None, build: bool
                  ) -> tuple[Scenario, dict[str, Path]]:
    """What an export of the one-way system needs: the scenario with its steering resolved
    and the FMU of each role (built first when ``build``)."""
    from orchestrator.build import fmu_build
    from orchestrator.cosim.master import prepare_steering, role_fmus

    if scenario.route is not None:  # the driver is not part of the exported system yet
        raise UserError(f"{scenario.name}: a scenario with a [route] cannot be exported yet "
                        "(the driver FMU is not in the system); run it with `mscosim run`")
    if scenario.coupling != "one-way":
        raise UserError(f"{scenario.source or scenario.name}: coupling = {scenario.coupling!r}; "
                        "only the one-way wiring is exported (vehicle -> passenger -> SVC); "
                        "set coupling = \"one-way\"")
    scenario = prepare_steering(scenario)
    fmu_dir = Path(fmu_dir) if fmu_dir is not None else fmu_build.default_fmu_dir()
    if build:
        fmu_build.ensure_fmus(fmu_dir)
    fmus = role_fmus(scenario, fmu_dir)
    # Both formats file each FMU under its name (the container under its stem).
    stems = [p.stem for p in fmus.values()]
    if len(set(stems)) != len(stems):
        raise UserError(f"two roles use FMUs of the same name ({', '.join(stems)}); rename one")
    return scenario, fmus


def export_ssp(scenario: Scenario, out: Path, fmu_dir: Path | None = None,
               build: bool = True) -> Path:
    """Write the SSP archive of ``scenario`` to ``out`` and check it with FMPy's reader."""
    from orchestrator.build import fmu_build

    scenario, fmus = export_inputs(scenario, fmu_dir, build)
    entries = {
        "SystemStructure.ssd": ssd_xml(scenario, fmus),
        PARAMETERS_SSV: ssv_xml(parameter_table(scenario, fmus), f"{scenario.name} parameters"),
        STEER_CSV: steer_csv(scenario),
    }
    for path in fmus.values():
        entries[f"resources/{path.name}"] = path.read_bytes()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")
    fmu_build.write_archive(part, entries)
    try:
        validate_ssp(part)
    except Exception:
        part.unlink(missing_ok=True)
        raise
    part.replace(out)
    return out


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
    """The parameter set bound in the archive, as an FMPy ParameterSet for simulate_ssp."""
    from fmpy.ssp.ssd import read_ssv

    return read_ssv(str(path), resource=PARAMETERS_SSV)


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
    through rounding, which is dropped. ``lead`` shifts the steering (see the module doc).
    """
    from fmpy.ssp.simulation import simulate_ssp

    stop = float(scenario.duration if stop_time is None else stop_time)
    n = int(round(stop / step))
    result = simulate_ssp(str(path), start_time=0.0, stop_time=(n - 0.5) * step,
                          step_size=step, parameter_set=read_parameter_set(path),
                          input={"steer": steer_input(scenario, lead)})
    df = pd.DataFrame({name: result[name] for name in result.dtype.names})
    df["time"] = (np.arange(len(df)) + 1) * step
    return df


# -- command line ---------------------------------------------------------------------------

def _cmd_export_ssp(args: argparse.Namespace) -> int:
    from orchestrator.inputs.scenario import load

    scenario = load(args.scenario)
    if args.duration:
        scenario = scenario.replace(duration=args.duration)
    out = export_ssp(scenario, Path(args.out), Path(args.fmus) if args.fmus else None)
    print(f"wrote {out} (SSP 1.0: {', '.join(ROLES)}; parameters in {PARAMETERS_SSV}, "
          f"steering in {STEER_CSV}); read back with FMPy: valid")
    print("run it with orchestrator.exports.ssp.simulate or fmpy.ssp.simulation.simulate_ssp "
          "(docs/ssp.md)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export-ssp", help="write a scenario as an SSP 1.0 archive (.ssp)")
    p.add_argument("scenario", help="scenario file, e.g. scenarios/case2-2.toml")
    p.add_argument("-o", "--out", required=True, help="archive to write, e.g. system.ssp")
    p.add_argument("--duration", type=float, help="override the ride length (s)")
    p.add_argument("--fmus", help="folder of the FMUs (default: fmus/, built when stale)")
    p.set_defaults(func=_cmd_export_ssp)


__all__ = ["export_ssp", "validate_ssp", "simulate", "read_parameter_set", "steer_input",
           "register"]
