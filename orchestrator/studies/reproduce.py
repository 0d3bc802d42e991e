"""The seed paper's results reproduced: Table 1 / Fig. 15 and the Zamzuri validation."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator.analysis import plots
from orchestrator.cosim.master import Result, run_scenario
from orchestrator.exports.results import write_result
from orchestrator.inputs.scenario import Scenario, load

SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"
TABLE1 = ("CASE1-1", "CASE1-2", "CASE1-3", "CASE1-4", "CASE2-1", "CASE2-2", "CASE2-3")
#: Head-roll amplitude Zamzuri et al. (2018) observed (deg), as the seed quotes it.
ZAMZURI_HEAD_ROLL_DEG = 15.0
_KEEP = ("time", "steer", "lat_acc", "roll", "head_roll", "msi")


def scenario_path(name: str, scenario_dir: Path | None = None) -> Path:
    """The shipped scenario file of a case name (``CASE2-2`` -> scenarios/case2-2.toml)."""
    base = scenario_dir or (Path.cwd() / "scenarios" if (Path.cwd() / "scenarios").is_dir()
                            else SCENARIO_DIR)
    return base / f"{name.lower()}.toml"


def run_cases(scenarios: list[Scenario], fmu_dir: Path, workers: int | None = None,
              scheduler: str | None = None) -> list[Result]:
    """Run independent cases on the sweep engine (Dask; FMUs built once, up front), keeping
    only the columns the reproductions plot; a failed case is an incomplete Result."""
    from orchestrator.studies.sweep_engine import run_many

    return run_many(scenarios, fmu_dir, workers, scheduler, series=_KEEP)


def table1(out: Path, fmu_dir: Path, duration: float | None = None,
           step: float | None = None, workers: int | None = None,
           scheduler: str | None = None) -> pd.DataFrame:
    """Run the seven Table 1 cases and write table1.csv/.md and the Fig. 15 plots."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scenarios = []
    for name in TABLE1:
        s = load(scenario_path(name))
        changes = {k: v for k, v in (("duration", duration), ("step", step)) if v}
        if step and s.output_interval < step:
            changes["output_interval"] = step
        scenarios.append(s.replace(**changes) if changes else s)
    results = run_cases(scenarios, fmu_dir, workers, scheduler)
    rows = []
    for s, r in zip(scenarios, results):
        rows.append({
            "case": s.name,
            "speed_kmh": round(s.vehicle.get("initial_speed", 50 / 3.6) * 3.6, 6),
            "steer_amplitude_deg": s.steering.amplitude_deg,
            "frequency_hz": s.steering.frequency_hz,
            "msi_120min": r.summary.get("msi_120min", math.nan),
            "msi_60min": r.summary.get("msi_60min", math.nan),
            "msi_30min": r.summary.get("msi_30min", math.nan),
            "msi_final": r.summary.get("msi_final", math.nan),
            "simulated_s": r.summary.get("simulated_s", 0.0),
            "lat_acc_amplitude": r.summary.get("lat_acc_amplitude", math.nan),
            "head_roll_amplitude_deg": r.summary.get("head_roll_amplitude_deg", math.nan),
            "wall_time_s": r.summary["wall_time_s"],
            "complete": r.complete,
        })
    table = pd.DataFrame(rows)
    table.to_csv(out / "table1.csv", index=False, float_format="%.6g")
    (out / "table1.md").write_text(_markdown(table) + "\n")
    by_name = {s.name: r for s, r in zip(scenarios, results)}
    ran = [n for n in TABLE1 if len(by_name[n].df)]  # a failed case has no rows to plot
    group_a = [n for n in ran if n.startswith("CASE1")]
    group_b = [n for n in ran if n.startswith("CASE2")]
    plots.plot_msi_curves({f"{n} ({by_name[n].scenario.steering.amplitude_deg:g}°)":
                           by_name[n].df for n in group_a}, out / "fig15a_msi_amplitude.png",
                          "MSI, 50 km/h, 0.3 Hz, various steering amplitudes")
    plots.plot_msi_curves({f"{n} ({table.set_index('case').loc[n, 'speed_kmh']:g} km/h)":
                           by_name[n].df for n in group_b}, out / "fig15b_msi_speed.png",
                          "MSI, 5°, 0.3 Hz, various speeds")
    key = "msi_120min" if table["msi_120min"].notna().all() else "msi_final"
    ta, tb = table.set_index("case").loc[group_a], table.set_index("case").loc[group_b]
    plots.plot_xy(ta["steer_amplitude_deg"], {key: ta[key]}, "steering amplitude (deg)",
                  f"{key} (%)", out / "msi_vs_amplitude.png", "50 km/h, 0.3 Hz")
    plots.plot_xy(tb["speed_kmh"], {key: tb[key]}, "speed (km/h)", f"{key} (%)",
                  out / "msi_vs_speed.png", "5°, 0.3 Hz")
    return table


def _markdown(table: pd.DataFrame) -> str:
    cols = ["case", "speed_kmh", "steer_amplitude_deg", "lat_acc_amplitude",
            "head_roll_amplitude_deg", "msi_30min", "msi_60min", "msi_120min"]
    head = ("| case | speed (km/h) | steering (deg) | lat. acc. amplitude (m/s²) | "
            "head roll amplitude (deg) | MSI 30 min (%) | MSI 60 min (%) | MSI 120 min (%) |")
    lines = [head, "|" + "---|" * len(cols)]
    for _, r in table.iterrows():
        cells = [str(r["case"])] + [("—" if pd.isna(r[c]) else f"{r[c]:.3g}") for c in cols[1:]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def zamzuri(out: Path, fmu_dir: Path, duration: float | None = None) -> Result:
    """Calibrate the steering to 3 m/s^2 at 0.21 Hz and 30 km/h, co-simulate, plot, summarise."""
    out = Path(out)
    s = load(scenario_path("zamzuri"))
    if duration:
        s = s.replace(duration=duration)
    result = run_scenario(s, fmu_dir)
    write_result(result, out)
    summary = dict(result.summary)
    summary.update({
        "scenario": s.name,
        "target_lat_acc_amplitude": s.steering.target_lat_acc,
        "calibrated_steer_amplitude_deg": result.scenario.steering.amplitude_deg,
        "paper_head_roll_amplitude_deg": ZAMZURI_HEAD_ROLL_DEG,
        "head_roll_vs_paper_ratio": summary.get("head_roll_amplitude_deg", math.nan)
        / ZAMZURI_HEAD_ROLL_DEG,
    })
    (out / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    _plot_zamzuri(result, out / "fig10_11_zamzuri.png", s.steering.target_lat_acc)
    result.summary = summary
    return result


def _plot_zamzuri(result: Result, path: Path, target: float) -> Path:
    import matplotlib.pyplot as plt

    df = result.df
    df = df[df["time"] >= df["time"].iloc[-1] - 30.0]
    t = df["time"].to_numpy() - df["time"].iloc[0]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    a1.plot(t, df["lat_acc"], label="simulated (CG)")
    if "seat_ay" in df:
        a1.plot(t, df["seat_ay"], lw=0.8, alpha=0.7, label="simulated (seat)")
    for y in (target, -target):
        a1.axhline(y, ls="--", color="k", lw=0.8)
    a1.set_ylabel("lateral acc. (m/s²)")
    a1.set_title("(a) lateral acceleration; dashed: Zamzuri et al. 2018 amplitude")
    a1.legend(loc="upper right")
    a2.plot(t, np.degrees(df["head_roll"]), label="head roll (to gravity)")
    if "head_roll_rel" in df:
        a2.plot(t, np.degrees(df["head_roll_rel"]), lw=0.8, label="head roll (to vehicle)")
    for y in (ZAMZURI_HEAD_ROLL_DEG, -ZAMZURI_HEAD_ROLL_DEG):
        a2.axhline(y, ls="--", color="k", lw=0.8)
    a2.set_ylabel("head roll (deg)")
    a2.set_xlabel("time (s), last 30 s of the ride")
    a2.set_title("(b) head roll; dashed: ±15° observed by Zamzuri et al. 2018")
    a2.legend(loc="upper right")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
