"""CASE2-2 for 2 hours at the default communication step through the three FMUs.

Prints wall time, real-time factor and the share of the time spent inside each FMU (set +
step + get), median over ``--repeat`` runs. Targets (issue 5): <= 60 s first, 7.2 s
(1000x real time) as the product goal.
"""

from __future__ import annotations

import argparse
import statistics

from orchestrator.build.fmu_build import ensure_fmus
from orchestrator.cosim.master import run_scenario
from orchestrator.inputs.scenario import load


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scenario", default="scenarios/case2-2.toml")
    ap.add_argument("--duration", type=float, default=7200.0)
    ap.add_argument("--step", type=float, help="communication step (default: the scenario's)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    fmu_dir = ensure_fmus()
    scenario = load(args.scenario).replace(duration=args.duration)
    if args.step:
        scenario = scenario.replace(step=args.step,
                                    output_interval=max(args.step, scenario.output_interval))
    runs = [run_scenario(scenario, fmu_dir, build=False).summary
            for _ in range(args.repeat)]
    wall = statistics.median(r["wall_time_s"] for r in runs)
    steps = round(args.duration / scenario.step)
    print(f"{scenario.name}, {args.duration:.0f} s at step {scenario.step} s ({steps} steps), "
          f"median of {args.repeat}:")
    print(f"  wall time        {wall:8.2f} s   (first target <= 60 s, goal 7.2 s)")
    print(f"  real-time factor {args.duration / wall:8.0f} x")
    print(f"  per step         {wall / steps * 1e6:8.1f} us")
    for role in ("vehicle", "passenger", "svc"):
        t = statistics.median(r[f"time_in_{role}_s"] for r in runs)
        print(f"  inside {role:<10s}{t:8.2f} s  ({100 * t / wall:4.1f} %)")
    rest = wall - sum(statistics.median(r[f"time_in_{k}_s"] for r in runs)
                      for k in ("vehicle", "passenger", "svc"))
    print(f"  master and I/O   {rest:8.2f} s  ({100 * rest / wall:4.1f} %)")
    print(f"  MSI at 2 h       {runs[0].get('msi_120min', runs[0]['msi_final']):8.3f} %")


if __name__ == "__main__":
    main()
