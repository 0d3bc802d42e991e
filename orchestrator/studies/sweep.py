"""``mscosim sweep`` and ``mscosim sweep-report``: a sweep file resolved and checked, its
missing rides run on the Dask engine, rows written as they finish, table, plots, indices."""

from __future__ import annotations

import contextlib
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from orchestrator.errors import UserError
from orchestrator.exports.output_paths import check_output_dir
from orchestrator.studies import sensitivity, sweep_results
from orchestrator.studies.sweep_engine import (
    OK,
    Engine,
    RideOutcome,
    RideTask,
    fmu_files,
    local_versions,
)
from orchestrator.studies.sweep_spec import (
    Ride,
    SweepSpec,
    planned_rides,
    read_sweep,
    resolve,
    ride_key,
)


@dataclass
class SweepRun:
    out: Path
    table: pd.DataFrame
    ran: int
    """Rides computed in this run."""
    skipped: int
    """Rides already done in the folder."""
    wall_time_s: float
    plots: list[Path]
    sensitivity: pd.DataFrame | None = None


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def plan(spec: SweepSpec, fmu_dir: Path) -> tuple[list[Ride], list[RideTask], dict[str, Path]]:
    """The rides, one task per ride (keyed) and the FMU files the tasks use."""
    rides = resolve(spec, fmu_dir)
    real = [r for r in rides if not r.test.get("function")]
    roles, files = fmu_files([r.scenario for r in real], fmu_dir)
    role_of = {id(r): fm for r, fm in zip(real, roles)}
    expect = local_versions()
    tasks = []
    for r in rides:
        fmus = role_of.get(id(r), {})
        key = ride_key(r.scenario, {role: g for role, (g, _) in fmus.items()}, r.test)
        tasks.append(RideTask(key, r.scenario, fmus, r.test, spec.series, spec.timeout_s,
                              expect))
    return rides, tasks, files


def design_record(spec: SweepSpec, rides: list[Ride], tasks: list[RideTask]) -> dict[str, Any]:
    return {"sweep": str(spec.path.resolve()), "scenario": spec.base_source,
            "overrides": dict(spec.overrides), "axes": spec.axis_keys,
            "kind": spec.design.kind, "samples": spec.design.samples, "seed": spec.design.seed,
            "levels": spec.design.levels, "metric": spec.design.metric,
            "rides": [{"index": r.index, "ride": t.key, "values": dict(r.values),
                       "unit": list(r.unit)} for r, t in zip(rides, tasks)]}


#: A design with more rides than this runs only with ``--yes`` (``yes=True``): at ~20 s per
#: 2-hour ride, 2000 rides keep two workers busy for about six hours.
LARGE_SWEEP = 2000


def _check_same_sweep(out: Path, path: Path) -> None:
    """A results folder belongs to the sweep file that made it."""
    if not (out / "design.json").is_file():
        return
    owner = sweep_results.read_design(out)["sweep"]
    if Path(owner) != path.resolve():
        raise UserError(f"--out {out} holds the sweep of {owner}; give another --out for "
                        f"{path} (or remove the folder to start it over)")


def run_sweep(path: str | Path, out: Path | None = None, scheduler: str | None = None,
              workers: int | None = None, fmu_dir: Path | None = None,
              say: Callable[[str], None] = _say, engine: Engine | None = None,
              report: bool = True, yes: bool = False) -> SweepRun:
    """Run what is missing or failed in ``out``, then write sweep.csv, plots and indices
    (on ``engine`` if given, else on a new one that is closed at the end)."""
    from orchestrator.build.fmu_build import ensure_fmus

    wall0 = time.perf_counter()
    spec = read_sweep(path)
    fmu_dir = ensure_fmus(fmu_dir)
    n = planned_rides(spec)
    say(f"{spec.path.name}: {n} rides planned ({spec.design.kind} design)")
    if n > LARGE_SWEEP and not yes:
        raise UserError(f"{spec.path}: the design has {n} rides, more than {LARGE_SWEEP}; add "
                        "--yes to run them all, or make the design smaller")
    out = Path(out) if out else Path("out") / f"sweep_{spec.path.stem}"
    _check_same_sweep(out, spec.path)
    rides, tasks, files = plan(spec, fmu_dir)  # every ride checked before the folder is made
    check_output_dir(out, "--out")
    design = design_record(spec, rides, tasks)
    sweep_results.write_design(out, design)
    done = sweep_results.done_keys(out)
    todo = list({t.key: t for t in tasks if t.key not in done}.values())
    index_of = {t.key: r.index for r, t in zip(rides, tasks)}
    values_of = {t.key: r.values for r, t in zip(rides, tasks)}
    say(f"{spec.path.name}: {len(tasks)} rides ({spec.design.kind}), {len(tasks) - len(todo)} "
        f"already done in {out}, {len(todo)} to run")
    writer = sweep_results.RowWriter(out)
    counts = {"done": 0, "failed": 0, "said": 0.0}

    def on_batch(batch: list[RideOutcome]) -> None:
        metric_problem = _metric_problem(spec, next(
            (set(o.summary) for o in batch if o.status == OK and o.summary), None))
        for o in batch:
            if o.series is not None and o.status == OK:
                sweep_results.write_series(out, o.key, o.series)
        writer.add([sweep_results.outcome_row(index_of[o.key], values_of[o.key], o)
                       for o in batch])
        for o in batch:
            counts["done"] += 1
            if o.status != OK:
                counts["failed"] += 1
                say(f"  ride {index_of[o.key]} {o.status}: {o.message}")
        if time.monotonic() - counts["said"] > 2.0 or counts["done"] == len(todo):
            counts["said"] = time.monotonic()
            say(f"  {counts['done']}/{len(todo)} rides finished, {counts['failed']} failed")
        if metric_problem:
            raise UserError(metric_problem)

    try:
        if todo:
            with contextlib.ExitStack() as stack:
                if engine is None:
                    n = workers or min(len(todo), os.cpu_count() or 1)
                    engine = stack.enter_context(Engine(n, scheduler))
                say(f"  engine: {engine.n_workers} Dask workers"
                    + (f", dashboard {engine.dashboard}" if engine.dashboard else ""))
                engine.ship(files)
                engine.run(todo, spec.retries, on_batch, writer.flush_if_due)
    finally:
        writer.flush()
        sweep_results.compact(out)
        table = sweep_results.sweep_table(design, sweep_results.read_rows(out))
        sweep_results.write_csv(out, table)
    ok = table[table["status"] == OK]
    summary_keys = (set(ok.columns) - {*sweep_results.FIXED, *sweep_results.STATUS,
                                       *spec.axis_keys})
    problem = _metric_problem(spec, summary_keys if len(ok) else None)
    if problem:
        raise UserError(problem)
    plots = sweep_results.report_plots(out, design, table) if report else []
    indices = _sensitivity(design, table, out, say) if report else None
    return SweepRun(out, table, len(todo), len(tasks) - len(todo), time.perf_counter() - wall0,
                    plots, indices)


def _metric_problem(spec: SweepSpec, keys: set[str] | None) -> str | None:
    """Why design.metric is not one of ``keys``, a finished ride's summary keys (None if it
    is, or if no ride has finished): the first finished ride tells, so a misspelt metric stops
    the sweep after one ride; a folder whose rides are all done tells before the report."""
    import difflib

    if keys is None or spec.design.metric in keys:
        return None
    close = difflib.get_close_matches(spec.design.metric, sorted(keys), n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    return (f"{spec.path}: design.metric = {spec.design.metric!r} is not in a ride's summary; "
            f"{hint}the summary keys are {', '.join(sorted(keys))}. The finished rides are "
            "kept: correct the metric and run the sweep again")


def _sensitivity(design: dict[str, Any], table: pd.DataFrame, out: Path,
                 say: Callable[[str], None]) -> pd.DataFrame | None:
    try:
        result = sensitivity.from_sweep(design, table, out)
    except UserError as exc:
        say(f"  no sensitivity indices: {exc}")
        return None
    if result is not None:
        say(sensitivity.markdown(result, design["metric"]))
    return result


def report(out: Path, say: Callable[[str], None] = _say) -> tuple[pd.DataFrame, list[Path]]:
    """Rebuild sweep.csv, the plots and the indices from a sweep folder."""
    out = Path(out)
    design = sweep_results.read_design(out)
    table = sweep_results.sweep_table(design, sweep_results.read_rows(out))
    sweep_results.check_not_shrinking(out, table)
    paths = [sweep_results.write_csv(out, table)]
    paths += sweep_results.report_plots(out, design, table)
    if _sensitivity(design, table, out, say) is not None:
        paths += [out / "sensitivity.csv", out / "sensitivity.md", out / "sensitivity.png"]
    return table, paths
