"""``mscosim compare A.toml B.toml ...``: rides side by side, one table and one MSI plot.

Each scenario runs as written (its [passenger] and [controller] tables decide the ride), so
the passive car, each controller and the anticipating driver passenger compare on the same
road when their scenarios differ only in those tables. The rides run in parallel on the
sweep's Dask engine (orchestrator.studies.sweep_engine).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator import arguments as A
from orchestrator.errors import UserError
from orchestrator.reports.folders import report_if_asked

COMPARE_SIGNALS = ("msi", "conflict", "head_fy", "head_roll", "lat_acc", "speed")
"""Time-series columns kept for the report unless ``--signals`` names others."""
SERIES = "series"

if TYPE_CHECKING:
    import pandas as pd

COLUMNS: tuple[str, ...] = (
    "msi_30min", "msi_60min", "msi_120min", "msi_final", "msdv_y", "msdv_x", "msdv_z",
    "roll_amplitude_deg", "head_fy_rms", "actuator_peak", "actuator_rms", "actuator_peak_rate",
    "actuator_power_mean", "actuator_clipped_s",
)
"""Summary keys in the table (those a ride has; blank where it has none)."""


def label(scenario: Any) -> str:
    controller = Path(scenario.controller_fmu).stem if scenario.controller_fmu else "none"
    params = ", ".join(f"{k}={v:g}" for k, v in scenario.controller.items())
    return (f"{scenario.name}; {Path(scenario.passenger_fmu).stem}; {controller}"
            + (f" ({params})" if params else ""))


def compare(paths: list[Path], fmu_dir: Path, out: Path, duration: float | None,
            workers: int | None = None, scheduler: str | None = None,
            signals: Sequence[str] = COMPARE_SIGNALS) -> pd.DataFrame:
    """Run each scenario, write compare.csv, compare.md and compare_msi.png into ``out``,
    and each ride's ``signals`` (columns of its time series) into ``series/ride-N.parquet``
    for the report."""
    import json

    import pandas as pd

    from orchestrator.analysis.plots import plt
    from orchestrator.exports.output_paths import check_output_dir
    from orchestrator.inputs.scenario import load
    from orchestrator.studies.sweep_engine import run_many

    scenarios = [load(p) for p in paths]  # every file checked before the first ride
    if duration:
        scenarios = [s.replace(duration=duration) for s in scenarios]
    if tuple(signals) != COMPARE_SIGNALS:
        from orchestrator.build.fmu_build import ensure_fmus

        check_signals(scenarios, ensure_fmus(fmu_dir), signals)
    check_output_dir(out, "--out")
    rows, curves = [], {}
    (out / SERIES).mkdir(exist_ok=True)
    kept = tuple(dict.fromkeys(("time", "msi", "head_fy", *signals)))
    for i, (s, result) in enumerate(zip(scenarios, run_many(scenarios, fmu_dir, workers,
                                                            scheduler, series=kept))):
        name = label(s)
        series = None
        if len(result.df):
            curves[name] = result.df[["time", "msi"]]
            series = f"{SERIES}/ride-{i}.parquet"
            result.df.to_parquet(out / series, index=False)
        row = {"ride": name, "duration_s": result.summary.get("simulated_s"),
               "complete": result.complete, "message": result.message or None,
               "series": series}
        row.update({k: result.summary.get(k) for k in COLUMNS})
        if row["head_fy_rms"] is None and "head_fy" in result.df:  # rides without a controller
            row["head_fy_rms"] = float((result.df["head_fy"] ** 2).mean() ** 0.5)
        rows.append(row)
    table = pd.DataFrame(rows)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "compare.csv", index=False)
    (out / "compare.json").write_text(json.dumps({"signals": list(signals)}) + "\n")
    (out / "compare.md").write_text(markdown(table.drop(columns="series")) + "\n")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, df in curves.items():
        ax.plot(df["time"] / 60.0, df["msi"], label=name)
    ax.set_xlabel("time (min)")
    ax.set_ylabel("MSI (%)")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.savefig(out / "compare_msi.png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return table


def check_signals(scenarios: Sequence[Any], fmu_dir: Path, signals: Sequence[str]) -> None:
    """Refuse, before any ride, a signal that is a column of none of the rides."""
    import difflib

    from orchestrator.cosim.scenario_system import system_of

    columns = {"time"}
    for s in scenarios:
        columns |= {c for c, _, _ in system_of(s, fmu_dir).recorded()}
    for name in signals:
        if name not in columns:
            close = difflib.get_close_matches(name, sorted(columns), n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise UserError(f"--signals {name}: no ride records a column of that name; {hint}"
                            "docs/fmus.md lists each FMU's outputs")


def markdown(table: pd.DataFrame) -> str:
    cols = [c for c in table.columns if table[c].notna().any()]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in table.iterrows():
        cells = [f"{row[c]:.4g}" if isinstance(row[c], float) else
                 ("" if row[c] is None else str(row[c])) for c in cols]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _cmd(args: argparse.Namespace) -> int:
    from orchestrator.arguments import fmu_dir_of

    out = Path(args.out)
    table = compare([Path(p) for p in args.scenarios], fmu_dir_of(args), out, args.duration,
                    args.workers, args.scheduler, args.signals)
    print(markdown(table.drop(columns="series")))
    print(f"wrote {out / 'compare.csv'}, {out / 'compare.md'}, {out / 'compare_msi.png'}")
    report_if_asked(args, out, "compare")
    return 0 if table["complete"].all() else 3


def _signals(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names or not all(n.replace("_", "").replace(".", "").isalnum() for n in names):
        raise argparse.ArgumentTypeError(f"{text!r}: give time-series column names separated "
                                         "by commas, e.g. msi,lat_acc,head_roll")
    return names


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="run scenarios and put their rides side by side "
                       "(table and MSI plot)")
    p.add_argument("scenarios", nargs="+", type=A.SCENARIO, help="scenario files (TOML)")
    A.add_duration(p, "shorten every ride")
    A.add_out(p, "out/compare", "output folder")
    p.add_argument("--signals", type=_signals, default=COMPARE_SIGNALS,
                   help="time-series columns the report overlays, comma-separated (default "
                   f"{','.join(COMPARE_SIGNALS)})")
    A.add_report(p)
    A.add_engine(p, "local Dask workers (default: one per ride, at most one per core)")
    A.add_fmus(p)
    p.set_defaults(func=_cmd)
