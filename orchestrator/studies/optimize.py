"""``mscosim optimize``: tune a controller's parameters on a scenario with optuna (TPE).

Every trial is one ride on the sweep's Dask engine (:mod:`orchestrator.studies.sweep_engine`):
optuna's ask-and-tell interface asks one trial per worker, the engine runs that batch, and
the results are told back, so a study uses every worker of this machine or of a cluster. A
ride that fails (error, crashed worker, timeout) is a failed trial with its reason and the
study goes on. Every trial goes into ``trials.csv``; the study lives in ``DIR/optuna.db``
(SQLite) so a second call with the same DIR resumes it (only complete trials count);
constraints are optuna's (a trial is feasible when every constraint value is <= 0); a
convergence plot shows the objective of each trial and the best feasible so far, and the best
point is re-run in this process, reported in ``best.json`` and written as a ride folder in
``DIR/best``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from orchestrator import arguments as A
from orchestrator.errors import UserError
from orchestrator.reports.folders import report_if_asked

BEST_RIDE = "best"
"""The folder of the best trial's re-run ride (time series, summary, plots)."""
_CONSTRAINT = re.compile(r"^\s*([A-Za-z_][\w]*)\s*(<=|>=)\s*([-+0-9.eE]+)\s*$")


@dataclass(frozen=True)
class Constraint:
    key: str
    op: str
    bound: float

    def violation(self, summary: dict[str, Any]) -> float:
        """<= 0 when met (optuna's convention)."""
        value = float(summary[self.key])
        return value - self.bound if self.op == "<=" else self.bound - value


def parse_vary(texts: list[str]) -> dict[str, tuple[float, float]]:
    out = {}
    for text in texts:
        try:
            name, rng = text.split("=", 1)
            lo, hi = (float(v) for v in rng.split(":"))
        except ValueError:
            raise UserError(f"--vary {text!r}: write NAME=LO:HI, e.g. k_roll=0:200000") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise UserError(f"--vary {text!r}: need finite LO < HI")
        out[name.strip()] = (lo, hi)
    if not out:
        raise UserError("give at least one --vary NAME=LO:HI")
    return out


def parse_constraints(texts: list[str]) -> list[Constraint]:
    out = []
    for text in texts:
        m = _CONSTRAINT.match(text)
        if not m:
            raise UserError(f"--constraint {text!r}: write KEY<=VALUE or KEY>=VALUE with a "
                            "summary.json key, e.g. \"actuator_peak<=3000\"")
        out.append(Constraint(m.group(1), m.group(2), float(m.group(3))))
    return out


def ride(scenario: Any, fmu_dir: Path) -> Any:
    """One ride in this process (the re-run of the best trial)."""
    from orchestrator.cosim.master import run_scenario

    result = run_scenario(scenario, fmu_dir, build=False)
    if not result.complete:
        raise UserError(f"trial ride stopped: {result.message}")
    return result


def _check_names(fmu: Path, vary: dict[str, tuple[float, float]]) -> None:
    """Unknown parameters fail before the first ride (summary keys after the first)."""
    from orchestrator.cosim.fmu_instance import load_model_description

    params = {v.name for v in load_model_description(fmu).modelVariables
              if v.causality == "parameter"}
    for name in vary:
        if name not in params:
            raise UserError(f"--vary {name}: {fmu.name} has no parameter {name!r}; it has "
                            f"{', '.join(sorted(params)) or 'none'}")


def optimize(scenario: Any, controller: Path, fmu_dir: Path, vary: dict[str, tuple[float, float]],
             objective: str, constraints: list[Constraint], trials: int, out: Path,
             seed: int = 0, workers: int | None = None,
             scheduler: str | None = None) -> dict[str, Any]:
    """Run (or resume) the study; returns the best trial's report (also in best.json)."""
    import optuna

    from orchestrator.studies.sweep_engine import Engine

    _check_names(controller, vary)
    out.mkdir(parents=True, exist_ok=True)
    base = scenario.replace(controller_fmu=str(controller))
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    # A quarter of the budget explores at random (optuna's default, 10, would spend a short
    # study on that alone), the rest is TPE; the constant liar keeps a batch's trials apart.
    sampler = optuna.samplers.TPESampler(
        seed=seed, n_startup_trials=max(3, trials // 4), constant_liar=True,
        constraints_func=(lambda t: t.user_attrs.get("constraints", [0.0]))
        if constraints else None)
    study = optuna.create_study(
        study_name=f"{scenario.name}-{controller.stem}", direction="minimize", sampler=sampler,
        storage=f"sqlite:///{(out / 'optuna.db').resolve()}", load_if_exists=True)
    done = sum(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials)
    if trials > done:
        n = workers or min(trials - done, os.cpu_count() or 1)
        with Engine(n, scheduler) as engine:
            _run_trials(study, engine, base, fmu_dir, vary, objective, constraints,
                        trials - done)
    return _report(study, base, dict(base.controller), fmu_dir, objective, out)


def _run_trials(study: Any, engine: Any, base: Any, fmu_dir: Path,
                vary: dict[str, tuple[float, float]], objective: str,
                constraints: list[Constraint], count: int) -> None:
    """Ask a batch of trials (one per worker), ride them on the engine, tell the results."""
    import optuna

    from orchestrator.studies.sweep_engine import OK, RideTask, fmu_files, local_versions

    (roles,), files = fmu_files([base], fmu_dir)
    engine.ship(files)
    fixed = dict(base.controller)
    while count > 0:
        batch = [study.ask() for _ in range(min(engine.n_workers, count))]
        count -= len(batch)
        tasks = [RideTask(f"trial-{t.number}", base.replace(controller={
            **fixed, **{n: t.suggest_float(n, lo, hi) for n, (lo, hi) in vary.items()}}),
            roles, expect=local_versions()) for t in batch]
        outcomes = {o.key: o for o in engine.run(tasks)}
        for trial, task in zip(batch, tasks):
            outcome = outcomes[task.key]
            if outcome.status != OK:
                trial.set_user_attr("message", f"{outcome.status}: {outcome.message}")
                study.tell(trial, state=optuna.trial.TrialState.FAIL)
                continue
            summary = outcome.summary
            problem = _key_problem(summary, (objective, *(c.key for c in constraints)))
            if problem:
                study.tell(trial, state=optuna.trial.TrialState.FAIL)
                raise UserError(problem)
            trial.set_user_attr("constraints", [c.violation(summary) for c in constraints])
            for key, value in _numeric(summary).items():
                trial.set_user_attr(key, value)
            study.tell(trial, float(summary[objective]))


def _key_problem(summary: dict[str, Any], keys: tuple[str, ...]) -> str:
    for key in keys:
        if key not in summary or not isinstance(summary[key], (int, float)):
            return (f"{key!r} is not a number in the ride's summary.json; "
                    f"choose one of {', '.join(sorted(_numeric(summary)))}")
    return ""


def _numeric(summary: dict[str, Any]) -> dict[str, float]:
    return {k: float(v) for k, v in summary.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool)}


def _feasible(trial: Any) -> bool:
    return all(v <= 0.0 for v in trial.user_attrs.get("constraints", []))


def _report(study: Any, base: Any, fixed: dict[str, float], fmu_dir: Path, objective: str,
            out: Path) -> dict[str, Any]:
    import optuna

    from orchestrator.analysis.plots import plt
    from orchestrator.exports.results import write_result

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    study.trials_dataframe().to_csv(out / "trials.csv", index=False)
    feasible = [t for t in done if _feasible(t)]
    if not feasible:
        raise UserError("no trial met the constraints; widen the ranges or relax them "
                        f"(trials in {out / 'trials.csv'})")
    best = min(feasible, key=lambda t: t.value)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot([t.number for t in done], [t.value for t in done], "o", ms=3, label="trial")
    running, xs, ys = math.inf, [], []
    for t in done:
        if _feasible(t):
            running = min(running, t.value)
        xs.append(t.number)
        ys.append(running)
    ax.step(xs, ys, where="post", label="best feasible so far")
    ax.set_xlabel("trial")
    ax.set_ylabel(objective)
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.savefig(out / "convergence.png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    result = ride(base.replace(controller={**fixed, **best.params}), fmu_dir)
    write_result(result, out / BEST_RIDE)
    rerun = result.summary
    report = {"best_params": best.params, "best_trial": best.number, "objective": objective,
              "best_value": best.value, "rerun_value": rerun[objective], "trials": len(done),
              "rerun_summary": _numeric(rerun)}
    (out / "best.json").write_text(json.dumps(report, indent=2) + "\n")
    return report


def _cmd(args: argparse.Namespace) -> int:
    from orchestrator.arguments import fmu_dir_of
    from orchestrator.build import fmu_build
    from orchestrator.exports.output_paths import check_output_dir
    from orchestrator.inputs.scenario import load

    scenario = load(args.scenario)
    if args.duration:
        scenario = scenario.replace(duration=args.duration)
    fmu_dir = fmu_build.ensure_fmus(fmu_dir_of(args))
    controller = A.resolve_role_fmu(args.controller, "controller", fmu_dir, "--controller",
                                    scenario.base_dir)
    out = check_output_dir(args.out or Path("out") / f"optimize_{scenario.name}", "--out")
    report = optimize(scenario, controller, fmu_dir, parse_vary(args.vary), args.objective,
                      parse_constraints(args.constraint), args.trials, out, args.seed,
                      args.workers, args.scheduler)
    print(json.dumps({k: v for k, v in report.items() if k != "rerun_summary"}, indent=2))
    print(f"wrote {out / 'trials.csv'}, {out / 'convergence.png'}, {out / 'best.json'}, "
          f"the best ride in {out / BEST_RIDE} (study {out / 'optuna.db'}: run again to "
          "resume)")
    report_if_asked(args, out, "optimize")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("optimize", help="tune a controller's parameters (optuna TPE)")
    p.add_argument("scenario", type=A.SCENARIO)
    p.add_argument("--controller", required=True, type=A.fmu("controller"),
                   help="controller FMU (in fmus/ or a path)")
    p.add_argument("--vary", action="append", default=[], help="NAME=LO:HI (repeatable)")
    p.add_argument("--objective", default="msi_final", help="summary.json key to minimise")
    p.add_argument("--constraint", action="append", default=[],
                   help='"KEY<=VALUE" or "KEY>=VALUE" on summary.json keys (repeatable)')
    p.add_argument("--trials", type=A.count("--trials", "30"), default=30,
                   help="trials in total (default 30)")
    p.add_argument("--seed", type=A.count("--seed", "0", minimum=0), default=0,
                   help="TPE seed (default 0)")
    A.add_duration(p, "shorten the ride")
    A.add_engine(p, "local Dask workers (default: one per core)")
    A.add_out(p, "out/optimize_<name>", "study folder")
    A.add_report(p)
    A.add_fmus(p)
    p.set_defaults(func=_cmd)
