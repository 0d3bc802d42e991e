"""Recorded drives from production cars (docs/recorded.md, "Logs from production cars"): the
real comma2k19 log replayed as it comes, the estimators (speed smoothing, CAN lag, gyro bias,
tilt, hand-wheel offset, steering ratio) against known values, and their refusals.

Tolerances. The synthetic log (scenarios/recorded/drive.csv) is the model's own drive, so its
truth is known (drive_truth.json, recorded_synth): what separates an estimate from it is
stated at each check: the estimator's standard error (block method, 3 SE: 99.7 % for a
normal error), the log's known imperfections (its accelerometer bias reads as tilt), or the
estimator's own simplification (the single-track model in the steering fit). The real log's
figures are checked against the issue's bounds with the measured values in the docstrings;
numerics differ across machines by rounding only (tests/series_compare.py), far below them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tomllib

from orchestrator.cosim.master import run_scenario
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict, load
from orchestrator.recordings import estimates as est

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
REAL = SCENARIOS / "recorded" / "comma2k19" / "drive.csv"


# -- the real log -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def real_vehicle(fmu_dir: Path) -> dict:
    result = run_scenario(SCENARIOS / "comma2k19-vehicle.toml", fmu_dir)
    assert result.complete
    return result.summary


def test_real_log_replays_in_vehicle_mode_as_it_comes(real_vehicle: dict) -> None:
    """Only rest_s = 0, axes and units given. Measured: yaw rate raw correlation 0.762, RMS
    error 0.0029 rad/s (recorded RMS 0.0054); below 2 Hz 0.905 and 0.0016 rad/s."""
    s = real_vehicle
    assert s["replay_yaw_rate_raw_rms_error"] <= 0.0035
    assert s["replay_yaw_rate_raw_corr"] >= 0.7
    assert s["replay_yaw_rate_corr"] > s["replay_yaw_rate_raw_corr"]
    assert s["replay_yaw_rate_rms_error"] < s["replay_yaw_rate_raw_rms_error"]
    for name in ("roll_rate", "lat_acc", "long_acc"):
        for key in ("corr", "rms_error", "rms", "raw_corr", "raw_rms_error", "raw_rms"):
            assert math.isfinite(s[f"replay_{name}_{key}"])


def test_real_log_estimates_are_in_the_summary(real_vehicle: dict) -> None:
    s = real_vehicle
    for value, se, method in (("steering_ratio", "steering_ratio_se", "steering_ratio_method"),
                              ("steering_offset_deg", "steering_offset_se_deg",
                               "steering_offset_method")):
        assert s[f"recording_{method}"] == "auto"
        assert math.isfinite(s[f"recording_{value}"]) and s[f"recording_{se}"] > 0
    assert 8.0 <= s["recording_steering_ratio"] <= 30.0
    assert s["recording_tilt_method"] == "auto"
    assert all(se > 0 for se in s["recording_tilt_se_deg"])
    assert abs(s["recording_can_lag_s"]) < 0.5 and s["recording_can_lag_corr"] > 0.5
    assert s["recording_gyro_bias_method"] == ["auto"] * 3
    # The CAN speed's noise (0.05 m/s) is what the smoothing removes, mostly.
    assert 0.01 < s["recording_speed_smoothing_rms_m_s"] < 0.1


def test_real_log_gyro_bias_agrees_with_androids(real_vehicle: dict) -> None:
    """Android's own bias estimate (gyro_bias, [forward, right, down]) against ours from the
    drive, within 2 standard errors (95 %) on each axis. Measured differences 0.034, 0.014,
    0.142 deg/s for standard errors 0.021, 0.104, 0.182 deg/s."""
    android = pd.read_csv(REAL, comment="#")[["android_gyro_bias_x", "android_gyro_bias_y",
                                               "android_gyro_bias_z"]].dropna().mean()
    theirs = np.degrees(android.to_numpy() * [1.0, -1.0, -1.0])  # vehicle-axis signs
    ours = np.array(real_vehicle["recording_gyro_bias_deg_s"])
    se = np.array(real_vehicle["recording_gyro_bias_se_deg_s"])
    assert np.all(np.abs(ours - theirs) <= 2.0 * se), (ours, theirs, se)


def test_real_log_motion_mode_gives_an_msi(fmu_dir: Path) -> None:
    """Measured: 0.0255 % after the minute."""
    result = run_scenario(SCENARIOS / "comma2k19-motion.toml", fmu_dir)
    assert result.complete
    assert math.isfinite(result.summary["msi_final"]) and result.summary["msi_final"] > 0


def test_real_log_without_smoothing_is_refused_by_the_friction_check() -> None:
    """The issue's failure: the PCHIP through the raw CAN speed asks for tens of m/s^2."""
    with pytest.raises(UserError, match=r"friction limit"):
        _real("vehicle", speed_cutoff_hz=0.0)


def _real(mode: str, **keys: object):
    data = tomllib.loads((SCENARIOS / f"comma2k19-{mode}.toml").read_text())
    data["recording"].update(keys)
    return from_dict(data, source=str(SCENARIOS / f"comma2k19-{mode}.toml"))


# -- the estimators on the synthetic log ---------------------------------------------------------

def _synthetic(tmp_path: Path, log: pd.DataFrame | None = None, **keys: object):
    """scenarios/recorded-vehicle.toml with its stated calibration left to the estimates."""
    data = tomllib.loads((SCENARIOS / "recorded-vehicle.toml").read_text())
    rec = data["recording"]
    for key in ("steering_offset", "can_lag_s", "speed_cutoff_hz", "tilt"):
        rec.pop(key)
    source = SCENARIOS / "recorded-vehicle.toml"
    if log is not None:
        log.to_csv(tmp_path / "log.csv", index=False, na_rep="")
        rec["file"], source = "log.csv", tmp_path / "s.toml"
    rec.update(keys)
    return from_dict(data, source=str(source))


def _shifted(lag: float, add_deg: float = 0.0) -> pd.DataFrame:
    """The synthetic log with its CAN rows stamped ``lag`` s late and ``add_deg`` deg added
    to the hand-wheel angle (a sensor offset: the car drives straight at add_deg)."""
    df = pd.read_csv(SCENARIOS / "recorded" / "drive.csv", comment="#")
    can = df[["t", "v_kmh", "swa_deg"]].dropna().copy()
    can["t"] += lag
    can["swa_deg"] += add_deg
    out = pd.concat([df.drop(columns=["v_kmh", "swa_deg"]), can]).sort_values("t",
                                                                             kind="stable")
    return out[(out["t"] >= 0.0) & (out["t"] <= df["t"].max())]


def _summary(scenario) -> dict:
    return scenario.recording.calibration().summary()


def test_synthetic_log_without_rest_recovers_tilt_bias_ratio_offset_lag(tmp_path: Path) -> None:
    """All estimated from the drive (rest_s = 0): the truth is ratio 15, offset 0, lag 0,
    tilt 2/-3 deg and gyro bias 0.3/-0.2/0.4 deg/s (drive_truth.json, recorded_synth).
    Measured: ratio 15.076 +- 0.011, offset -0.12 +- 0.10 deg, lag -0.005 s, tilt
    1.77 +- 0.10 / -3.20 +- 0.02 deg, bias 0.294/-0.200/0.367 +- 0.067/0.020/0.025 deg/s."""
    s = _summary(_synthetic(tmp_path, steering_ratio="auto", rest_s=0.0))
    # The single-track model has no load transfer or roll: its yaw gain differs from the
    # four-wheel model's by 0.5 % here, far above the fit's 0.08 % standard error; 1 %.
    assert s["recording_steering_ratio"] == pytest.approx(15.0, rel=0.01)
    assert abs(s["recording_steering_offset_deg"]) <= 3 * s["recording_steering_offset_se_deg"]
    # Half the estimate grid's 0.02 s step: the parabola's resolution on 10 Hz CAN samples.
    assert abs(s["recording_can_lag_s"]) < 0.01
    # The accelerometer's bias (0.05, -0.03 m/s^2) reads as tilt: 0.29 and 0.18 deg.
    for est_deg, true_deg, se, bias_deg in zip(
            (s["recording_tilt_roll_deg"], s["recording_tilt_pitch_deg"]), (2.0, -3.0),
            s["recording_tilt_se_deg"], (0.29, 0.18)):
        assert abs(est_deg - true_deg) <= bias_deg + 3 * se
    for b, true, se in zip(s["recording_gyro_bias_deg_s"], (0.3, -0.2, 0.4),
                           s["recording_gyro_bias_se_deg_s"]):
        assert abs(b - true) <= 3 * se


@pytest.mark.parametrize("lag", [0.12, -0.2])
def test_a_known_can_lag_and_offset_are_recovered(tmp_path: Path, lag: float) -> None:
    """CAN rows stamped 0.12 s late (or 0.2 s early), 2 deg added to the hand wheel.
    Measured: 0.116 and -0.202 s (the unshifted log gives -0.005 s), offset 1.976 +- 0.021 deg."""
    s = _summary(_synthetic(tmp_path, _shifted(lag, 2.0)))
    assert s["recording_can_lag_s"] == pytest.approx(lag, abs=0.01)
    assert abs(s["recording_steering_offset_deg"] - 2.0) <= 3 * s[
        "recording_steering_offset_se_deg"] + 0.03  # + the unshifted log's -0.02 deg


def test_the_lag_is_applied_to_steering_and_speed(tmp_path: Path) -> None:
    """With the estimated lag the shifted log's steering is the original's, within the
    lag's 0.01 s tolerance times the steering's rate."""
    base = _synthetic(tmp_path, steering_offset=0.0, can_lag_s=0.0)
    t = np.arange(5.0, 100.0, 0.02)
    ref = base.steering.signal()(t)
    late = _synthetic(tmp_path, _shifted(0.12), steering_offset=0.0)
    rate = np.abs(np.gradient(ref, t)).max()
    assert np.abs(late.steering.signal()(t) - ref).max() < 0.01 * rate + 1e-4
    v0, v1 = base.speed.reference().speed(t), late.speed.reference().speed(t)
    assert np.abs(v1 - v0).max() < 0.05  # m/s: 0.01 s of the drive's 2 m/s^2 at most


def test_smoothing_gain_is_one_half_at_the_cutoff() -> None:
    """The smoothing spline's gain 1/(1 + (f/f_c)^4) on irregular time stamps: 1/2 at f_c,
    0.996 at f_c/4 (within 3 %: the sum-to-integral approximation of irregular samples)."""
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.002, 0.02, 20000))
    for f, gain in ((0.5, 0.5), (0.125, 1.0 / (1.0 + 0.25 ** 4))):
        y = np.sin(2 * math.pi * f * t)
        s = est.smoother(t, y, 0.5)(t)
        mid = (t > 20) & (t < t[-1] - 20)
        amp = np.sqrt(2 * np.mean(s[mid] ** 2))
        assert amp == pytest.approx(gain, rel=0.03)


def test_steering_fit_recovers_a_known_ratio_on_the_single_track_model() -> None:
    """The least squares is exact on its own model: yaw rate of the single-track model for
    (wheel - 1.5 deg) / 17 plus a 0.02 rad/s bias, at a speed from 10 to 30 m/s."""
    from vehicle_fmu.params import VehicleParams

    h = 0.02
    t = np.arange(0.0, 60.0, h)
    u = 20.0 + 10.0 * np.sin(2 * math.pi * t / 60.0)
    wheel = np.radians(20.0 * np.sin(2 * math.pi * 0.2 * t) + 10.0 * np.sin(0.7 * t))
    model = est.SingleTrack.of(VehicleParams())
    both = est.yaw_response(model, u, np.column_stack([wheel, np.ones(len(t))]), h)
    gyro = 0.02 + (both[:, 0] - math.radians(1.5) * both[:, 1]) / 17.0
    c = est.least_squares(gyro, np.column_stack([np.ones(len(t)), both]), np.ones(len(t), bool))
    assert 1.0 / c[1] == pytest.approx(17.0, rel=1e-9)
    assert -c[2] / c[1] == pytest.approx(math.radians(1.5), rel=1e-9)
    assert c[0] == pytest.approx(0.02, rel=1e-9)


def test_cross_lag_recovers_a_sub_step_lag() -> None:
    h = 0.02
    t = np.arange(0.0, 60.0, h)
    rng = np.random.default_rng(2)
    x = est.lowpass(rng.normal(size=len(t)), h, 1.0)
    late = np.interp(t - 0.137, t, x)  # 0.137 s behind
    assert est.peak(est.cross_lag(x, late, h, 0.5), h).lag == pytest.approx(0.137, abs=0.005)


# -- refusals --------------------------------------------------------------------------------

@pytest.mark.parametrize(("keys", "message"), [
    ({"speed_cutoff_hz": 60.0}, r"speed_cutoff_hz = 60 Hz is at or above the speed channel's "
                                r"Nyquist"),
    ({"speed_cutoff_hz": -1.0}, r"speed_cutoff_hz = -1.0 must be >= 0"),
    ({"compare_cutoff_hz": 0.0}, r"compare_cutoff_hz must be > 0"),
    ({"compare_cutoff_hz": 30.0}, r"compare_cutoff_hz = 30 Hz is at or above the output rows'"),
    ({"can_lag_s": 0.8}, r"can_lag_s = 0.8 s is beyond \+-0.5 s"),
    ({"can_lag_s": "late"}, r"can_lag_s must be \"auto\" or a finite number"),
    ({"steering_ratio": "fit"}, r"steering_ratio must be \"auto\" or a finite number"),
    ({"steering_ratio": 0.0}, r"steering_ratio must be > 0"),
    ({"tilt": "rest"}, r"tilt = \"rest\" cannot be estimated with rest_s = 0"),
    ({"gyro_bias": "rest"}, r"gyro_bias = \"rest\" needs rest_s > 0"),
    ({"gyro_bias": [1.0, 2.0]}, r"gyro_bias must be a list of 3 numbers"),
    ({"angle_unit": "rad"}, r"steering_ratio: the fit .* gives .*outside 8-30"),
    ({"axes": "forward-left-up", "can_lag_s": 0.0, "steering_ratio": 15.0,
      "steering_offset": 0.0}, r"tilt: the drive's mean specific force gives a roll of"),
])
def test_bad_calibration_keys_are_refused(keys: dict, message: str) -> None:
    with pytest.raises(UserError, match=message):
        _real("vehicle", **keys)


def test_an_offset_beyond_plausible_is_refused(tmp_path: Path) -> None:
    with pytest.raises(UserError, match=r"steering_offset: the fit gives 30.* beyond \+-15"):
        _synthetic(tmp_path, _shifted(0.0, 30.0), can_lag_s=0.0)


def test_a_lag_at_the_window_edge_is_refused(tmp_path: Path) -> None:
    with pytest.raises(UserError, match=r"can_lag_s: the cross-correlation .* peaks at the "
                                        r"edge of \+-0.5 s"):
        _synthetic(tmp_path, _shifted(0.9), max_gap_s=1.0)


def test_a_drive_without_speed_or_steering_change_cannot_give_the_lag(tmp_path: Path) -> None:
    t = np.arange(0.0, 30.0, 0.01)
    rng = np.random.default_rng(3)
    log = pd.DataFrame({"t": t, "v": 20.0, "swa": 0.0, "ax": rng.normal(0, 0.05, len(t)),
                        "ay": rng.normal(0, 0.05, len(t)), "az": 9.81, "gx": 0.0, "gy": 0.0,
                        "gz": rng.normal(0, 0.002, len(t))})
    log.to_csv(tmp_path / "log.csv", index=False)
    columns = {"speed": "v", "steering_wheel": "swa", "acc_x": "ax", "acc_y": "ay",
               "acc_z": "az", "gyro_x": "gx", "gyro_y": "gy", "gyro_z": "gz"}
    with pytest.raises(UserError, match=r"can_lag_s: cannot be estimated"):
        from_dict({"name": "flat", "step": 0.02, "recording": {
            "file": "log.csv", "mode": "vehicle", "time": "t", "speed_unit": "m/s",
            "rest_s": 0.0, "columns": columns}}, source=str(tmp_path / "s.toml"))


def test_steering_ratio_stays_required_without_an_imu(tmp_path: Path) -> None:
    t = np.arange(0.0, 10.0, 0.1)
    pd.DataFrame({"t": t, "v": 10.0, "swa": 5.0 * np.sin(t)}).to_csv(tmp_path / "log.csv",
                                                                    index=False)
    with pytest.raises(UserError, match=r"steering_ratio is required for mode = 'vehicle' "
                                        r"without an IMU"):
        from_dict({"name": "no-imu", "step": 0.02, "recording": {
            "file": "log.csv", "mode": "vehicle", "time": "t", "speed_unit": "m/s",
            "columns": {"speed": "v", "steering_wheel": "swa"}}}, source=str(tmp_path / "s.toml"))


def test_the_shipped_synthetic_scenarios_state_the_known_calibration() -> None:
    """The exact checks stay exact: no estimate enters the shipped synthetic replays."""
    s = _summary(load(SCENARIOS / "recorded-vehicle.toml"))
    assert s["recording_steering_ratio_method"] == "given"
    assert s["recording_steering_offset_method"] == "given"
    assert s["recording_can_lag_method"] == "given" and s["recording_can_lag_s"] == 0.0
    assert s["recording_speed_smoothing_rms_m_s"] == 0.0
    assert s["recording_tilt_method"] == "rest"
