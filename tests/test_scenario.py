"""Scenario files: steering signals, the table input, cross-field checks."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from orchestrator.cosim.master import run_scenario
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import Steering, from_dict, load

T = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 3.0])


def test_sine_step_and_ramp_signals():
    sine = Steering(kind="sine", amplitude_deg=5.0, frequency_hz=0.25, start_s=1.0).signal()
    np.testing.assert_allclose(sine(T), np.radians(5.0) * np.where(
        T >= 1.0, np.sin(2 * np.pi * 0.25 * (T - 1.0)), 0.0), rtol=1e-15)
    step = Steering(kind="step", amplitude_deg=-2.0, start_s=1.0).signal()
    np.testing.assert_array_equal(step(T), np.radians(-2.0) * (T >= 1.0))
    ramp = Steering(kind="ramp", rate_deg_s=2.0, max_deg=3.0, start_s=0.5).signal()
    np.testing.assert_allclose(ramp(T), np.radians([0, 0, 1, 2, 3, 3]), rtol=1e-15)


def test_table_steering_in_degrees_or_radians(tmp_path):
    pd.DataFrame({"time": [0.0, 1.0, 2.0], "steer": [0.0, 2.0, -2.0]}).to_csv(
        tmp_path / "deg.csv", index=False)
    pd.DataFrame({"time": [0.0, 1.0], "steer [rad]": [0.0, 0.1]}).to_csv(
        tmp_path / "rad.csv", index=False)
    deg = Steering(kind="table", file="deg.csv").signal(tmp_path)
    np.testing.assert_allclose(deg(np.array([0.5, 1.5, 9.0])), np.radians([1.0, 0.0, -2.0]))
    rad = Steering(kind="table", file="rad.csv").signal(tmp_path)
    assert rad(np.array([0.5]))[0] == pytest.approx(0.05)


def test_recorded_steering_reproduces_the_sine_it_was_sampled_from(tmp_path, fmu_dir):
    sine = load("scenarios/case2-2.toml").replace(duration=10.0)
    t = np.arange(201) * 0.05
    steer = sine.steering.signal()(t)
    pd.DataFrame({"time": t, "steer [rad]": steer}).to_csv(tmp_path / "rec.csv", index=False,
                                                           float_format="%.17g")
    (tmp_path / "rec.toml").write_text(
        'name = "recorded"\nduration = 10.0\n[vehicle]\nspeed_kmh = 50.0\n'
        '[steering]\nkind = "table"\nfile = "rec.csv"\n')
    a = run_scenario(sine, fmu_dir).df
    b = run_scenario(tmp_path / "rec.toml", fmu_dir).df
    np.testing.assert_allclose(b["head_roll"], a["head_roll"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(b["msi"], a["msi"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("data, message", [
    ({"vehicle": {"initial_speed": 10.0, "speed_kmh": 36.0}},
     "both initial_speed and speed_kmh"),
    ({"steering": {"amplitude_deg": 90.0}}, "hand-wheel angle"),
    ({"steering": {"kind": "table"}}, "steering.file is required"),
    ({"steering": {"kind": "table", "file": "nowhere.csv"}}, "nowhere.csv does not exist"),
    ({"steering": {"kind": "zigzag"}}, "must be one of sine"),
    ({"steering": {"kind": "lat_acc_sine", "frequency_hz": 0.2}}, "target_lat_acc > 0"),
    ({"coupling": "both"}, "coupling = 'both' must be one of"),
    ({"svc": {"parameter_set": "IN2"}}, "IN2"),
    ({"svc": {"parameters": {"tau": -1.0}}}, "tau"),
    ({"passenger": {"fmu": "model.zip"}}, "must be the path of an .fmu"),
    ({"vehicle": {"wheelbase": 2.7}}, r"unknown key \[vehicle\] 'wheelbase'"),
    ({"duration": "long"}, "duration must be a number"),
])
def test_mistakes_are_named(data, message):
    with pytest.raises(UserError, match=message):
        from_dict({"name": "x", "duration": 5.0, **data})


def test_lat_acc_sine_is_solved_on_the_vehicle_core(fmu_dir):
    s = from_dict({"name": "z", "duration": 30.0, "vehicle": {"speed_kmh": 30.0},
                   "steering": {"kind": "lat_acc_sine", "target_lat_acc": 2.0,
                                "frequency_hz": 0.21}})
    result = run_scenario(s, fmu_dir)
    assert result.summary["lat_acc_amplitude"] == pytest.approx(2.0, abs=0.05)
    assert 0 < result.scenario.steering.amplitude_deg < 10
    assert math.isclose(result.summary["steer_amplitude_deg"],
                        result.scenario.steering.amplitude_deg, rel_tol=1e-3)
