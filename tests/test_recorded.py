"""Recorded drives (docs/recorded.md): the lever arm and the mounting, bad logs, the
vehicle-level replay of the model's own drive, and the motion replay of a rigid-passenger
ride against the ride itself."""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import recorded_synth as rs
from scipy.spatial.transform import Rotation

from orchestrator.cli import main
from orchestrator.cosim.master import run_scenario
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict, load
from orchestrator.recordings.imu_replay import derivative, mounting
from passenger_fmu.seat_motion import seat_specific_force
from recorded_vehicle_fmu.core import (
    OUTPUT_NAMES,
    MotionTable,
    RecordedModel,
    RecordedParams,
    gravity_body,
    transfer,
)

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


# -- rigid body: lever arm, gravity, mounting ------------------------------------------------

def _attitude(t: float) -> Rotation:
    """A body yawing, pitching and rolling at once (earth-from-body)."""
    return Rotation.from_euler("ZYX", [0.4 * math.sin(0.7 * t) + 0.3 * t,
                                       0.05 * math.sin(1.3 * t), 0.08 * math.sin(2.1 * t)])


def _position(t: float) -> np.ndarray:
    return np.array([12.0 * t + math.sin(t), 3.0 * math.cos(0.5 * t), 0.02 * math.sin(3 * t)])


def _body_kinematics(t: float, d: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """(omega, alpha) in body axes by differentiating the attitude numerically."""
    def omega(s: float) -> np.ndarray:
        # omega_b = vee(R^T dR/dt), central differences of the rotation.
        rel = (_attitude(s).inv() * _attitude(s + d)).as_rotvec()
        back = (_attitude(s).inv() * _attitude(s - d)).as_rotvec()
        return (rel - back) / (2 * d)
    return omega(t), (omega(t + d) - omega(t - d)) / (2 * d)


def test_lever_arm_matches_the_second_derivative_of_a_point_on_a_rigid_body() -> None:
    """f_P = f_S + alpha x r + omega x (omega x r), checked against the acceleration of two
    body-fixed points differentiated twice in earth axes (an independent method)."""
    sensor, seat = np.array([0.35, 0.0, 0.25]), np.array([0.1, -0.37, 0.0])
    d = 1e-3
    for t in (0.3, 1.7, 4.2):
        def accel(point: np.ndarray, t: float = t) -> np.ndarray:
            p = [_position(s) + _attitude(s).apply(point) for s in (t - d, t, t + d)]
            return _attitude(t).inv().apply((p[0] - 2 * p[1] + p[2]) / d**2)
        w, alpha = _body_kinematics(t)
        g_b = _attitude(t).inv().apply([0.0, 0.0, 9.81])  # gravity's reaction, body axes
        f_sensor, f_seat = accel(sensor) + g_b, accel(seat) + g_b
        moved = transfer(f_sensor, w, alpha, seat - sensor)
        np.testing.assert_allclose(moved, f_seat, atol=2e-4)
        assert np.abs(f_seat - f_sensor).max() > 0.05  # the lever arm matters here


def test_lever_arm_known_values() -> None:
    # Yawing at 0.5 rad/s, 1 m ahead: centripetal -0.25 m/s^2 in x; yaw acc 2: +2 in y.
    out = transfer(np.zeros(3), np.array([0, 0, 0.5]), np.array([0, 0, 2.0]),
                   np.array([1.0, 0, 0]))
    np.testing.assert_allclose(out, [-0.25, 2.0, 0.0], atol=1e-15)


def test_seat_port_gives_the_passenger_the_measured_specific_force() -> None:
    """Whatever the roll and pitch estimate, the passenger's gravity re-added to the port's
    accelerations returns f_sensor moved to the seat."""
    rng = np.random.default_rng(0)
    row = np.concatenate(([0.0], [0.3, 1.2, 9.7], rng.normal(0, 0.1, 6), [0.04, -0.02, 12.0]))
    p = RecordedParams(sensor_x=0.35, sensor_z=0.25)
    model = RecordedModel(p, MotionTable(np.vstack([row, row + [1.0, *[0.0] * 12]])))
    y = dict(zip(OUTPUT_NAMES, model.outputs(model.initial_state(), np.zeros(4))))
    u = [y[n] for n in ("seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate",
                        "roll_acc", "yaw_rate", "seat_ax", "pitch", "pitch_rate", "pitch_acc")]
    expected = transfer(row[1:4], row[4:7], row[7:10], p.lever_arm)
    np.testing.assert_allclose(seat_specific_force(u, p.gravity), expected, atol=1e-12)
    np.testing.assert_allclose([y["seat_fx"], y["seat_fy"], y["seat_fz"]], expected, atol=1e-12)


def test_mounting_tilt_from_the_rest_mean_undoes_the_tilt(tmp_path: Path) -> None:
    """A sensor rolled 3 deg and pitched -2 deg reads g_b(3, -2) at rest; the estimate
    recovers both angles and turns the reading into (0, 0, g)."""
    t = np.arange(0.0, 3.0, 0.01)
    f = np.tile(gravity_body(math.radians(3.0), math.radians(-2.0), 9.81), (len(t), 1))
    log = pd.DataFrame({"t": t, "ax": f[:, 0], "ay": f[:, 1], "az": f[:, 2], "gx": 0.01,
                        "gy": -0.02, "gz": 0.003})
    log.to_csv(tmp_path / "rest.csv", index=False)
    s = from_dict(_motion_dict("rest.csv", tilt="rest", rest_s=2.0,
                               columns=dict(zip(("acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y",
                                                 "gyro_z"), ("ax", "ay", "az", "gx", "gy",
                                                             "gz")))),
                  source=str(tmp_path / "s.toml"))
    rot, bias, (roll, pitch) = mounting(s.recording, s.recording.log())
    assert (roll, pitch) == pytest.approx((3.0, -2.0), abs=1e-10)
    np.testing.assert_allclose(rot.apply(f[0]), [0.0, 0.0, 9.81], atol=1e-12)
    np.testing.assert_allclose(bias, [0.01, -0.02, 0.003], atol=1e-15)


def test_angular_acceleration_by_savitzky_golay() -> None:
    h = 0.02
    t = np.arange(0.0, 20.0, h)
    w = 0.1 * np.sin(2 * math.pi * 0.5 * t)
    exact = 0.1 * 2 * math.pi * 0.5 * np.cos(2 * math.pi * 0.5 * t)
    assert np.abs(derivative(w, h, 0.1) - exact).max() < 0.01 * np.abs(exact).max()


# -- bad logs --------------------------------------------------------------------------------

IMU_COLUMNS = {"acc_x": "ax", "acc_y": "ay", "acc_z": "az", "gyro_x": "gx", "gyro_y": "gy",
               "gyro_z": "gz"}


def _motion_dict(file: str, **keys: object) -> dict:
    recording = {"file": file, "mode": "motion", "time": "t", "tilt": [0.0, 0.0], "rest_s": 0.0,
                 "columns": IMU_COLUMNS, **keys}
    return {"name": "bad", "step": 0.02, "recording": recording}


def _log(n: int = 200, dt: float = 0.01) -> pd.DataFrame:
    t = np.arange(n) * dt
    return pd.DataFrame({"t": t, "ax": 0.1 * np.sin(t), "ay": 0.2, "az": 9.81, "gx": 0.0,
                         "gy": 0.0, "gz": 0.05})


def _load(tmp_path: Path, log: pd.DataFrame | str, **keys: object):
    path = tmp_path / "log.csv"
    if isinstance(log, str):
        path.write_text(log)
    else:
        log.to_csv(path, index=False, na_rep="")
    return from_dict(_motion_dict("log.csv", **keys), source=str(tmp_path / "s.toml"))


def test_missing_column_is_named_with_its_key(tmp_path: Path) -> None:
    with pytest.raises(UserError, match=r"no column 'gz' \(\[recording.columns\] gyro_z"):
        _load(tmp_path, _log().drop(columns="gz"))


def test_unknown_unit_is_refused(tmp_path: Path) -> None:
    with pytest.raises(UserError, match=r"accel_unit = 'mg' is not a known unit.*'g'"):
        _load(tmp_path, _log(), accel_unit="mg")


def test_time_going_backwards_names_the_line(tmp_path: Path) -> None:
    log = _log()
    log.loc[50, "t"] = 0.3  # after 0.49 s: backwards; data row 51 is line 52 of the file
    with pytest.raises(UserError, match=r"line 52: time goes backwards \(0.3 s after 0.49 s"):
        _load(tmp_path, log)


def test_a_five_second_gap_is_refused_naming_the_rows(tmp_path: Path) -> None:
    log = _log()
    log.loc[100:, "t"] += 5.0
    with pytest.raises(UserError, match=r"column 'ax' \(acc_x\) has a gap of 5.01 s from "
                                        r"line 101 \(t = 0.99 s\) to line 102"):
        _load(tmp_path, log)


def test_an_empty_cell_is_bridged_and_reported(tmp_path: Path,
                                               caplog: pytest.LogCaptureFixture) -> None:
    log = _log()
    log["ay"] = log["ay"].astype(float)
    log.loc[[40, 120], "ay"] = np.nan
    with caplog.at_level(logging.WARNING, logger="mscosim.recording"):
        s = _load(tmp_path, log)
    notes = s.recording.log().notes
    assert any("acc_y (column 'ay'): 2 gaps" in n and "between lines 41 and 43" in n for n in notes)
    assert any("2 gaps" in r.getMessage() for r in caplog.records)
    # Nothing lost: the channel is interpolated across the hole.
    assert s.recording.log().channels["acc_y"].at(np.array([0.4]))[0] == pytest.approx(0.2)


def test_jittering_time_stamps_are_not_counted_as_gaps(tmp_path: Path) -> None:
    """A CAN-like channel whose intervals spread from 5 to 20 ms (median 12.5 ms) has no
    missing sample in that spread; one real dropout of 100 ms is the one gap reported."""
    rng = np.random.default_rng(7)
    steps = rng.uniform(0.005, 0.020, 800)
    steps[400] = 0.100
    log = _log(801)
    log["t"] = np.concatenate(([0.0], np.cumsum(steps)))
    notes = " | ".join(_load(tmp_path, log).recording.log().notes)
    assert "jitter" in notes
    assert "acc_x (column 'ax'): 1 gap (longest 0.1 s" in notes
    assert "between lines 402 and 403" in notes


def test_text_in_a_cell_is_refused_naming_line_and_column(tmp_path: Path) -> None:
    log = _log().astype(object)
    log.loc[7, "gx"] = "abc"
    with pytest.raises(UserError, match=r"line 9, column 'gx': 'abc' is not a finite number"):
        _load(tmp_path, log)


def test_a_hand_wheel_angle_beyond_lock_asks_for_the_ratio(tmp_path: Path) -> None:
    log = _log().assign(v=10.0, swa=np.linspace(0.0, 90.0, 200))
    columns = {**IMU_COLUMNS, "speed": "v", "steering_wheel": "swa"}
    with pytest.raises(UserError, match=r"line 201: the hand-wheel angle 90.0 deg / "
                                        r"steering_ratio = 1 is beyond a road wheel's lock"):
        _load(tmp_path, log, mode="vehicle", steering_ratio=1.0, columns=columns,
              speed_unit="m/s", steering_offset=0.0, can_lag_s=0.0)


def test_motion_replay_refuses_vehicle_model_keys_and_a_longer_duration(
        tmp_path: Path) -> None:
    s = _load(tmp_path, _log())
    assert s.duration == pytest.approx(1.99)  # the log's length
    with pytest.raises(UserError, match=r"duration = 5 s is longer than the recording"):
        s.replace(duration=5.0)
    data = _motion_dict("log.csv")
    data["vehicle"] = {"mu": 0.5, "seat_y": 0.37}
    with pytest.raises(UserError, match=r"\[vehicle\] mu: a motion replay has no vehicle"):
        from_dict(data, source=str(tmp_path / "s.toml"))


def test_duplicates_merged_and_saturation_dropped(tmp_path: Path) -> None:
    log = _log()
    log = pd.concat([log, log.iloc[[30, 31]]]).sort_index(kind="stable").reset_index(drop=True)
    log.loc[100:102, "gz"] = 0.5
    s = _load(tmp_path, log, gyro_range=0.5)
    notes = " | ".join(s.recording.log().notes)
    assert "2 rows with a duplicated time stamp merged" in notes
    assert "gyro_z: 3 samples at the full scale 0.5 (saturated)" in notes
    assert s.recording.log().channels["gyro_z"].value.max() == pytest.approx(0.05)


def test_cli_exits_2_with_the_message_on_a_bad_log(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture) -> None:
    log = _log()
    log.loc[100:, "t"] += 5.0
    log.to_csv(tmp_path / "log.csv", index=False)
    (tmp_path / "s.toml").write_text(
        'name = "bad"\n[recording]\nfile = "log.csv"\nmode = "motion"\ntime = "t"\n'
        'tilt = [0.0, 0.0]\nrest_s = 0.0\n[recording.columns]\n'
        + "".join(f'{k} = "{v}"\n' for k, v in IMU_COLUMNS.items()))
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "gap of 5.01 s" in err and "max_gap_s" in err and "Traceback" not in err


def test_shipped_log_is_repaired_with_counts() -> None:
    s = load(SCENARIOS / "recorded-motion.toml")
    truth = json.loads((SCENARIOS / "recorded" / "drive_truth.json").read_text())
    notes = " | ".join(s.recording.log().notes)
    assert f"{truth['defects']['duplicates']} rows with a duplicated time stamp" in notes
    assert f"acc_z: {truth['defects']['saturated']} samples at the full scale" in notes
    assert "jitter" in notes and "bridged by linear interpolation" in notes
    assert s.duration == pytest.approx(truth["duration_s"], abs=0.01)
    _, bias, tilt = mounting(s.recording, s.recording.log())
    # The accelerometer's bias reads as tilt (0.05 m/s^2 ~ 0.3 deg), the gyro's is removed.
    assert tilt == pytest.approx(truth["sensor_tilt_deg"], abs=0.4)
    np.testing.assert_allclose(np.degrees(bias), [0.3, -0.2, 0.4], atol=0.02)


# -- replays ---------------------------------------------------------------------------------

def _vehicle_replay(folder: Path, ratio: float) -> dict:
    recording = {"file": "log.csv", "mode": "vehicle", "time": "t", "axes": "forward-right-down",
                 "accel_unit": "g", "gyro_unit": "deg/s", "steering_ratio": ratio,
                 # The known calibration: the exact check stays exact (auto: test_recorded_real)
                 "steering_offset": 0.0, "can_lag_s": 0.0, "speed_cutoff_hz": 0.0,
                 "sensor_position": [0.35, 0.0, 0.25], "rest_s": 2.0,
                 "columns": rs.RECORDING_COLUMNS}
    s = from_dict({"name": "replay", "step": 0.02, "output_interval": 0.02,
                   "recording": recording}, source=str(folder / "replay.toml"))
    return run_scenario(s).summary


@pytest.mark.slow  #
def test_vehicle_replay_recovers_the_models_own_yaw_rate(fmu_dir: Path, tmp_path: Path) -> None:
    """The model's own drive (known steering and speed) as a log: the replay gives its yaw
    rate and lateral specific force to rounding; a 10 % steering-ratio error shows."""
    inputs = rs.winding_drive(60.0, 0.02, rest_s=3.0)
    df = rs.drive_model(inputs, tmp_path, fmu_dir)
    log = rs.imu_log(df, rs.Sensor(position=(0.35, 0.0, 0.25)), 15.0, speed=inputs.speed)
    rs.write_log(log, tmp_path / "log.csv")
    exact = _vehicle_replay(tmp_path, 15.0)
    assert exact["replay_yaw_rate_rms"] > 0.05  # rad/s: a winding road
    assert exact["replay_yaw_rate_rms_error"] < 1e-12
    assert exact["replay_lat_acc_rms_error"] < 1e-10
    assert exact["replay_yaw_rate_corr"] == pytest.approx(1.0, abs=1e-12)
    wrong = _vehicle_replay(tmp_path, 16.5)
    # 10 % less road-wheel angle: about 9 % less yaw rate (the tyres are near linear).
    assert wrong["replay_yaw_rate_rms_error"] > 0.05 * wrong["replay_yaw_rate_rms"]
    assert wrong["replay_lat_acc_rms_error"] > 0.05 * wrong["replay_lat_acc_rms"]


@pytest.mark.slow
def test_motion_replay_of_a_rigid_passenger_ride_gives_its_msi(fmu_dir: Path,
                                                               tmp_path: Path) -> None:
    """A ride with the rigid passenger, recorded as an IMU log (sensor 0.6 m ahead, 0.2 m
    left and 0.3 m above the CG, tilted 3 deg / -2 deg, forward-right-down, g and deg/s),
    replayed through RecordedVehicle.fmu: the same MSI within 1 %."""
    common = {"step": 0.02, "output_interval": 0.02,
              "passenger": {"fmu": "PassengerRigid.fmu"}}
    direct = run_scenario(from_dict({
        "name": "direct", "duration": 240.0, **common,
        "steering": {"kind": "sine", "amplitude_deg": 2.5, "frequency_hz": 0.2},
        "speed": {"kind": "sine", "amplitude": 1.0, "frequency_hz": 0.1, "speed_kmh": 50.0}}),
        fmu_dir)
    sensor = rs.Sensor(position=(0.6, 0.2, 0.3), tilt_deg=(3.0, -2.0))
    rs.write_log(rs.imu_log(direct.df, sensor, 15.0), tmp_path / "log.csv")
    replay = run_scenario(from_dict({
        "name": "replay", **common,
        "recording": {"file": "log.csv", "mode": "motion", "time": "t",
                      "axes": "forward-right-down", "accel_unit": "g", "gyro_unit": "deg/s",
                      "sensor_position": [0.6, 0.2, 0.3], "tilt": [3.0, -2.0], "rest_s": 0.0,
                      "gyro_bias": [0.0, 0.0, 0.0], "can_lag_s": 0.0, "speed_cutoff_hz": 0.0,
                      "columns": rs.RECORDING_COLUMNS}}, source=str(tmp_path / "r.toml")),
        fmu_dir)
    assert direct.summary["msi_final"] > 2.0
    assert replay.summary["msi_final"] == pytest.approx(direct.summary["msi_final"], rel=0.01)
    late = direct.df["time"] > 5.0  # after the vehicle's start-up transient
    for column, tol in (("seat_ay", 0.03), ("seat_ax", 0.03), ("head_fy", 0.03)):
        err = np.abs(replay.df[column] - direct.df[column])[late].max()
        assert err < tol, column


@pytest.mark.slow
def test_shipped_motion_replay_gives_the_drives_own_msi(fmu_dir: Path) -> None:
    """The shipped log (noise, bias, tilt, defects) replayed at the 12-DOF passenger's seat:
    the MSI of the ride that made it, within 2 %."""
    truth = json.loads((SCENARIOS / "recorded" / "drive_truth.json").read_text())
    result = run_scenario(SCENARIOS / "recorded-motion.toml", fmu_dir)
    assert result.complete
    assert result.summary["msi_final"] == pytest.approx(truth["msi_final"], rel=0.02)
