"""Which kind of results folder a path is, and its report written into it."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from orchestrator.errors import UserError

RIDE, COMPARE, SWEEP, OPTIMIZE = "ride", "compare", "sweep", "optimize"

#: The files that make a folder of each kind, as the commands write them.
MARKERS = {
    SWEEP: ("design.json",),
    OPTIMIZE: ("best.json", "trials.csv"),
    COMPARE: ("compare.csv",),
    RIDE: ("summary.json",),
}


#: The command that makes each kind of folder, for the message when one cannot be read.
COMMANDS = {SWEEP: "sweep", OPTIMIZE: "optimize", COMPARE: "compare", RIDE: "run"}


def report_kind(folder: Path) -> str:
    """The kind of results folder ``folder`` is; UserError naming what a report needs."""
    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(f"{folder} is not a folder; give the --out folder of `mscosim run`, "
                        "`compare`, `sweep` or `optimize`")
    for kind, names in MARKERS.items():
        if all((folder / n).is_file() for n in names):
            return kind
    raise UserError(f"{folder} holds no results a report is made of: a ride folder has "
                    "summary.json and timeseries.parquet, a comparison compare.csv, a sweep "
                    "design.json, an optimisation best.json and trials.csv")


def write_report(folder: Path, kind: str | None = None) -> Path:
    """``folder/report.html`` for the results in ``folder``; returns its path."""
    from orchestrator.reports import compare_report, optimize_report, ride_report, sweep_report

    writers = {RIDE: ride_report.ride_report, COMPARE: compare_report.compare_report,
               SWEEP: sweep_report.sweep_report, OPTIMIZE: optimize_report.optimize_report}
    kind = kind or report_kind(folder)
    try:
        return writers[kind](Path(folder))
    except OSError as exc:
        raise UserError(f"cannot write the report in {folder} ({exc.strerror or exc}); choose "
                        "a folder you can write to") from None
    except (ValueError, KeyError, TypeError) as exc:  # a file cut short or edited by hand
        raise UserError(f"{folder}: its {kind} results cannot be read ({type(exc).__name__}: "
                        f"{exc}); run `mscosim {COMMANDS[kind]}` into it again") from None


def report_and_say(folder: Path, kind: str | None = None) -> Path:
    """:func:`write_report`, printing the page's path, size and write time."""
    t0 = time.perf_counter()
    path = write_report(folder, kind)
    size = path.stat().st_size / 1e6
    print(f"wrote {path} ({size:.1f} MB in {time.perf_counter() - t0:.1f} s); open it in a "
          "browser, it needs no network")
    return path


def report_if_asked(args: Any, folder: Path, kind: str | None = None) -> None:
    """A command's ``--report``: the folder's report.html, once its results are written."""
    if getattr(args, "report", False):
        report_and_say(folder, kind)
