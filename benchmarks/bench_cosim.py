"""CASE2-2 for 2 hours at the default communication step through the three FMUs, against the
floor of the design, and the end-to-end ``mscosim run``.

Prints, in one run: the co-simulation's wall time with the share inside each FMU; the same
master loop over do-nothing pythonfmu FMUs with the project's ports (the floor:
benchmarks/floor_fmus.py, built into a temporary folder); their ratio (target <= 1.3 with
numba); and the wall time of ``mscosim run`` in a new process (start-up, JIT cache load,
result writing and plots). Median over ``--repeat`` runs. Whether the physics kernels are
compiled is printed too: run it again with NUMBA_DISABLE_JIT=1 for the interpreted figures.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from orchestrator.build.fmu_build import ensure_fmus
from orchestrator.cosim.master import run_scenario
from orchestrator.inputs.scenario import load

sys.path.insert(0, str(Path(__file__).resolve().parent))
from floor_fmus import build_floor_fmus  # noqa: E402 - the benchmark folder is no package


def _mscosim_run(scenario: str, duration: float, out: Path) -> float:
    """Wall time (s) of ``mscosim run`` in a new process, results written to ``out``."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "orchestrator.cli", "run", scenario, "--duration",
                    repr(duration), "--out", str(out)], check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scenario", default="scenarios/case2-2.toml")
    ap.add_argument("--duration", type=float, default=7200.0)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    from mscosim_slave import jit

    # The summary's import of scipy.signal (3 s here) would otherwise fall on whichever ride
    # runs first; a process pays it once, and the end-to-end figure below includes it.
    from orchestrator.analysis import iso2631  # noqa: F401

    fmu_dir = ensure_fmus()
    scenario = load(args.scenario).replace(duration=args.duration)
    steps = round(args.duration / scenario.step)
    with tempfile.TemporaryDirectory(prefix="mscosim_floor_") as tmp:
        floor_fmus = build_floor_fmus(Path(tmp))
        runs, floors, e2e = [], [], []
        for _ in range(args.repeat):
            runs.append(run_scenario(scenario, fmu_dir, build=False).summary)
            floors.append(run_scenario(scenario, fmus=floor_fmus, build=False).summary)
            e2e.append(_mscosim_run(args.scenario, args.duration, Path(tmp) / "out"))
    wall = statistics.median(r["wall_time_s"] for r in runs)
    floor = statistics.median(r["wall_time_s"] for r in floors)
    load1 = os.getloadavg()[0]
    print(f"{scenario.name}, {args.duration:.0f} s at step {scenario.step} s ({steps} steps), "
          f"median of {args.repeat}; physics kernels "
          f"{'compiled (numba)' if jit.ENABLED else 'interpreted (no numba)'}; "
          f"load average {load1:.1f} on {os.cpu_count()} cores:")
    print(f"  co-simulation    {wall:8.2f} s   ({wall / steps * 1e6:6.1f} us/step, "
          f"{args.duration / wall:6.0f} x real time)")
    roles = [k[len("time_in_"):-2] for k in runs[0] if k.startswith("time_in_")]
    for role in roles:
        t = statistics.median(r[f"time_in_{role}_s"] for r in runs)
        f = statistics.median(r[f"time_in_{role}_s"] for r in floors)
        print(f"    inside {role:<10s}{t:8.2f} s  ({100 * t / wall:4.1f} %; floor FMU {f:6.2f} s)")
    rest = wall - sum(statistics.median(r[f"time_in_{k}_s"] for r in runs) for k in roles)
    print(f"    master and I/O {rest:8.2f} s  ({100 * rest / wall:4.1f} %)")
    print(f"  floor            {floor:8.2f} s   ({floor / steps * 1e6:6.1f} us/step): the same "
          "loop over do-nothing FMUs with these ports (the command source the real one)")
    print(f"  ratio to floor   {wall / floor:8.2f}     (target <= 1.3; "
          "benchmarks/bench_engines.py gives it per method)")
    print(f"  mscosim run      {statistics.median(e2e):8.2f} s   (new process, with result "
          "writing and plots)")
    print(f"  MSI at the end   {runs[0]['msi_final']:8.3f} %")


if __name__ == "__main__":
    main()
