"""The shipped road rides, cautious against sporty: tracking, realised comfort, MSI, MSDV.

    python docs/scripts/shipped_rides.py [--workers N] [--out out/shipped_rides]

Runs every ``scenarios/*-cautious.toml``, ``*-sporty.toml`` and ``*-recorded.toml`` ride with
the 12-DOF passenger on the Dask engine and prints the markdown table of docs/results.md
(also written to OUT/shipped_rides.md and .csv).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator.inputs.scenario import load
from orchestrator.studies.sweep_engine import run_many

ROOT = Path(__file__).resolve().parents[2]
SERIES = ("time", "speed", "lat_acc", "long_acc", "station")


def rides() -> list[Path]:
    return sorted(p for p in (ROOT / "scenarios").glob("*.toml")
                  if p.stem.rsplit("-", 1)[-1] in ("cautious", "sporty", "recorded"))


def row(path: Path, result) -> dict[str, object]:
    s, df = result.summary, result.df
    out: dict[str, object] = {"ride": path.stem, "complete": result.complete}
    if not len(df):
        return {**out, "message": result.message}
    t = df["time"].to_numpy()
    out.update({
        "length_km": float(df["station"].iloc[-1]) / 1000.0,
        "duration_min": float(t[-1]) / 60.0,
        "mean_speed_kmh": 3.6 * float(np.mean(df["speed"])),
        "tracking_max_m": s.get("tracking_error_max_m"),
        "tracking_rms_m": s.get("tracking_error_rms_m"),
        "lat_acc_peak": float(np.max(np.abs(df["lat_acc"]))),
        "brake_peak": float(-np.min(df["long_acc"])),
        "accel_peak": float(np.max(df["long_acc"])),
        "msi_final": s.get("msi_final"),
        "msdv_y": s.get("msdv_y"),
        "msdv_x": s.get("msdv_x"),
        "msdv_z": s.get("msdv_z"),
    })
    return out


def markdown(table: pd.DataFrame) -> str:
    heads = {"ride": "ride", "length_km": "km", "duration_min": "min",
             "mean_speed_kmh": "mean km/h", "tracking_max_m": "track. max (m)",
             "tracking_rms_m": "track. rms (m)", "lat_acc_peak": "peak a_y (m/s²)",
             "brake_peak": "peak braking (m/s²)", "accel_peak": "peak accel. (m/s²)",
             "msi_final": "MSI end (%)", "msdv_y": "MSDV_y (m/s^1.5)",
             "msdv_x": "MSDV_x (m/s^1.5)", "msdv_z": "MSDV_z (m/s^1.5)"}
    cols = [c for c in heads if c in table]
    lines = ["| " + " | ".join(heads[c] for c in cols) + " |", "|" + "---|" * len(cols)]
    for _, r in table.iterrows():
        lines.append("| " + " | ".join(
            f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int)
    ap.add_argument("--out", default="out/shipped_rides")
    args = ap.parse_args()
    paths = rides()
    scenarios = [load(p) for p in paths]
    results = run_many(scenarios, ROOT / "fmus", args.workers, series=SERIES)
    table = pd.DataFrame([row(p, r) for p, r in zip(paths, results)])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "shipped_rides.csv", index=False)
    text = markdown(table)
    (out / "shipped_rides.md").write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
