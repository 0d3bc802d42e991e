"""``mscosim compare A.toml B.toml ...``: rides side by side, one table and one MSI plot.

Each scenario runs as written (its [passenger] and [controller] tables decide the ride), so
the passive car, each controller and the anticipating driver passenger compare on the same
road when their scenarios differ only in those tables. The rides run in parallel on the
sweep's Dask engine (orchestrator.studies.sweep_engine).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator import arguments as A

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
            workers: int | None = None, scheduler: str | None = None) -> pd.DataFrame:
    """Run each scenario, write compare.csv, compare.md and compare_msi.png into ``out``."""
    import pandas as pd

    from orchestrator.analysis.plots import plt
    from orchestrator.exports.output_paths import check_output_dir
    from orchestrator.inputs.scenario import load
    from orchestrator.studies.sweep_engine import run_many

    scenarios = [load(p) for p in paths]  # every file checked before the first ride
    if duration:
        scenarios = [s.replace(duration=duration) for s in scenarios]
    check_output_dir(out, "--out")
    rows, curves = [], {}
    for s, result in zip(scenarios, run_many(scenarios, fmu_dir, workers, scheduler,
                                             series=("time", "msi", "head_fy"))):
        name = label(s)
        if len(result.df):
            curves[name] = result.df[["time", "msi"]]
        row = {"ride": name, "duration_s": result.summary.get("simulated_s"),
               "complete": result.complete, "message": result.message or None}
        row.update({k: result.summary.get(k) for k in COLUMNS})
        if row["head_fy_rms"] is None and "head_fy" in result.df:  # rides without a controller
            row["head_fy_rms"] = float((result.df["head_fy"] ** 2).mean() ** 0.5)
        rows.append(row)
    table = pd.DataFrame(rows)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "compare.csv", index=False)
    (out / "compare.md").write_text(markdown(table) + "\n")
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
                    args.workers, args.scheduler)
    print(markdown(table))
    print(f"wrote {out / 'compare.csv'}, {out / 'compare.md'}, {out / 'compare_msi.png'}")
    return 0 if table["complete"].all() else 3


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="run scenarios and put their rides side by side "
                       "(table and MSI plot)")
    p.add_argument("scenarios", nargs="+", type=A.SCENARIO, help="scenario files (TOML)")
    A.add_duration(p, "shorten every ride")
    A.add_out(p, "out/compare", "output folder")
    A.add_engine(p, "local Dask workers (default: one per ride, at most one per core)")
    A.add_fmus(p)
    p.set_defaults(func=_cmd)
