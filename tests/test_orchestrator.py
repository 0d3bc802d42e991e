"""The co-simulation master: end to end, Gauss-Seidel ordering, the paper's results, errors."""

from __future__ import annotations

import json
import math
import re
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pandas as pd
import pytest
from processes import wait_for_output

from orchestrator.cli import main
from orchestrator.cosim import connections
from orchestrator.cosim.master import JACOBI, run_scenario
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict, load
from orchestrator.studies import reproduce

CASE22 = "scenarios/case2-2.toml"


@pytest.fixture(scope="module")
def short_ride(fmu_dir):
    return run_scenario(load(CASE22).replace(duration=240.0), fmu_dir)


def port_variables() -> set[str]:
    # The driver plays only in rides on a [route] (tests/test_driver.py), the controller and
    # the view are optional (docs/controllers.md, docs/vision.md): a ride without them lacks
    # their ports.
    return {name for r, role in connections.ROLE_PORTS.items()
            if r not in ("driver", "controller", "view")
            for name, causality, _ in role if causality == "output"}


def test_short_ride_records_every_port_variable(short_ride):
    df = short_ride.df
    assert short_ride.complete
    assert port_variables() <= set(df.columns)
    assert len(df) == 2401 and df["time"].iloc[-1] == pytest.approx(240.0)
    assert np.isfinite(df.to_numpy()).all()


def test_msi_is_positive_and_rises_over_the_first_minutes(short_ride):
    msi = short_ride.df["msi"].to_numpy()
    assert msi.min() >= 0.0
    assert np.all(np.diff(msi) >= -1e-12)
    assert msi[-1] > 0.1


def test_the_chain_carries_the_signal(short_ride):
    s = short_ride.summary
    # docs/results.md, Table 1 (CASE2-2, given to three digits): the steady sine response of
    # the second half of the ride is the same over 4 minutes as over 2 hours.
    assert s["lat_acc_amplitude"] == pytest.approx(4.94, abs=0.005)
    assert s["head_roll_amplitude_deg"] == pytest.approx(26.7, abs=0.05)
    assert s["head_roll_amplitude_deg"] > 3 * s["roll_amplitude_deg"]


def test_gauss_seidel_feeds_the_new_values_and_jacobi_lags_one_step(fmu_dir):
    s = load(CASE22).replace(duration=2.0, step=0.02, output_interval=0.02)
    gs = run_scenario(s, fmu_dir, record_inputs=True).df
    jac = run_scenario(s, fmu_dir, record_inputs=True, method=JACOBI).df
    for name in ("seat_ay", "roll", "yaw_rate"):
        np.testing.assert_array_equal(gs[f"passenger.in.{name}"], gs[name])
        np.testing.assert_array_equal(jac[f"passenger.in.{name}"].iloc[1:],
                                      jac[name].iloc[:-1])
        assert np.abs(jac[f"passenger.in.{name}"] - jac[name]).max() > 0


def test_two_runs_are_bit_identical(fmu_dir):
    s = load(CASE22).replace(duration=20.0)
    a, b = run_scenario(s, fmu_dir).df, run_scenario(s, fmu_dir).df
    assert a.equals(b)


@pytest.mark.slow  # seven rides on the Dask engine (~13 s)
def test_table1_trends_on_shortened_rides(tmp_path, fmu_dir):
    table = reproduce.table1(tmp_path, fmu_dir, duration=300.0).set_index("case")
    msi = table["msi_final"]
    assert msi["CASE1-1"] < msi["CASE1-2"] < msi["CASE1-3"] < msi["CASE1-4"]
    assert msi["CASE2-1"] < msi["CASE2-2"] < msi["CASE2-3"]
    assert table["complete"].all()
    for name in ("table1.csv", "table1.md", "fig15a_msi_amplitude.png", "fig15b_msi_speed.png",
                 "msi_vs_amplitude.png", "msi_vs_speed.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert list(pd.read_csv(tmp_path / "table1.csv").columns)[:1] == ["case"]


def test_zamzuri_validation(tmp_path, fmu_dir):
    result = reproduce.zamzuri(tmp_path, fmu_dir, duration=60.0)
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["lat_acc_amplitude"] == pytest.approx(3.0, abs=0.1)
    assert 10.0 <= s["head_roll_amplitude_deg"] <= 20.0
    assert result.scenario.steering.amplitude_deg == pytest.approx(
        s["calibrated_steer_amplitude_deg"])
    assert (tmp_path / "fig10_11_zamzuri.png").stat().st_size > 10_000


def test_run_command_writes_its_files(tmp_path, capsys, fmu_dir):
    out = tmp_path / "run"
    assert main(["run", CASE22, "--duration", "30", "--out", str(out),
                 "--fmus", str(fmu_dir)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("msi_final", "lat_acc_amplitude", "head_roll_amplitude_deg", "wall_time_s"):
        assert math.isfinite(summary[key])
    for name in ("timeseries.parquet", "ride.png", "ride_zoom.png"):
        assert (out / name).stat().st_size > 0
    assert "MSI at 30 s" in capsys.readouterr().out
    import pandas as pd

    df = pd.read_parquet(out / "timeseries.parquet")
    assert df["time"].iloc[-1] == pytest.approx(30.0)
    assert df["msi"].iloc[-1] == pytest.approx(summary["msi_final"], rel=1e-12)


def _model_exchange_copy(src, dest):
    with zipfile.ZipFile(src) as zf:
        entries = {n: zf.read(n) for n in zf.namelist()}
    root = ET.fromstring(entries["modelDescription.xml"])
    cs = root.find("CoSimulation")
    cs.tag = "ModelExchange"
    entries["modelDescription.xml"] = ET.tostring(root)
    with zipfile.ZipFile(dest, "w") as zf:
        for n, data in entries.items():
            zf.writestr(n, data)
    return dest


@pytest.mark.parametrize("case, message", [
    ("unknown_key", r"unknown key \[steering\] 'amplitude' \(did you mean 'amplitude_deg'\?\)"),
    ("negative_duration", r"duration = -5.0 must be > 0"),
    ("missing_fmu", r"FMU nowhere.fmu not found"),
    ("not_cosim", r"model-exchange-only FMU"),
    ("long_step", r"step = 10.0 s is longer than the duration 5.0 s"),
    ("bad_type", r"\[vehicle\] speed_kmh|vehicle.speed_kmh must be a number"),
    ("bad_vehicle", r"m_total"),
])
def test_bad_scenarios_fail_clearly(tmp_path, capsys, fmu_dir, case, message):
    body = {
        "unknown_key": 'duration = 5.0\n[steering]\namplitude = 5\n',
        "negative_duration": "duration = -5.0\n",
        "missing_fmu": 'duration = 5.0\n[passenger]\nfmu = "nowhere.fmu"\n',
        "not_cosim": 'duration = 5.0\n[passenger]\nfmu = "me.fmu"\n',
        "long_step": "duration = 5.0\nstep = 10.0\n",
        "bad_type": 'duration = 5.0\n[vehicle]\nspeed_kmh = "fast"\n',
        "bad_vehicle": "duration = 5.0\n[vehicle]\nm_total = -1.0\n",
    }[case]
    if case == "not_cosim":
        _model_exchange_copy(fmu_dir / "Passenger12DOF.fmu", tmp_path / "me.fmu")
    path = tmp_path / "bad.toml"
    path.write_text('name = "bad"\n' + body)
    code = main(["run", str(path), "--out", str(tmp_path / "o"), "--fmus", str(fmu_dir)])
    err = capsys.readouterr().err
    assert code == 2
    assert re.search(message, err), err
    assert "Traceback" not in err


def test_scenario_dict_is_checked_like_a_file():
    with pytest.raises(UserError, match=r"output_interval = 0.03 s is not a multiple"):
        from_dict({"name": "x", "duration": 1.0, "step": 0.02, "output_interval": 0.03})


def test_ctrl_c_keeps_what_was_computed(tmp_path, fmu_dir):
    out = tmp_path / "interrupted"
    proc = subprocess.Popen(
        [sys.executable, "-m", "orchestrator.cli", "run", CASE22, "--out", str(out),
         "--fmus", str(fmu_dir)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Interrupt once the ride itself runs: its progress line reaches stderr after the FMUs
    # are loaded and the first steps are done (the ride then lasts a minute or more).
    wait_for_output(proc, "co-simulating", timeout=120.0)
    assert proc.poll() is None, "the ride ended before the test could interrupt it"
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 3, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and "interrupted" in summary["message"]
    assert 0 < summary["simulated_s"] < 7200
    assert "INCOMPLETE" in stdout and "Traceback" not in stderr


def test_a_steering_that_turns_nan_is_refused_before_the_ride(fmu_dir, monkeypatch):
    """The commands are a table the ride is compiled with: a NaN in it is named before any
    step (a NaN output mid-ride stops the ride keeping its rows: tests/test_controllers.py)."""
    from orchestrator.inputs import scenario as scenario_module

    good = scenario_module.Steering.signal

    def broken(self, base=None):
        f = good(self, base)
        return lambda t: np.where(t < 5.0, f(t), np.nan)

    monkeypatch.setattr(scenario_module.Steering, "signal", broken)
    with pytest.raises(UserError, match=r"steering is not finite from t = 5 s .*\[steering\]"):
        run_scenario(load(CASE22).replace(duration=10.0), fmu_dir)


def test_plot_envelope_keeps_every_peak_at_plot_resolution():
    from orchestrator.analysis.decimation import envelope

    rng = np.random.default_rng(3)
    t = np.arange(144_001) * 0.05  # a 2-hour ride's rows
    y = np.sin(2 * np.pi * 0.3 * t) + 0.1 * rng.standard_normal(len(t))
    y[77_777] = 5.0  # a single-sample spike must survive
    te, ye = envelope(t, y, bins=2000)
    assert len(te) <= 2 * 2000 + 72 and np.all(np.diff(te) >= 0)
    assert ye.max() == 5.0 and ye.min() == y.min()
    # Each run of 72 samples keeps its own extremes (the pixels' worth of line).
    runs = y[:144_000].reshape(2000, 72)
    kept = ye[:4000].reshape(2000, 2)
    np.testing.assert_array_equal(kept.max(axis=1), runs.max(axis=1))
    np.testing.assert_array_equal(kept.min(axis=1), runs.min(axis=1))
    short = np.arange(5000.0)
    assert envelope(short, short)[0] is short  # fewer than 4 samples a run: unchanged
