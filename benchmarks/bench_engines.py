"""CASE2-2 through four engines stepping the same FMUs: the project's master (Jacobi and
Gauss-Seidel), fmu-manipulation-toolbox's C container, and the master's floor.

Measured, in one process, each a median over ``--repeat`` rides of ``--duration`` s at the
scenario's communication step (0.05 s):

1. **master, Jacobi**: ``run_scenario(scenario, fmu_dir, build=False, method=JACOBI)``, the
   System that every export ships (orchestrator/exports/shipping.py); ``summary["wall_time_s"]``
   (instantiation, step loop, recording and the ride summary) and the call timed around it;
2. **master, Gauss-Seidel** (the default method), the same two figures;
3. **C container**: fmu-manipulation-toolbox's container engine (``pip install
   fmu-manipulation-toolbox``, its ``container.so``) holding the same four FMUs as shipped
   (``payload``: each with its tables inside), wired by the System's connections, every Real
   parameter set to the System's value (``parameter_rows``: the commands' ``lead`` is one step,
   as a Jacobi engine needs) as a start value, internal step = the scenario's step, the
   "parallel, mono-thread" schedule (set all inputs, step all FMUs, get all outputs: Jacobi)
   and one output, the SVC's ``msi``. It is described in the JSON that ``fmucontainer
   -container engines.json -fmu-directory DIR`` reads, built with the same
   ``fmu_manipulation_toolbox.assembly.Assembly`` the CLI uses, and run by
   ``fmpy.simulate_fmu`` (communication step and output interval 0.05 s, only that output
   recorded); the simulate_fmu call is timed (it extracts the container and instantiates the
   FMUs too). Its MSI at the end is checked against the Jacobi master's (within 1 %);
4. **floor**: the master over do-nothing FMUs with the project's ports
   (benchmarks/floor_fmus.py), with each method, ``summary["wall_time_s"]``.

Printed: each engine's wall time, the ratio master-Jacobi / C container (target <= 0.9) and
master / floor for each method (target <= 1.3 on the 2-hour ride: ``--duration 7200``).
Before the timed rides every engine runs a short ride once, untimed, so that the process's
first imports and JIT cache loads fall on none of them. The nested FMUs are pythonfmu FMUs:
inside this Python process the container loads them without any LD_PRELOAD of libpython.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from orchestrator.build.fmu_build import ensure_fmus
from orchestrator.cosim.master import GAUSS_SEIDEL, JACOBI, run_scenario
from orchestrator.cosim.system import System
from orchestrator.exports.shipping import export_system, parameter_rows, payload
from orchestrator.inputs.scenario import Scenario, load

sys.path.insert(0, str(Path(__file__).resolve().parent))
from floor_fmus import build_floor_fmus  # noqa: E402 - the benchmark folder is no package

#: The container's one output: the SVC's msi, exposed under this name.
MSI = "svc.msi"
#: Simulated time (s) of the untimed warm-up ride of each engine.
WARM_UP = 5.0


def container_description(system: System) -> dict[str, Any]:
    """The fmucontainer JSON of ``system``: its FMUs (named by file) in stepping order, its
    connections as links, every Real parameter's value as a start value, one output; nothing
    wired or exposed implicitly."""
    files = {c.name: c.fmu.name for c in system.components}
    if any(lk.src is None for lk in system.connections):
        raise SystemExit(f"{system.name} has open inputs; the benchmark needs a self-contained "
                         "system")
    return {
        "name": "engines.fmu",
        "step_size": system.step,
        "mt": False, "profiling": False, "sequential": False,
        "auto_link": False, "auto_input": False, "auto_output": False,
        "auto_parameter": False, "auto_local": False,
        "fmu": [files[c.name] for c in system.components],
        "link": [[files[lk.src], lk.src_var, files[lk.dst], lk.dst_var]
                 for lk in system.connections if lk.src is not None],
        "start": [[files[comp], name, repr(float(value))]
                  for comp, name, value, _ in parameter_rows(system)],
        "output": [[files["svc"], "msi", MSI]],
    }


def _variables(system: System, folder: Path) -> dict[str, dict[str, Any]]:
    """Each component's model variables by name, read from its FMU in ``folder``."""
    from fmpy import read_model_description

    return {c.name: {v.name: v for v in read_model_description(
        str(folder / c.fmu.name), validate=False).modelVariables} for c in system.components}


def changed_parameters(system: System, folder: Path) -> list[tuple[str, str, float, str]]:
    """(component, name, system's value, FMU's start value) where they differ."""
    var = _variables(system, folder)
    return [(comp, name, value, var[comp][name].start)
            for comp, name, value, _ in parameter_rows(system)
            if float(var[comp][name].start) != value]


def open_inputs(system: System, folder: Path) -> list[str]:
    """``component.input`` of the inputs no connection feeds: they keep their start values in
    every engine (the toolbox logs each as an error; the master says nothing)."""
    fed = {(lk.dst, lk.dst_var) for lk in system.connections}
    return [f"{comp}.{name}" for comp, variables in _variables(system, folder).items()
            for name, v in variables.items() if v.causality == "input" and (comp, name) not in fed]


def build_container(system: System, folder: Path) -> tuple[Path, float]:
    """The C container of ``system`` written in ``folder`` (with the FMUs as shipped and its
    JSON description); returns its path and the build's wall time (s)."""
    from fmu_manipulation_toolbox.assembly import Assembly

    folder.mkdir(parents=True, exist_ok=True)
    for comp in system.components:
        (folder / comp.fmu.name).write_bytes(payload(comp))
    description = container_description(system)
    (folder / "engines.json").write_text(json.dumps(description, indent=1))
    # The toolbox warns once for each FMU output left unconnected (the ones the master records)
    # and logs an error for each input no connection feeds: main() prints those in one line.
    logging.getLogger("fmu_manipulation_toolbox").setLevel(logging.CRITICAL)
    t0 = time.perf_counter()
    Assembly("engines.json", fmu_directory=folder).make_fmu()
    return folder / description["name"], time.perf_counter() - t0


def run_container(fmu: Path, stop_time: float, step: float) -> tuple[float, float]:
    """Wall time (s) of ``fmpy.simulate_fmu`` over the container, and its MSI at the end."""
    from fmpy import simulate_fmu

    t0 = time.perf_counter()
    res = simulate_fmu(str(fmu), start_time=0.0, stop_time=stop_time, step_size=step,
                       output_interval=step, output=[MSI])
    wall = time.perf_counter() - t0
    if abs(res["time"][-1] - stop_time) > 1e-6 * stop_time:
        raise SystemExit(f"the container stopped at t = {res['time'][-1]} s, not {stop_time}")
    return wall, float(res[MSI][-1])


def run_master(scenario: Scenario, method: str, fmu_dir: Path | None = None,
               fmus: Mapping[str, Path] | None = None) -> tuple[float, dict[str, Any]]:
    """Wall time (s) of the ``run_scenario`` call, and the result's summary."""
    t0 = time.perf_counter()
    result = run_scenario(scenario, fmu_dir, build=False, method=method, fmus=fmus)
    wall = time.perf_counter() - t0
    if not result.complete:
        raise SystemExit(f"{scenario.name} ({method}): {result.message}")
    return wall, result.summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="scenarios/case2-2.toml")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    from mscosim_slave import jit

    # The summary's import of scipy.signal would otherwise fall on whichever ride runs first.
    from orchestrator.analysis import iso2631  # noqa: F401

    fmu_dir = ensure_fmus()
    scenario = load(args.scenario).replace(duration=args.duration)
    warm = scenario.replace(duration=min(WARM_UP, args.duration))
    system = export_system(scenario, fmu_dir, build=False)
    step = system.step
    steps = round(args.duration / step)
    lead = {(c, n): v for c, n, v, _ in parameter_rows(system)}.get(("commands", "lead"))

    names = ("master Jacobi", "master Gauss-Seidel", "C container", "floor Jacobi",
             "floor Gauss-Seidel")
    walls: dict[str, list[float]] = {n: [] for n in names}  # wall_time_s (container: the call)
    calls: dict[str, list[float]] = {n: [] for n in names[:2]}
    msi: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="mscosim_engines_") as tmp:
        container, build_s = build_container(system, Path(tmp) / "container")
        changed = changed_parameters(system, Path(tmp) / "container")
        unfed = open_inputs(system, Path(tmp) / "container")
        floor = build_floor_fmus(Path(tmp) / "floor")
        # Untimed warm-up: first imports, numba's cache loads, FMPy's first extraction.
        run_master(warm, JACOBI, fmu_dir)
        run_master(warm, GAUSS_SEIDEL, fmu_dir)
        run_container(container, warm.duration, step)
        run_master(warm, JACOBI, fmus=floor)
        for _ in range(args.repeat):
            for name, method in (("master Jacobi", JACOBI), ("master Gauss-Seidel", GAUSS_SEIDEL)):
                call, summary = run_master(scenario, method, fmu_dir)
                calls[name].append(call)
                walls[name].append(summary["wall_time_s"])
                msi[name] = summary["msi_final"]
            wall, msi["C container"] = run_container(container, system.stop_time, step)
            walls["C container"].append(wall)
            for name, method in (("floor Jacobi", JACOBI), ("floor Gauss-Seidel", GAUSS_SEIDEL)):
                walls[name].append(run_master(scenario, method, fmus=floor)[1]["wall_time_s"])

    med = {n: statistics.median(w) for n, w in walls.items()}
    med_call = {n: statistics.median(w) for n, w in calls.items()}
    print(f"{scenario.name}, {args.duration:.0f} s at step {step} s ({steps} steps), median of "
          f"{args.repeat}; physics kernels "
          f"{'compiled (numba)' if jit.ENABLED else 'interpreted (no numba)'}; load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  same FMUs: {', '.join(c.fmu.name for c in system.components)}; "
          f"{len(system.connections)} connections; commands.lead = {lead} s "
          f"({'one step' if lead == step else 'NOT one step'})")
    print("  parameters other than the FMUs' start values: " + ", ".join(
        f"{comp}.{name} = {value:.6g} (FMU {start})" for comp, name, value, start in changed))
    print(f"  inputs no connection feeds (start values kept): {', '.join(unfed) or 'none'}")
    print(f"  C container built in {build_s:.2f} s (fmu-manipulation-toolbox "
          f"{_version('fmu_manipulation_toolbox')}, run by FMPy {_version('fmpy')})")
    for name in names:
        extra = (f"  (call {med_call[name]:7.2f} s)" if name in med_call
                 else "  (simulate_fmu call)" if name == "C container" else "")
        print(f"  {name:<20s}{med[name]:8.2f} s  {med[name] / steps * 1e6:7.1f} us/step"
              f"{extra}")
    jac, cont = med["master Jacobi"], med["C container"]
    print(f"  master Jacobi / C container  {jac / cont:6.2f}  (call: "
          f"{med_call['master Jacobi'] / cont:.2f}; target <= 0.9)")
    for method in ("Jacobi", "Gauss-Seidel"):
        ratio = med[f"master {method}"] / med[f"floor {method}"]
        print(f"  master / floor, {method:<12s} {ratio:6.2f}  (target <= 1.3 on the 2-hour "
              "ride, --duration 7200)")
    rel = msi["C container"] / msi["master Jacobi"] - 1.0
    print(f"  MSI at the end: master Jacobi {msi['master Jacobi']:.6f} %, C container "
          f"{msi['C container']:.6f} % ({100 * rel:+.4f} %, "
          f"{'within' if abs(rel) <= 0.01 else 'NOT within'} 1 %); master Gauss-Seidel "
          f"{msi['master Gauss-Seidel']:.6f} %")


def _version(package: str) -> str:
    from importlib.metadata import version

    return version(package)


if __name__ == "__main__":
    main()
