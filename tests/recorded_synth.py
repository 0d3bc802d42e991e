"""Synthetic recorded drives made by the model itself: known steering and speed drive
Vehicle.fmu, and its motion is written as the log an IMU and the CAN bus would have given
(scenarios/recorded/make_recorded_drive.py, the tests of docs/recorded.md).

Nothing here is a measurement: the log is the model's own motion, so a replay of it has a
known answer (the model's own yaw rate, the ride's own MSI).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from orchestrator.recordings.recorded_log import STANDARD_GRAVITY

LOG_COLUMNS = ("t", "v_kmh", "swa_deg", "ax_g", "ay_g", "az_g", "gx_dps", "gy_dps", "gz_dps")
"""Columns of a synthetic log: time (s), CAN speed (km/h), hand-wheel angle (deg, positive
left), IMU specific force (g) and rate (deg/s), axes forward-right-down."""
RECORDING_COLUMNS = {"speed": "v_kmh", "steering_wheel": "swa_deg", "acc_x": "ax_g",
                     "acc_y": "ay_g", "acc_z": "az_g", "gyro_x": "gx_dps", "gyro_y": "gy_dps",
                     "gyro_z": "gz_dps"}
"""The [recording.columns] table of a synthetic log."""


@dataclass(frozen=True)
class DriveInputs:
    """Known inputs on a grid: time (s), road-wheel angle (rad), speed (m/s)."""

    time: np.ndarray
    steer: np.ndarray
    speed: np.ndarray


def winding_drive(duration: float, h: float, rest_s: float = 5.0,
                  cruise_kmh: float = 50.0) -> DriveInputs:
    """Standing for rest_s, a 10 s cosine ramp up to cruise_kmh with a slow +-8 km/h swell
    (0.02 Hz), winding steering (2 deg at 0.12 Hz plus 1 deg at 0.31 Hz, faded in with the
    speed), and a 10 s cosine ramp down to standing for the last rest_s + 10 s."""
    t = np.arange(int(round(duration / h)) + 1) * h
    ramp_up = np.clip((t - rest_s) / 10.0, 0.0, 1.0)
    ramp_down = np.clip((duration - rest_s - t) / 10.0, 0.0, 1.0)
    level = 0.5 * (1 - np.cos(math.pi * np.minimum(ramp_up, ramp_down)))
    swell = 8.0 * np.sin(2 * math.pi * 0.02 * (t - rest_s))
    speed = level * (cruise_kmh + swell * level) / 3.6
    wave = (math.radians(2.0) * np.sin(2 * math.pi * 0.12 * t)
            + math.radians(1.0) * np.sin(2 * math.pi * 0.31 * t + 1.0))
    return DriveInputs(t, wave * level, speed)


def drive_model(inputs: DriveInputs, folder: Path, fmu_dir: Path | None = None,
                extra: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """Run Vehicle.fmu (with the scenario's default passenger and SVC) on the inputs, one
    output row per grid step; the tables go into ``folder``."""
    from orchestrator.cosim.master import run_scenario

    folder.mkdir(parents=True, exist_ok=True)
    h = float(inputs.time[1] - inputs.time[0])
    pd.DataFrame({"time": inputs.time, "steer [rad]": inputs.steer}).to_csv(
        folder / "steer.csv", index=False, float_format="%.17g")
    pd.DataFrame({"time [s]": inputs.time, "speed [m/s]": inputs.speed}).to_csv(
        folder / "speed.csv", index=False, float_format="%.17g")
    scenario = {"name": "synthetic-drive", "duration": float(inputs.time[-1]), "step": h,
                "output_interval": h, "steering": {"kind": "table", "file": "steer.csv"},
                "speed": {"kind": "table", "file": "speed.csv"}, **(extra or {})}
    from orchestrator.inputs.scenario import from_dict

    result = run_scenario(from_dict(scenario, source=str(folder / "synthetic.toml")), fmu_dir)
    if not result.complete:
        raise RuntimeError(result.message)
    return result.df


@dataclass(frozen=True)
class Sensor:
    """How the synthetic IMU sits and errs (SI units; angles in deg)."""

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """m from the CG, vehicle axes."""
    tilt_deg: tuple[float, float] = (0.0, 0.0)
    """Mounting roll and pitch (deg), the body's sign conventions."""
    accel_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """m/s^2, sensor axes (forward-left-up)."""
    gyro_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """rad/s, sensor axes."""
    accel_noise: float = 0.0
    """m/s^2, standard deviation of white noise."""
    gyro_noise: float = 0.0
    """rad/s."""


def imu_log(df: pd.DataFrame, sensor: Sensor, steering_ratio: float, gravity: float = 9.81,
            speed: np.ndarray | None = None, seed: int = 0) -> pd.DataFrame:
    """The log (LOG_COLUMNS) of a model ride: the IMU reading at the sensor, tilted, biased
    and noisy, in forward-right-down axes, g and deg/s; the hand-wheel angle; the speed
    (``speed`` in m/s where given, else the model's)."""
    from scipy.spatial.transform import Rotation

    from orchestrator.recordings.imu_replay import model_at_sensor

    f, w = model_at_sensor(df, np.asarray(sensor.position), gravity)
    # The sensor reads the body's vectors in its own, tilted axes: R^-1 of the replay's R.
    rot = Rotation.from_euler("ZYX", [0.0, *np.radians(sensor.tilt_deg)[::-1]])
    rng = np.random.default_rng(seed)
    f = rot.inv().apply(f) + sensor.accel_bias + sensor.accel_noise * rng.standard_normal(f.shape)
    w = rot.inv().apply(w) + sensor.gyro_bias + sensor.gyro_noise * rng.standard_normal(w.shape)
    flip = np.array([1.0, -1.0, -1.0])  # forward-left-up -> forward-right-down
    f, w = f * flip / STANDARD_GRAVITY, np.degrees(w * flip)
    col = "steer" if "steer" in df else "vehicle.steer"
    return pd.DataFrame({
        "t": df["time"].to_numpy(),
        "v_kmh": (df["speed"].to_numpy() if speed is None else speed) * 3.6,
        "swa_deg": np.degrees(df[col].to_numpy()) * steering_ratio,
        "ax_g": f[:, 0], "ay_g": f[:, 1], "az_g": f[:, 2],
        "gx_dps": w[:, 0], "gy_dps": w[:, 1], "gz_dps": w[:, 2],
    })


def add_defects(log: pd.DataFrame, seed: int = 1, can_every: int = 10,
                saturate_g: float = 2.0) -> tuple[pd.DataFrame, dict[str, int]]:
    """A real log's defects, all repairable: the CAN speed and steering only every
    ``can_every`` rows (their own rate), time-stamp jitter (0.5 ms), five duplicated rows, a
    dropout of 0.3 s, two isolated empty IMU cells, and a pothole: a 1.5 g vertical spike
    clipped at the accelerometer's full scale ``saturate_g``. Returns the log and what was
    done (counts)."""
    rng = np.random.default_rng(seed)
    log = log.copy()
    n = len(log)
    dt = float(log["t"].iloc[1] - log["t"].iloc[0])
    keep_can = np.arange(n) % can_every == 0
    log.loc[~keep_can, ["v_kmh", "swa_deg"]] = np.nan
    log["t"] = log["t"] + rng.uniform(-0.25, 0.25, n) * min(dt, 0.002)
    spike = n // 2 + np.arange(3)
    # z down: an upward jolt reads more negative, clipped at the full scale.
    log.loc[spike, "az_g"] = np.maximum(log.loc[spike, "az_g"] - 1.5, -saturate_g)
    holes = rng.choice(np.arange(n // 4, 3 * n // 4), 2, replace=False)
    log.loc[holes[0], "ay_g"] = np.nan
    log.loc[holes[1], "gz_dps"] = np.nan
    start = int(0.7 * n)
    dropout = np.arange(start, start + int(round(0.3 / dt)))
    log = log.drop(index=dropout)
    dups = np.sort(rng.choice(np.arange(n // 10, n // 5), 5, replace=False))
    log = pd.concat([log, log.loc[dups]]).sort_index(kind="stable").reset_index(drop=True)
    return log, {"duplicates": 5, "dropout_rows": len(dropout), "empty_cells": 2,
                 "saturated": 3, "can_every": can_every}


def write_log(log: pd.DataFrame, path: Path, digits: int = 17) -> Path:
    """The log as CSV; empty cells where a channel has no sample."""
    path.parent.mkdir(parents=True, exist_ok=True)
    log.to_csv(path, index=False, float_format=f"%.{digits}g", na_rep="")
    return path
