"""Figures of docs/recorded.md: vehicle-level replay of the model's own drive (exact, 10 %
steering-ratio error, CAN speed instead of the commanded one), the shipped log's replays, and
the motion replay of a rigid-passenger ride against the ride.

    python docs/scripts/recorded_figures.py      # about 3 minutes
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from orchestrator.cosim.master import run_scenario
from orchestrator.inputs.scenario import from_dict

ROOT = Path(__file__).resolve().parents[2]
# The generator of test data lives with the tests, not in the installed package.
sys.path.insert(0, str(ROOT / "tests"))
import recorded_synth as rs  # noqa: E402

CHANNELS = ("yaw_rate", "lat_acc", "roll_rate", "long_acc")


#: The calibration of the model's own drives, known exactly: the figures show the replay, not
#: the estimators (tests/test_recorded_real.py checks those).
KNOWN = {"steering_offset": 0.0, "can_lag_s": 0.0, "speed_cutoff_hz": 0.0}


def _row(label: str, s: dict) -> str:
    cells = [f"{s[f'replay_{c}_raw_corr']:.7f} / {s[f'replay_{c}_raw_rms_error']:.3g}"
             for c in CHANNELS]
    return f"| {label} | " + " | ".join(cells) + " |"


def vehicle_replays(folder: Path) -> list[str]:
    inputs = rs.winding_drive(60.0, 0.02, rest_s=3.0)
    df = rs.drive_model(inputs, folder)
    sensor = rs.Sensor(position=(0.35, 0.0, 0.25))
    rows = []
    for label, ratio, speed in (("commanded speed, ratio exact", 15.0, inputs.speed),
                                ("commanded speed, ratio +10 %", 16.5, inputs.speed),
                                ("the car's own speed (CAN), ratio exact", 15.0, None)):
        rs.write_log(rs.imu_log(df, sensor, 15.0, speed=speed), folder / "log.csv")
        s = from_dict({"name": "replay", "step": 0.02, "output_interval": 0.02, "recording": {
            "file": "log.csv", "mode": "vehicle", "time": "t", "axes": "forward-right-down",
            "accel_unit": "g", "gyro_unit": "deg/s", "steering_ratio": ratio,
            "sensor_position": list(sensor.position), "rest_s": 2.0, **KNOWN,
            "columns": rs.RECORDING_COLUMNS}}, source=str(folder / "r.toml"))
        rows.append(_row(label, run_scenario(s).summary))
    shipped = run_scenario(ROOT / "scenarios" / "recorded-vehicle.toml").summary
    rows.append(_row("shipped log (noise, bias, tilt, defects)", shipped))
    return rows


def motion_replays(folder: Path) -> list[str]:
    common = {"step": 0.02, "output_interval": 0.02, "passenger": {"fmu": "PassengerRigid.fmu"}}
    direct = run_scenario(from_dict({
        "name": "direct", "duration": 240.0, **common,
        "steering": {"kind": "sine", "amplitude_deg": 2.5, "frequency_hz": 0.2},
        "speed": {"kind": "sine", "amplitude": 1.0, "frequency_hz": 0.1, "speed_kmh": 50.0}}))
    rs.write_log(rs.imu_log(direct.df, rs.Sensor(position=(0.6, 0.2, 0.3),
                                                 tilt_deg=(3.0, -2.0)), 15.0),
                 folder / "log.csv")
    replay = run_scenario(from_dict({"name": "replay", **common, "recording": {
        "file": "log.csv", "mode": "motion", "time": "t", "axes": "forward-right-down",
        "accel_unit": "g", "gyro_unit": "deg/s", "sensor_position": [0.6, 0.2, 0.3],
        "tilt": [3.0, -2.0], "rest_s": 0.0, "gyro_bias": [0.0, 0.0, 0.0],
        "columns": rs.RECORDING_COLUMNS}},
        source=str(folder / "r.toml")))
    late = direct.df["time"] > 5.0
    errs = {c: float(np.abs(replay.df[c] - direct.df[c])[late].max())
            for c in ("seat_ay", "seat_ax", "head_fy", "roll", "pitch")}
    a, b = direct.summary["msi_final"], replay.summary["msi_final"]
    truth = json.loads((ROOT / "scenarios" / "recorded" / "drive_truth.json").read_text())
    shipped = run_scenario(ROOT / "scenarios" / "recorded-motion.toml").summary["msi_final"]
    return [
        f"rigid passenger, 240 s: MSI direct {a:.4f} %, replay {b:.4f} % "
        f"({(b - a) / a:+.2e} relative)",
        "max errors after 5 s: " + ", ".join(
            f"{c} {v * (57.29578 if c in ('roll', 'pitch') else 1):.3g}"
            f"{' deg' if c in ('roll', 'pitch') else ' m/s2'}" for c, v in errs.items()),
        f"shipped log, 12-DOF passenger, 120 s: MSI of the ride {truth['msi_final']:.4f} %, "
        f"replay {shipped:.4f} % ({(shipped - truth['msi_final']) / truth['msi_final']:+.2e})",
    ]


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        print("| replay | " + " | ".join(f"{c}: corr / RMS error" for c in CHANNELS) + " |")
        print("|---|" + "---|" * len(CHANNELS))
        for line in vehicle_replays(Path(tmp) / "v"):
            print(line)
        for line in motion_replays(Path(tmp) / "m"):
            print(line)


if __name__ == "__main__":
    main()
