"""The ``mscosim`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from orchestrator import arguments as A
from orchestrator.cosim.system import GAUSS_SEIDEL, JACOBI
from orchestrator.errors import SimulationError, UserError
from orchestrator.reports.folders import report_and_say, report_if_asked

RESULT_FILES = ("summary.json", "ride.png", "ride_zoom.png")


def _cmd_build(args: argparse.Namespace) -> int:
    from orchestrator.build import fmu_build

    out = Path(args.out) if args.out else fmu_build.default_fmu_dir()
    for path in fmu_build.build_all(out, only_stale=args.if_stale):
        print(f"built {path}")
    from fmpy.validation import validate_fmu

    for spec in fmu_build.FMUS:
        problems = validate_fmu(str(out / spec.filename))
        status = "valid" if not problems else "INVALID: " + "; ".join(problems)
        print(f"{spec.filename}: {status}")
        if problems:
            return 1
    return 0


def _cmd_msi(args: argparse.Namespace) -> int:
    from orchestrator.analysis import head_motion, iso2631, plots
    from orchestrator.build import fmu_build
    from orchestrator.exports.output_paths import check_output_dir

    out = check_output_dir(Path(args.out), "--out", ("msi.csv", "summary.json", "msi.png"))
    df = head_motion.read_head_motion(Path(args.csv))
    fmu_dir = fmu_build.ensure_fmus(Path(args.fmus) if args.fmus else None, ["SVC"])
    try:
        result = head_motion.msi_from_head_motion(df, fmu_dir / "SVC.fmu")
    except SimulationError as exc:
        if exc.partial is not None and len(exc.partial):
            exc.partial.to_csv(out / "msi_partial.csv", index=False)
            saved = out / "msi_partial.csv"
            raise SimulationError(f"{exc} Rows computed so far: {saved}") from None
        raise
    result[["time", "msi", "conflict"]].to_csv(out / "msi.csv", index=False)
    milestones = head_motion.msi_milestones(result["time"].to_numpy(), result["msi"].to_numpy())
    summary = {**milestones, **head_motion.dose_summary(df, result)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    overlay = iso2631.msi_overlay(df["time"].to_numpy(),
                                  (df["f_z"] - result["g_z"]).to_numpy(), "head")
    plots.plot_panels(result, plots.MSI_PANELS, out / "msi.png", title=Path(args.csv).name,
                      overlays=overlay)
    for key, value in milestones.items():
        print(f"{key}: {value:.3f} %")
    for line in iso2631.summary_lines(summary):
        print(line.strip())
    print(f"wrote {out / 'msi.csv'}, {out / 'summary.json'}, {out / 'msi.png'}")
    return 0


def _role_fmus(args: argparse.Namespace, base_dir: Path | None = None) -> dict[str, Path]:
    """The FMUs given by role flags (--passenger, --sickness, --driver, --controller), found
    (a path, or a bare name in the FMU folder) and checked against their role before any
    ride."""
    given = {role: getattr(args, role, None)
             for role in ("passenger", "sickness", "driver", "controller")}
    given = {role: name for role, name in given.items() if name}
    if not given:
        return {}
    from orchestrator.build import fmu_build

    fmu_dir = fmu_build.ensure_fmus(A.fmu_dir_of(args))
    return {role: A.resolve_role_fmu(name, role, fmu_dir, f"--{role}", base_dir)
            for role, name in given.items()}


def _cmd_run_archive(args: argparse.Namespace) -> int:
    """``mscosim run system.ssp``: the archive read back into a System and run."""
    import dataclasses
    import tempfile

    from orchestrator.cosim.master import run_system
    from orchestrator.exports.output_paths import check_output_dir, write_or_rescue
    from orchestrator.exports.results import print_summary, write_result
    from orchestrator.exports.ssp import read_system

    if args.passenger or args.sickness or args.driver or args.controller or args.reference:
        raise UserError("--passenger, --sickness, --driver, --controller and --reference apply "
                        "to a scenario (.toml); an archive runs its own components")
    out = Path(args.out) if args.out else Path("out") / args.scenario.stem
    check_output_dir(out, "--out", (f"timeseries.{args.format}", *RESULT_FILES,
                                    *(("report.html",) if args.report else ())))
    with tempfile.TemporaryDirectory(prefix="mscosim_ssp_") as tmp:
        system = read_system(args.scenario, Path(tmp), args.step)
        changes = {k: v for k, v in (("stop_time", args.duration), ("method", args.method))
                   if v is not None}
        if args.step:
            changes["output_interval"] = max(args.step, system.output_interval or args.step)
        system = dataclasses.replace(system, **changes).validate()
        result = run_system(system, progress=True)
    print_summary(result)
    paths = write_or_rescue(lambda folder: write_result(result, folder, fmt=args.format),
                            out, "--out", result.name)
    print(f"wrote {', '.join(str(p) for p in paths)}")
    report_if_asked(args, paths[0].parent)
    return 0 if result.complete else 3


def _cmd_run(args: argparse.Namespace) -> int:
    from orchestrator.cosim.master import run_scenario
    from orchestrator.exports.output_paths import check_output_dir, write_or_rescue
    from orchestrator.exports.results import print_summary, write_result
    from orchestrator.inputs.scenario import load

    if args.scenario.suffix.lower() == ".ssp":
        return _cmd_run_archive(args)
    scenario = load(args.scenario)
    changes = {k: v for k, v in (("duration", args.duration), ("step", args.step))
               if v is not None}
    if args.step and scenario.output_interval < args.step:
        changes["output_interval"] = args.step
    fmus = _role_fmus(args, scenario.base_dir)
    if "passenger" in fmus:
        changes["passenger_fmu"] = str(fmus["passenger"])
    if "sickness" in fmus:
        changes["sickness_fmu"] = str(fmus["sickness"])
    if "driver" in fmus:
        if scenario.route is None:
            raise UserError("--driver needs a scenario with a [route] table (docs/routes.md)")
        import dataclasses

        changes["route"] = dataclasses.replace(scenario.route, driver_fmu=str(fmus["driver"]))
    if "controller" in fmus:
        changes["controller_fmu"] = str(fmus["controller"])
    if changes:
        scenario = scenario.replace(**changes)
    out = Path(args.out) if args.out else Path("out") / scenario.name
    check_output_dir(out, "--out", (f"timeseries.{args.format}", *RESULT_FILES,
                                    *(("report.html",) if args.report else ())))
    if args.reference:
        from orchestrator.analysis.reference import run_reference

        result = run_reference(scenario)
    else:
        result = run_scenario(scenario, A.fmu_dir_of(args), progress=True,
                              method=args.method or GAUSS_SEIDEL)
    print_summary(result)
    paths = write_or_rescue(lambda folder: write_result(result, folder, fmt=args.format),
                            out, "--out", scenario.name)
    print(f"wrote {', '.join(str(p) for p in paths)}")
    report_if_asked(args, paths[0].parent)
    return 0 if result.complete else 3


def _cmd_report(args: argparse.Namespace) -> int:
    report_and_say(args.dir)
    return 0


def _reproduce_validation(args: argparse.Namespace, out: Path) -> int:
    from orchestrator.build import fmu_build
    from orchestrator.validation.report import markdown, validation, wide

    if args.scheduler:
        raise UserError("reproduce validation runs on a local cluster; drop --scheduler")
    fmu_dir = fmu_build.ensure_fmus(A.fmu_dir_of(args))
    rides, checks = validation(out, fmu_dir, args.workers, args.duration)
    print(markdown(wide(rides)))
    for row in checks.itertuples(False):
        mark = {True: "holds", False: "MISSED", None: "n/a"}[row.holds]
        print(f"{mark:6s} {row.study}: {row.finding} [{row.model}]: {row.figure}")
    print(f"wrote {out / 'validation.md'}, {out / 'rides.csv'}, {out / 'findings.csv'}, "
          f"{out / 'vertical.png'}")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from orchestrator.exports.output_paths import check_output_dir
    from orchestrator.studies import reproduce

    out = check_output_dir(Path(args.out) if args.out else Path("out") / args.what, "--out")
    if args.what == "bond":
        from orchestrator.inputs.scenario import load
        from orchestrator.studies.convergence import bond

        s = load(reproduce.scenario_path("CASE2-2"))
        s = s.replace(duration=args.duration or 60.0, **({"step": args.step} if args.step
                                                         else {}))
        figures = bond(s, A.fmu_dir_of(args), out)
        print(f"one-way against two-way coupling, {s.name}, {s.duration:g} s:")
        print(f"  lateral velocity RMS difference {figures['lat_vel_rms_diff_pct']:.3f} %")
        print(f"  roll rate RMS difference        {figures['roll_rate_rms_diff_pct']:.3f} %")
        print(f"  wall time two-way / one-way     {figures['wall_time_ratio']:.2f}")
        print(f"wrote {out / 'bond.json'}, {out / 'bond.png'}")
        return 0
    if args.what == "validation":
        return _reproduce_validation(args, out)
    if args.what == "table1":
        table = reproduce.table1(out, A.fmu_dir_of(args), args.duration, args.step, args.workers,
                                 args.scheduler)
        print(reproduce._markdown(table))
        print(f"wrote {out / 'table1.csv'}, {out / 'table1.md'} and the Fig. 15 plots in {out}")
        return 0 if table["complete"].all() else 3
    result = reproduce.zamzuri(out, A.fmu_dir_of(args), args.duration)
    s = result.summary
    print(f"Zamzuri validation: steering {s['calibrated_steer_amplitude_deg']:.3f} deg gives a "
          f"lateral acceleration amplitude of {s['lat_acc_amplitude']:.3f} m/s² "
          f"(target {s['target_lat_acc_amplitude']} m/s²)")
    print(f"  head roll amplitude {s['head_roll_amplitude_deg']:.2f} deg "
          f"(Zamzuri et al. 2018: about {s['paper_head_roll_amplitude_deg']:.0f} deg)")
    print(f"wrote {out}")
    return 0 if result.complete else 3


def _cmd_convergence(args: argparse.Namespace) -> int:
    from orchestrator.inputs.scenario import load
    from orchestrator.studies.convergence import STEPS, convergence, markdown

    scenario = load(args.scenario).replace(duration=args.duration)
    out = Path(args.out) if args.out else Path("out") / f"convergence_{scenario.name}"
    from orchestrator.exports.output_paths import check_output_dir

    check_output_dir(out, "--out")
    steps = tuple(args.steps) if args.steps else STEPS
    table = convergence(scenario, A.fmu_dir_of(args), steps, out)
    print(markdown(table))
    print(f"wrote {out}")
    return 0


def _cmd_check_fmu(args: argparse.Namespace) -> int:
    from orchestrator.cosim.connections import ROLE_PORTS
    from orchestrator.cosim.port_check import check_fmu

    report = check_fmu(args.fmu, args.role)
    print(report.text())
    if report.ok:
        return 0
    fits = [role for role in ROLE_PORTS if role != args.role and check_fmu(args.fmu, role).ok]
    hint = (f"it fits the role {' and '.join(fits)}" if fits else
            "it fits no role; docs/fmus.md lists the ports of each")
    raise UserError(f"{args.fmu} is not a {args.role} FMU ({len(report.problems)} "
                    f"problem(s) above); {hint}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mscosim",
        description="Motion-sickness prediction by FMI co-simulation "
        "(vehicle -> passenger -> SVC).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build", help="build every FMU into fmus/ and validate it")
    p.add_argument("--out", type=A.out_dir("--out"),
                   help="output folder (default: fmus/ of the checkout)")
    p.add_argument("--if-stale", action="store_true", help="build only missing or stale FMUs")
    p.set_defaults(func=_cmd_build)

    p = sub.add_parser("msi", help="MSI from a recorded head-motion CSV")
    p.add_argument("csv", type=A.input_file("head-motion CSV", (".csv",)),
                   help="CSV with time, f_x, f_y, f_z, omega_x, omega_y, omega_z (SI)")
    A.add_out(p, "out/msi", "output folder")
    A.add_fmus(p)
    p.set_defaults(func=_cmd_msi)

    p = sub.add_parser("run", help="co-simulate a scenario (TOML) through the three FMUs")
    p.add_argument("scenario", type=A.RUNNABLE, help="scenario file, e.g. "
                   "scenarios/case2-2.toml, or an SSP archive (system.ssp, docs/ssp.md)")
    A.add_out(p, "out/<scenario name>", "output folder")
    A.add_duration(p, "override the ride length")
    A.add_step(p)
    p.add_argument("--method", choices=(GAUSS_SEIDEL, JACOBI), default=None,
                   help="master method (default gauss-seidel for a scenario, the archive's "
                        "own for an .ssp: jacobi for mscosim's exports and other tools')")
    p.add_argument("--passenger", type=A.fmu("passenger"),
                   help="passenger FMU to use instead of the scenario's (in fmus/ or a path)")
    p.add_argument("--sickness", type=A.fmu("sickness"),
                   help="sickness-model FMU instead of the scenario's (default SVC.fmu; "
                        "SVCVisualRotation.fmu and SVCVisualVertical.fmu see, docs/vision.md)")
    p.add_argument("--driver", type=A.fmu("driver"),
                   help="driver FMU to use instead of the route's (docs/routes.md)")
    p.add_argument("--controller", type=A.fmu("controller"), help="controller FMU (e.g. "
                   "ActiveRollController.fmu, in fmus/ or a path; docs/controllers.md)")
    p.add_argument("--reference", action="store_true",
                   help="solve the monolithic reference ODE (scipy) instead of the FMUs")
    p.add_argument("--format", choices=("parquet", "csv"), default="parquet",
                   help="time-series file format (default parquet: about 10 times faster "
                   "to write than CSV)")
    A.add_report(p)
    A.add_fmus(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("report", help="write report.html, an interactive page of a ride, "
                       "comparison, sweep or optimisation folder (docs/reports.md)")
    p.add_argument("dir", type=A.input_dir("results"), help="the --out folder of `mscosim "
                   "run`, `compare`, `sweep` or `optimize`")
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser("reproduce", help="reproduce the seed paper's results, or validate "
                       "the model chain against published sickness experiments")
    p.add_argument("what", choices=("table1", "zamzuri", "bond", "validation"))
    A.add_out(p, "out/<what>", "output folder")
    A.add_duration(p, "shorten the rides (validation: cap every exposure at S)")
    A.add_step(p)
    A.add_engine(p, "worker processes for table1 (default: one per core)")
    A.add_fmus(p)
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("convergence", help="co-simulation error against the monolithic "
                       "reference over communication steps")
    p.add_argument("scenario", type=A.SCENARIO)
    A.add_duration(p, "ride length", default=60.0)
    p.add_argument("--steps", type=A.seconds("--steps", "0.01 0.05"), nargs="+",
                   help="steps to try (s)")
    A.add_out(p, "out/convergence_<name>", "output folder")
    A.add_fmus(p)
    p.set_defaults(func=_cmd_convergence)

    p = sub.add_parser("check-fmu", help="check an FMU against the port contract of a role")
    p.add_argument("fmu", type=A.input_file("FMU", (".fmu",)))
    p.add_argument("--role", required=True, choices=("vehicle", "passenger", "sickness", "svc",
                                                     "view", "driver", "controller"),
                   help="the port contract (docs/fmus.md); svc is the sickness role's old name")
    p.set_defaults(func=_cmd_check_fmu)

    for register in _EXTRA_COMMANDS:
        register(sub)
    A.audit(parser)
    return parser


#: Functions that add more sub-commands (kept in the modules that implement them).
_EXTRA_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = []


def _register_export_ssp(sub: argparse._SubParsersAction) -> None:
    from orchestrator.exports.ssp import register

    register(sub)


def _register_container(sub: argparse._SubParsersAction) -> None:
    from orchestrator.exports.container import register

    register(sub)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from orchestrator.studies.sweep import run_sweep

    run = run_sweep(args.sweep, args.out, args.scheduler, args.workers, args.fmus,
                    yes=args.yes)
    counts = run.table["status"].value_counts().to_dict()
    print(f"{len(run.table)} rides: {run.ran} run now, {run.skipped} already done; "
          f"status {counts}; {run.wall_time_s:.1f} s")
    print(f"wrote {run.out / 'sweep.csv'} and the report plots in {run.out}")
    report_if_asked(args, run.out)
    return 0 if (run.table["status"] == "ok").all() else 3


def _cmd_sweep_report(args: argparse.Namespace) -> int:
    from orchestrator.studies.sweep import report

    _, paths = report(Path(args.dir))
    print(f"wrote {', '.join(str(p) for p in paths)}")
    return 0


def _register_sweep(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run a sweep file (grid, sampled or sensitivity design) "
                       "on Dask; resumes what is missing in --out")
    p.add_argument("sweep", type=A.input_file("sweep file", (".toml",)),
                   help="sweep file (TOML), see docs/sweeps.md")
    A.add_out(p, "out/sweep_<file name>", "results folder")
    A.add_engine(p, "local worker processes (default: one per core)")
    p.add_argument("--yes", action="store_true", help="run a design of more than 2000 rides "
                   "(refused without it)")
    A.add_report(p)
    A.add_fmus(p)
    p.set_defaults(func=_cmd_sweep)
    p = sub.add_parser("sweep-report", help="sweep.csv, plots and sensitivity indices of a "
                       "sweep folder")
    p.add_argument("dir", type=A.input_dir("sweep"), help="the --out folder of `mscosim sweep`")
    p.set_defaults(func=_cmd_sweep_report)


def _register_controller_tools(sub: argparse._SubParsersAction) -> None:
    from orchestrator.studies import compare, optimize

    compare.register(sub)
    optimize.register(sub)


_EXTRA_COMMANDS += [_register_export_ssp, _register_container, _register_controller_tools,
                   _register_sweep]


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"mscosim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mscosim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
