"""Screenshots of the report pages of the shipped rides (docs/results.md, "Reports").

    python docs/scripts/report_screenshots.py [--out out/report_docs]

Runs, with ``--report``: the country-sporty ride; the passive car, the active anti-roll bar
and the tilting seat on the same road (``mscosim compare``); a Sobol' sensitivity sweep of
speed and steering amplitude on CASE2-2 (10-minute rides); the tilting seat's compensation
tuned by optuna. Then opens each report in headless Chromium (Playwright), zooms the ride's
panels to the minute where its MSI grows fastest, and writes docs/report_*.png.
"""

from __future__ import annotations

import argparse
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator.reports.browser import ARGS, chromium

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
SCENARIOS = ROOT / "scenarios"

SWEEP = f"""scenario = "{(SCENARIOS / 'case2-2.toml').as_posix()}"
[overrides]
duration = 600.0
[axes]
"vehicle.speed_kmh" = {{ start = 30.0, stop = 70.0 }}
"steering.amplitude_deg" = {{ start = 2.0, stop = 8.0 }}
[design]
kind = "sobol-sensitivity"
samples = 16
seed = 1
metric = "msi_final"
[results]
series = ["time", "msi", "conflict", "head_roll", "lat_acc"]
"""


def mscosim(*args: str) -> None:
    subprocess.run(["mscosim", *args], check=True, cwd=ROOT)


def make(out: Path) -> dict[str, Path]:
    ride, compare = out / "ride", out / "compare"
    sweep, study = out / "sweep", out / "optimize"
    mscosim("run", str(SCENARIOS / "country-sporty.toml"), "--out", str(ride), "--report")
    mscosim("compare", *(str(SCENARIOS / "controllers" / f"country-sporty-{n}.toml")
                         for n in ("passive", "active-roll", "tilt-0.8")),
            "--out", str(compare), "--report")
    (out / "sweep.toml").write_text(SWEEP)
    mscosim("sweep", str(out / "sweep.toml"), "--out", str(sweep), "--report")
    mscosim("optimize", str(SCENARIOS / "controllers" / "case2-2-tilt-0.5.toml"),
            "--controller", "TiltingSeatController.fmu", "--vary", "compensation=0.2:1.2",
            "--trials", "12", "--duration", "600", "--out", str(study), "--report")
    return {"ride": ride, "compare": compare, "sweep": sweep, "optimize": study}


def fastest_minute(ride: Path) -> tuple[float, float]:
    df = pd.read_parquet(ride / "timeseries.parquet", columns=["time", "msi"])
    t, msi = df["time"].to_numpy(), df["msi"].to_numpy()
    growth = np.interp(t + 60.0, t, msi) - msi
    start = float(t[int(np.argmax(growth[t + 60.0 <= t[-1]]))])
    scale = 60.0 if t[-1] > 600.0 else 1.0  # the panels' axis is in minutes past 10 minutes
    return start / scale, (start + 60.0) / scale


def shoot(folders: dict[str, Path]) -> list[Path]:
    from playwright.sync_api import sync_playwright

    shots = [("ride", "#panels", "report_ride.png"), ("ride", "#route-map", "report_map.png"),
             ("compare", "#overlay", "report_compare.png"),
             ("sweep", "#parallel", "report_sweep.png"),
             ("sweep", "#sensitivity", "report_sensitivity.png"),
             ("optimize", "#history", "report_optimize.png")]
    written = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium(), args=list(ARGS))
        for kind, selector, name in shots:
            page = browser.new_page(viewport={"width": 1100, "height": 900})
            page.goto((folders[kind] / "report.html").as_uri())
            page.wait_for_load_state("load")
            if kind == "ride":
                lo, hi = fastest_minute(folders["ride"])
                page.evaluate(f"Plotly.relayout('panels', {{'xaxis.range': [{lo}, {hi}]}})")
                page.wait_for_timeout(500)
            path = DOCS / name
            page.locator(selector).screenshot(path=str(path))
            written.append(path)
            page.close()
        browser.close()
    return written


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "report_docs")
    ap.add_argument("--reuse", action="store_true", help="shoot the reports already in --out")
    args = ap.parse_args()
    if chromium() is None:
        raise SystemExit("needs Chromium: apt install chromium (or set MSCOSIM_CHROMIUM)")
    folders = ({k: args.out / k for k in ("ride", "compare", "sweep", "optimize")}
               if args.reuse else make(args.out))
    for path in shoot(folders):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
