"""docs/vehicle_case2-2.png: Vehicle.fmu's response to the CASE2-2 steering (50 km/h, 5°,
0.3 Hz): steering, lateral acceleration, yaw rate, roll angle against time, and the path.

Run from the repository root: ``python docs/scripts/vehicle_response.py``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from orchestrator.analysis.head_motion import drive_fmu  # noqa: E402
from orchestrator.build.fmu_build import ensure_fmus  # noqa: E402


def main(out: Path = Path("docs/vehicle_case2-2.png")) -> None:
    fmu = ensure_fmus(identifiers=["Vehicle"]) / "Vehicle.fmu"
    h, duration = 0.01, 20.0
    t = np.arange(int(round(duration / h)) + 1) * h
    steer = np.radians(5.0) * np.sin(2 * np.pi * 0.3 * t)
    df = drive_fmu(fmu, t, {"steer": steer}, ("lat_acc", "yaw_rate", "roll", "x", "y"),
                   {"initial_speed": 50 / 3.6})
    fig = plt.figure(figsize=(10, 7))
    grid = fig.add_gridspec(4, 2, width_ratios=(1.6, 1))
    panels = ((np.degrees(steer), "steer (deg)"), (df["lat_acc"], "lat. acc. (m/s²)"),
              (np.degrees(df["yaw_rate"]), "yaw rate (deg/s)"),
              (np.degrees(df["roll"]), "roll (deg)"))
    for i, (y, label) in enumerate(panels):
        ax = fig.add_subplot(grid[i, 0])
        ax.plot(t, y)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if i == 3:
            ax.set_xlabel("time (s)")
    ax = fig.add_subplot(grid[:, 1])
    ax.plot(df["x"], df["y"])
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    ax.set_title("path")
    ax.grid(True, alpha=0.3)
    fig.suptitle("Vehicle.fmu, CASE2-2 steering: 50 km/h, 5° road-wheel sine at 0.3 Hz")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
