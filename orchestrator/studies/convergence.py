"""Co-simulation error against the monolithic reference, and the one-way/two-way comparison.

``mscosim convergence`` runs the FMU co-simulation at communication steps from 0.001 s to
0.1 s and compares each run with :func:`orchestrator.analysis.reference.run_reference`: relative RMS
error of the lateral acceleration and of the head roll, and the relative error of the final
MSI; the observed order is the slope of log(error) against log(step).
``mscosim reproduce bond`` is the seed's Fig. 9: one-way ("active bond") against two-way
("normal bond") vehicle lateral velocity and roll rate. Both run their rides on the sweep's
Dask engine.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator.analysis import plots
from orchestrator.analysis.reference import run_reference
from orchestrator.errors import SimulationError
from orchestrator.inputs.scenario import Scenario
from orchestrator.studies.sweep_engine import run_many

STEPS = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1)
#: Spacing of the compared samples (s): a multiple of every step in STEPS.
COMPARE_EVERY = 0.1


def rms_error(a: pd.Series, b: pd.Series) -> float:
    """RMS of a - b over the RMS of b."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)))


def observed_order(steps: np.ndarray, errors: np.ndarray) -> float:
    """Least-squares slope of log(error) on log(step), over the errors above round-off."""
    keep = errors > 1e-12
    if keep.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(steps[keep]), np.log(errors[keep]), 1)[0])


def convergence(scenario: Scenario, fmu_dir: Path, steps: tuple[float, ...] = STEPS,
                out: Path | None = None) -> pd.DataFrame:
    """The error table; with ``out``, also convergence.csv/.md/.png and convergence.json."""
    compare = scenario.replace(output_interval=COMPARE_EVERY, step=min(steps))
    ref = run_reference(compare)
    rows = []
    # The co-simulations run in parallel on the Dask engine (one worker per core); their
    # wall times are each ride's own, on its worker.
    runs = run_many([compare.replace(step=h) for h in steps], fmu_dir)
    for h, run in zip(steps, runs):
        if not run.complete:
            raise SimulationError(f"the ride with step {h:g} s failed: {run.message}")
        rows.append({
            "step_s": h,
            "lat_acc_rms_err": rms_error(run.df["lat_acc"], ref.df["lat_acc"]),
            "head_roll_rms_err": rms_error(run.df["head_roll"], ref.df["head_roll"]),
            "msi_final_err": abs(run.summary["msi_final"] / ref.summary["msi_final"] - 1.0),
            "wall_time_s": run.summary["wall_time_s"],
        })
    table = pd.DataFrame(rows)
    orders = {c: observed_order(table["step_s"].to_numpy(), table[c].to_numpy())
              for c in ("lat_acc_rms_err", "head_roll_rms_err", "msi_final_err")}
    table.attrs.update(orders=orders, reference_wall_time_s=ref.summary["wall_time_s"],
                       msi_reference=ref.summary["msi_final"])
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        table.to_csv(out / "convergence.csv", index=False, float_format="%.6g")
        (out / "convergence.md").write_text(markdown(table) + "\n")
        (out / "convergence.json").write_text(json.dumps(
            {"scenario": scenario.name, "duration_s": scenario.duration, "orders": orders,
             "msi_reference": ref.summary["msi_final"],
             "reference_wall_time_s": ref.summary["wall_time_s"],
             "rows": rows}, indent=2) + "\n")
        plots.plot_xy(table["step_s"], {
            "lateral acceleration (RMS)": table["lat_acc_rms_err"],
            "head roll (RMS)": table["head_roll_rms_err"],
            "MSI at the end": table["msi_final_err"],
        }, "communication step (s)", "relative error against the reference",
            out / "convergence.png", f"{scenario.name}, {scenario.duration:g} s", loglog=True)
    return table


def markdown(table: pd.DataFrame) -> str:
    lines = ["| step (s) | lat. acc. RMS error | head roll RMS error | MSI error | wall (s) |",
             "|---|---|---|---|---|"]
    for _, r in table.iterrows():
        lines.append(f"| {r['step_s']:g} | {r['lat_acc_rms_err']:.2e} | "
                     f"{r['head_roll_rms_err']:.2e} | {r['msi_final_err']:.2e} | "
                     f"{r['wall_time_s']:.2f} |")
    orders = table.attrs.get("orders", {})
    if orders:
        lines.append("")
        lines.append("Observed order: " + ", ".join(f"{k.removesuffix('_err')} {v:.2f}"
                                                     for k, v in orders.items()))
    return "\n".join(lines)


def bond(scenario: Scenario, fmu_dir: Path, out: Path) -> dict[str, float]:
    """One-way against two-way coupling (seed Fig. 9); writes bond.json and bond.png."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    one, two = run_many([scenario.replace(coupling=c) for c in ("one-way", "two-way")], fmu_dir)
    for result in (one, two):
        if not result.complete:
            raise SimulationError(f"{result.scenario.coupling} ride failed: {result.message}")
    figures = {
        "lat_vel_rms_diff_pct": 100.0 * rms_error(two.df["lat_vel"], one.df["lat_vel"]),
        "roll_rate_rms_diff_pct": 100.0 * rms_error(two.df["roll_rate"], one.df["roll_rate"]),
        "wall_time_ratio": two.summary["wall_time_s"] / one.summary["wall_time_s"],
        "one_way_wall_time_s": one.summary["wall_time_s"],
        "two_way_wall_time_s": two.summary["wall_time_s"],
        "msi_one_way": one.summary["msi_final"],
        "msi_two_way": two.summary["msi_final"],
        "duration_s": scenario.duration,
        "step_s": scenario.step,
    }
    (out / "bond.json").write_text(json.dumps(figures, indent=2) + "\n")
    _plot_bond(one.df, two.df, out / "bond.png", scenario.name)
    return figures


def _plot_bond(one: pd.DataFrame, two: pd.DataFrame, path: Path, name: str) -> Path:
    import matplotlib.pyplot as plt

    keep = one["time"] >= one["time"].iloc[-1] - 20.0
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for ax, column, label, scale in ((axes[0], "lat_vel", "lateral velocity (m/s)", 1.0),
                                     (axes[1], "roll_rate", "roll rate (deg/s)", 180 / math.pi)):
        ax.plot(one["time"][keep], one[column][keep] * scale, label="active bond (one-way)")
        ax.plot(two["time"][keep], two[column][keep] * scale, "--",
                label="normal bond (two-way)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
    axes[0].set_title(f"{name}: vehicle with and without the passenger's reaction (Fig. 9)")
    axes[1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
