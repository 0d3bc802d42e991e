"""Two hours of 100 Hz head motion through SVC.fmu with FMPy: wall time and real-time factor.

Target (issue 12): <= 10 s, where the issue-time SVC.fmu took 18 s on the machine that
measured it. Machines differ, so this prints, in one run and through the same driver
(orchestrator.analysis.head_motion.drive_fmu):

- SVC.fmu (median of ``--repeat`` runs);
- the floor: a do-nothing FMU with the SVC's ports (benchmarks/floor_fmus.py), what FMPy and
  pythonfmu cost per step on this machine before any physics;
- with ``--baseline FMU``, another SVC.fmu, e.g. the issue-time one, and the speed-up over it:
  the like-for-like reading of the target is a speed-up of at least 18 / 10 = 1.8. Build it
  from that commit: ``git worktree add ../base ccd5543 && cd ../base && python -m
  orchestrator.cli build`` gives ``../base/fmus/SVC.fmu``;
- the core stepped directly (no FMI) on the same input, over ``--core-duration`` s.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from orchestrator.analysis.head_motion import SVC_INPUTS, drive_fmu
from orchestrator.build.fmu_build import ensure_fmus
from svc_fmu import IN1
from svc_fmu.integrator import SVCStepper

sys.path.insert(0, str(Path(__file__).resolve().parent))
from floor_fmus import build_floor_fmus  # noqa: E402 - the benchmark folder is no package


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


def _timed(fmu: Path, t: np.ndarray, inputs: dict[str, np.ndarray],
           outputs: tuple[str, ...]) -> tuple[float, object]:
    t0 = time.perf_counter()
    df = drive_fmu(fmu, t, inputs, outputs)
    return time.perf_counter() - t0, df


def _core_time(u: np.ndarray, t: np.ndarray, n: int) -> tuple[float, float]:
    """Wall time of ``n`` steps of the core alone and its MSI at the end."""
    st = SVCStepper(IN1)
    x = st.initial_state()
    t0 = time.perf_counter()
    for k in range(n):
        x = st.step(x, u[k], u[k + 1], t[k + 1] - t[k])
    return time.perf_counter() - t0, float(x[22])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=7200.0, help="s of head motion")
    ap.add_argument("--rate", type=float, default=100.0, help="samples per second")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", type=Path, help="another SVC.fmu to compare with")
    ap.add_argument("--core-duration", type=float, default=600.0,
                    help="s of head motion for the core-alone figure")
    args = ap.parse_args()
    from mscosim_slave import jit

    fmu = ensure_fmus(identifiers=["SVC"]) / "SVC.fmu"
    t, u = head_motion(args.duration, args.rate)
    inputs = {n: u[:, i] for i, n in enumerate(SVC_INPUTS)}
    steps = len(t) - 1
    with tempfile.TemporaryDirectory(prefix="mscosim_floor_") as tmp:
        floor_fmu = build_floor_fmus(Path(tmp))["svc"]
        runs, floors, bases = [], [], []
        for _ in range(args.repeat):
            wall, df = _timed(fmu, t, inputs, ("msi", "conflict"))
            runs.append(wall)
            floors.append(_timed(floor_fmu, t, inputs, ("msi", "conflict"))[0])
            if args.baseline:
                wall_b, df_b = _timed(args.baseline, t, inputs, ("msi", "conflict"))
                bases.append(wall_b)
    n_core = min(steps, int(round(args.core_duration * args.rate)))
    core, msi_core = _core_time(u, t, n_core)
    wall, floor = statistics.median(runs), statistics.median(floors)
    print(f"SVC.fmu, {args.duration:.0f} s of {args.rate:.0f} Hz head motion ({steps} steps), "
          f"median of {args.repeat}; kernels "
          f"{'compiled (numba)' if jit.ENABLED else 'interpreted (no numba)'}:")
    print(f"  wall time        {wall:8.2f} s   (target <= 10 s; {args.duration / wall:.0f} x "
          f"real time; {wall / steps * 1e6:.1f} us/step)")
    own = (wall - floor) / steps * 1e6
    print(f"  floor            {floor:8.2f} s   (do-nothing FMU with these ports, "
          f"{floor / steps * 1e6:.1f} us/step; the SVC's own cost {own:.1f} us/step)")
    if bases:
        base = statistics.median(bases)
        print(f"  baseline         {base:8.2f} s   ({args.baseline}); speed-up "
              f"{base / wall:.2f} (target >= 1.8 like for like); MSI at the end "
              f"{df_b['msi'].iloc[-1]:.3f} %")
    print(f"  core alone       {core / n_core * 1e6:8.1f} us/step over {n_core} steps "
          f"(MSI there {msi_core:.3f} %)")
    print(f"  MSI at the end   {df['msi'].iloc[-1]:8.3f} %")


if __name__ == "__main__":
    main()
