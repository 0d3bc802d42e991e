"""ISO 2631-1 motion sickness dose value: Wf against the standard's tables, the discretisation
against the analog filter, worked values, invariants, refusals, and the wiring into
`mscosim run` and `mscosim msi`."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy import signal

from orchestrator.analysis import iso2631 as iso
from orchestrator.cli import main
from orchestrator.cosim.master import run_scenario
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import load
from orchestrator.studies.reproduce import scenario_path

G = 9.81
HEAD_KEYS = ("msdv_x", "msdv_y", "msdv_z", "msi_iso")
SEAT_KEYS = tuple(f"seat_{k}" for k in HEAD_KEYS)


def sine(duration: float, fs: float, amplitude: float = 1.0, f_hz: float = 0.2):
    t = np.arange(int(round(duration * fs)) + 1) / fs
    return t, amplitude * np.sin(2 * np.pi * f_hz * t)


@pytest.mark.parametrize("f_hz, table", [(0.1995, 0.9928), (1.0, 0.02352)])
def test_wf_matches_iso8041_table_b5(f_hz, table):
    # The 2.56x slip (upward step scaled to unit DC gain) would give 2.54 at 0.1995 Hz.
    assert abs(iso.wf_response(f_hz)) == pytest.approx(table, rel=0.005)


@pytest.mark.parametrize("fs", [10.0, 100.0])
def test_discrete_filter_is_within_the_stated_bound_of_the_analog_one(fs):
    f = np.geomspace(0.05, 1.0, 400)
    _, h = signal.sosfreqz(iso.wf_sos(fs), worN=f, fs=fs)
    ratio = np.abs(h) / np.abs(iso.wf_response(f))
    bound = 1.0 - np.sinc(1.0 / fs)  # the hold's droop at 1 Hz: 1.64 % at 10 Hz
    assert np.max(np.abs(ratio - 1.0)) <= bound * 1.001
    # Independent prediction: the error is the zero-order hold's sinc(f/fs) and nothing else.
    np.testing.assert_allclose(ratio, np.sinc(f / fs), rtol=1e-5)


@pytest.mark.parametrize("fs", [10.0, 100.0])
def test_worked_value_one_hour_sine(fs):
    t, a = sine(3600.0, fs)
    expected = abs(iso.wf_response(0.2)) / math.sqrt(2.0) * math.sqrt(3600.0)
    assert expected == pytest.approx(42.09, abs=0.01)
    value = iso.msdv(t, a)
    assert value == pytest.approx(expected, rel=0.01)
    assert iso.msi_iso(value) == pytest.approx(14.0, abs=0.1)


def test_published_svc_check_case_gives_about_64_percent():
    t, a = sine(7200.0, 20.0, amplitude=0.234 * G * math.sqrt(2.0))
    assert iso.msi_iso(iso.msdv(t, a)) == pytest.approx(64.4, abs=0.3)


def test_gravity_only_input_gives_zero_exactly():
    t = np.arange(36001) * 0.1
    f = [np.zeros_like(t), np.zeros_like(t), np.full_like(t, G)]
    s = iso.head_summary(t, f, [c.copy() for c in f])
    assert [s[k] for k in HEAD_KEYS] == [0.0, 0.0, 0.0, 0.0]


def test_msdv_is_linear_in_amplitude_and_grows_as_sqrt_duration():
    t, a = sine(600.0, 50.0)
    base = iso.msdv(t, a)
    assert iso.msdv(t, 3.0 * a) == pytest.approx(3.0 * base, rel=1e-12)
    t4, a4 = sine(2400.0, 50.0)
    assert iso.msdv(t4, a4) == pytest.approx(2.0 * base, rel=2e-3)
    running = iso.running_msdv(t4, a4)
    assert running[0] == 0.0 and np.all(np.diff(running) >= 0.0)
    assert running[-1] == pytest.approx(iso.msdv(t4, a4), rel=1e-15)


@pytest.mark.parametrize("case, message", [
    ("uneven", r"not evenly spaced.*resample"),
    ("coarse", r"sampled at 5 Hz.*at least 10 Hz"),
    ("nan", r"acceleration sample 7 .*not finite"),
    ("length", r"one acceleration per time sample"),
])
def test_nonsense_input_is_refused(case, message):
    t, a = sine(60.0, 20.0)
    if case == "uneven":
        t = t.copy()
        t[100:] += 0.02
    elif case == "coarse":
        t, a = sine(60.0, 5.0)
    elif case == "nan":
        a = a.copy()
        a[7] = np.nan
    else:
        a = a[:-1]
    with pytest.raises(UserError, match=message):
        iso.msdv(t, a)


def test_cosimulation_summary_printout_and_plot_carry_the_dose(tmp_path, capsys, fmu_dir):
    out = tmp_path / "run"
    assert main(["run", str(scenario_path("CASE2-2")), "--duration", "30", "--out", str(out),
                 "--fmus", str(fmu_dir)]) == 0
    printed = capsys.readouterr().out
    s = json.loads((out / "summary.json").read_text())
    assert set(HEAD_KEYS + SEAT_KEYS) <= set(s)
    assert "extension of ISO 2631-1" in s["msdv_xy_note"]
    assert s["msi_iso"] == pytest.approx(s["msdv_z"] / 3.0)
    # Lateral motion dominates this ride; the head sways more than the seat, but with
    # gravity left in (g sin 27 deg = 4.5 m/s2 at the head) the ratio would exceed 2.
    assert s["seat_msdv_y"] > 10 * s["seat_msdv_z"]
    assert 1.0 < s["msdv_y"] / s["seat_msdv_y"] < 1.6
    assert "ISO 2631-1 at the head: MSDV_z" in printed and "extension of the standard" in printed
    df = pd.read_parquet(out / "timeseries.parquet")
    assert {"g_x", "g_y", "g_z"} <= set(df.columns)
    # Gravity from the head attitude (used) and the SVC's integrated g (it drifts) agree early on.
    assert s["msdv_head_gravity"].startswith("passenger head attitude")
    early = df[df["time"] <= 5.0]
    gravity, _ = iso.head_gravity(early)
    assert iso._largest_angle_deg(gravity, [early[c].to_numpy() for c in iso.HEAD_GRAVITY]) < 5.0
    assert s["svc_g_drift_deg"] > 0.0
    overlay = iso.ride_overlay(df)["msi"][1][0][1]
    assert 3.0 * overlay[-1] == pytest.approx(s["msdv_z"], rel=1e-6)  # CSV has 9 digits


def test_straight_ride_has_no_head_or_seat_dose(fmu_dir):
    s = load(scenario_path("CASE2-2"))
    s = s.replace(duration=30.0, steering=dataclasses.replace(s.steering, amplitude_deg=0.0))
    result = run_scenario(s, fmu_dir)
    assert max(result.summary[k] for k in HEAD_KEYS + SEAT_KEYS) < 1e-9
    np.testing.assert_allclose(result.df[["g_x", "g_y", "g_z"]], [[0.0, 0.0, G]] * len(result.df),
                               atol=1e-12)


def write_head_record(path, fs=20.0, duration=600.0, even=True):
    t, a = sine(duration, fs)
    if not even:
        t = t + 0.3 / fs * np.sin(t)
    df = pd.DataFrame({"time": t, "f_x": 0.0, "f_y": 0.0, "f_z": G + a,
                       "omega_x": 0.0, "omega_y": 0.0, "omega_z": 0.0})
    df.to_csv(path, index=False)
    return t, a


def test_msi_command_reports_the_head_dose(tmp_path, capsys, svc_fmu):
    t, a = write_head_record(tmp_path / "head.csv")
    out = tmp_path / "out"
    assert main(["msi", str(tmp_path / "head.csv"), "--out", str(out),
                 "--fmus", str(svc_fmu.parent)]) == 0
    printed = capsys.readouterr().out
    s = json.loads((out / "summary.json").read_text())
    assert s["msdv_z"] == pytest.approx(iso.msdv(t, a), rel=1e-9)  # no rotation: g = (0,0,g)
    assert s["msdv_x"] == 0.0 and s["msdv_y"] == 0.0
    assert s["msi_iso"] == pytest.approx(s["msdv_z"] / 3.0)
    assert "MSI_ISO = MSDV_z/3" in printed and "msi_final" in printed


def test_msi_command_at_rest_gives_zero_dose_and_skips_uneven_records(tmp_path, capsys, svc_fmu):
    t = np.arange(1201) * 0.05
    pd.DataFrame({"time": t, "f_x": 0.0, "f_y": 0.0, "f_z": G, "omega_x": 0.0, "omega_y": 0.0,
                  "omega_z": 0.0}).to_csv(tmp_path / "rest.csv", index=False)
    assert main(["msi", str(tmp_path / "rest.csv"), "--out", str(tmp_path / "rest"),
                 "--fmus", str(svc_fmu.parent)]) == 0
    s = json.loads((tmp_path / "rest" / "summary.json").read_text())
    assert [s[k] for k in HEAD_KEYS] == [0.0, 0.0, 0.0, 0.0]
    write_head_record(tmp_path / "uneven.csv", even=False)
    assert main(["msi", str(tmp_path / "uneven.csv"), "--out", str(tmp_path / "uneven"),
                 "--fmus", str(svc_fmu.parent)]) == 0
    s = json.loads((tmp_path / "uneven" / "summary.json").read_text())
    assert "msdv_z" not in s and "not evenly spaced" in s["msdv_note"]
    assert "msi_final" in s and "not evenly spaced" in capsys.readouterr().out
