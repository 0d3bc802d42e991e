"""The sweep engine's scaling and overhead: 8 rides of CASE2-2 for 10 minutes each, on one
Dask worker and on two, in one run.

Prints the throughput ratio (target >= 1.8x on a 2-core machine) and the engine's overhead
on one worker: total wall time of the sweep against the sum of the rides' own wall times
(target <= 5 %). The total includes starting the local cluster, the version check, shipping
the FMUs and writing the rows (not the report plots); the rides' times are measured on the
workers.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from orchestrator.build.fmu_build import ensure_fmus
from orchestrator.studies.sweep import run_sweep

SCENARIO = Path(__file__).resolve().parent.parent / "scenarios" / "case2-2.toml"


def sweep_file(folder: Path, rides: int, duration: float) -> Path:
    path = folder / "bench.toml"
    amplitudes = ", ".join(f"{2.0 + 0.5 * i!r}" for i in range(rides))
    path.write_text(f'scenario = "{SCENARIO}"\n[overrides]\nduration = {duration!r}\n'
                    f'[axes]\n"steering.amplitude_deg" = [{amplitudes}]\n'
                    "[results]\nseries = []\n")
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rides", type=int, default=8)
    ap.add_argument("--duration", type=float, default=600.0, help="ride length (s)")
    args = ap.parse_args()
    fmu_dir = ensure_fmus()
    walls, sums = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        path = sweep_file(Path(tmp), args.rides, args.duration)
        for n in (1, 2):
            t0 = time.perf_counter()
            run = run_sweep(path, Path(tmp) / f"out{n}", workers=n, fmu_dir=fmu_dir,
                            say=lambda _: None, report=False)
            walls[n] = time.perf_counter() - t0
            assert (run.table["status"] == "ok").all(), run.table["message"].tolist()
            sums[n] = float(run.table["wall_time_s"].sum())
    print(f"{args.rides} rides of CASE2-2, {args.duration:g} s each:")
    for n in (1, 2):
        print(f"  {n} worker(s): {walls[n]:7.1f} s wall, rides {sums[n]:7.1f} s, "
              f"{args.rides / walls[n] * 3600:6.0f} rides/h")
    print(f"  throughput ratio 2 / 1 workers  {walls[1] / walls[2]:.2f} x   (target >= 1.8)")
    print(f"  engine overhead on 1 worker     {(walls[1] / sums[1] - 1) * 100:.1f} %   "
          "(target <= 5 %)")


if __name__ == "__main__":
    main()
