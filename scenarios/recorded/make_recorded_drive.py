"""Make the synthetic recorded drive scenarios/recorded/drive.csv (docs/recorded.md).

The model drives itself with known steering and speed (tests/recorded_synth.py
.winding_drive: 5 s standing, up to 50 km/h, winding road, back to standing), and its motion
is written as a 100 Hz log: an IMU at the centre console (0.35 m ahead of the CG, 0.25 m
above it) mounted with 2 deg roll and -3 deg pitch, with bias and white noise, in
forward-right-down axes, g and deg/s; the CAN speed (km/h) and hand-wheel angle (deg,
steering ratio 15) at 10 Hz. Then a real log's defects, all repairable (recorded_synth
.add_defects). The ride's own MSI (12-DOF passenger) goes into drive_truth.json, the answer a
motion replay should give.

    python scenarios/recorded/make_recorded_drive.py
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
# The generator of test data lives with the tests, not in the installed package.
sys.path.insert(0, str(HERE.parents[1] / "tests"))
import recorded_synth as rs  # noqa: E402

DURATION_S, STEP_S, STEERING_RATIO = 120.0, 0.01, 15.0
SENSOR = rs.Sensor(position=(0.35, 0.0, 0.25), tilt_deg=(2.0, -3.0),
                   accel_bias=(0.05, -0.03, 0.02),
                   gyro_bias=tuple(math.radians(b) for b in (0.3, -0.2, 0.4)),
                   accel_noise=0.05, gyro_noise=math.radians(0.1))
"""Bias and noise of a consumer-grade MEMS IMU (about 0.05 m/s^2 and 0.1 deg/s rms at 100
Hz, biases of tenths of a deg/s)."""


def main() -> None:
    inputs = rs.winding_drive(DURATION_S, STEP_S, rest_s=5.0)
    with tempfile.TemporaryDirectory() as tmp:
        df = rs.drive_model(inputs, Path(tmp))
    log = rs.imu_log(df, SENSOR, STEERING_RATIO, seed=2)
    for column, digits in (("ax_g", 5), ("ay_g", 5), ("az_g", 5), ("gx_dps", 3),
                           ("gy_dps", 3), ("gz_dps", 3), ("v_kmh", 2), ("swa_deg", 2),
                           ("t", 4)):
        log[column] = log[column].round(digits)  # a logger's resolution, and a small file
    log, defects = rs.add_defects(log, seed=3)
    path = rs.write_log(log, HERE / "drive.csv", digits=10)
    truth = {"msi_final": float(df["msi"].iloc[-1]), "duration_s": DURATION_S,
             "steering_ratio": STEERING_RATIO, "sensor_position_m": SENSOR.position,
             "sensor_tilt_deg": SENSOR.tilt_deg, "defects": defects,
             "yaw_rate_rms": float((df["yaw_rate"] ** 2).mean() ** 0.5)}
    (HERE / "drive_truth.json").write_text(json.dumps(truth, indent=2) + "\n")
    print(f"wrote {path} ({len(log)} rows) and {HERE / 'drive_truth.json'}")


if __name__ == "__main__":
    main()
