"""Two hours of 100 Hz head motion through SVC.fmu with FMPy: wall time and real-time factor.

Target (issue 2): <= 10 s on the project's 2-core machine. Prints the median of ``--repeat``
runs and, for comparison, the core called directly (no FMI) on the same input.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from orchestrator.analysis.head_motion import SVC_INPUTS, drive_fmu
from orchestrator.build.fmu_build import ensure_fmus
from svc_fmu import IN1
from svc_fmu.integrator import SVCStepper


def head_motion(duration: float, rate: float) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(int(round(duration * rate)) + 1) / rate
    w = 2 * np.pi * 0.3
    u = np.zeros((len(t), 6))
    roll = 0.1 * np.sin(w * t - 0.5)
    u[:, 1] = 3.0 * np.sin(w * t) + 9.81 * np.sin(roll)
    u[:, 2] = 9.81 * np.cos(roll)
    u[:, 3] = 0.1 * w * np.cos(w * t - 0.5)
    u[:, 5] = 0.2 * np.sin(w * t)
    return t, u


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=7200.0, help="s of head motion")
    ap.add_argument("--rate", type=float, default=100.0, help="samples per second")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    fmu = ensure_fmus(identifiers=["SVC"]) / "SVC.fmu"
    t, u = head_motion(args.duration, args.rate)
    inputs = {n: u[:, i] for i, n in enumerate(SVC_INPUTS)}
    fmu_times, core_times = [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        df = drive_fmu(fmu, t, inputs, ("msi", "conflict"))
        fmu_times.append(time.perf_counter() - t0)
        st = SVCStepper(IN1)
        x = st.initial_state()
        t0 = time.perf_counter()
        for k in range(len(t) - 1):
            x = st.step(x, u[k], u[k + 1], t[k + 1] - t[k])
        core_times.append(time.perf_counter() - t0)
    wall, core = statistics.median(fmu_times), statistics.median(core_times)
    steps = len(t) - 1
    print(f"SVC.fmu, {args.duration:.0f} s of {args.rate:.0f} Hz head motion ({steps} steps), "
          f"median of {args.repeat}:")
    print(f"  wall time        {wall:8.2f} s   (target <= 10 s)")
    print(f"  real-time factor {args.duration / wall:8.0f} x")
    print(f"  per step         {wall / steps * 1e6:8.1f} us  (core alone "
          f"{core / steps * 1e6:.1f} us, FMI + master share {100 * (1 - core / wall):.0f} %)")
    print(f"  MSI at the end   {df['msi'].iloc[-1]:8.3f} %  (core: {x[22]:.3f} %)")


if __name__ == "__main__":
    main()
