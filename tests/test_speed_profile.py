"""Speed profiles: reading tables and the WLTC cycle, refusing bad ones, and following them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from orchestrator.cosim.master import run_scenario
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict
from orchestrator.inputs.speed_profile import (
    CYCLES_DIR,
    WLTC_PHASES,
    SpeedProfile,
    read_speed_table,
)

ROOT = Path(__file__).resolve().parent.parent


def test_wltc_class3b_table_is_the_regulation_cycle() -> None:
    t, v = read_speed_table(CYCLES_DIR / "wltc_class3b.csv")
    assert len(t) == 1801 and t[0] == 0 and t[-1] == 1800
    # Check values of the table: the sum of the 1 Hz speeds and the top speed (km/h).
    assert np.sum(v) * 3.6 == pytest.approx(83758.6, abs=0.05)
    assert np.max(v) * 3.6 == pytest.approx(131.3)
    for lo, hi in WLTC_PHASES.values():
        assert v[lo] == 0.0 and v[hi] == 0.0  # each phase starts and ends at rest
    low = SpeedProfile("cycle", phase="low").reference()
    assert low.end == 589.0
    assert float(np.max(low.speed(np.arange(0, 589, 0.1)))) * 3.6 == pytest.approx(56.5, abs=0.1)


def test_pchip_profile_never_goes_negative_and_holds_its_ends() -> None:
    ref = SpeedProfile("cycle", phase="all").reference()
    t = np.arange(-5.0, 1810.0, 0.05)
    assert np.min(ref.speed(t)) >= 0.0
    assert ref.speed(np.array([-1.0]))[0] == 0.0 and ref.accel(np.array([1805.0]))[0] == 0.0


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "profile.csv"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, match", [
    ("time [s],speed\n0,10\n1,11\n", "must state its unit"),
    ("time [s],speed [mph]\n0,10\n1,11\n", "must state its unit"),
    ("time,velocity [km/h]\n0,10\n1,11\n", "needs columns"),
    ("time [s],speed [km/h]\n0,10\n1,-3\n", "line 3: speed -3.0 km/h is negative"),
    ("time [s],speed [km/h]\n0,10\n2,11\n2,12\n", "line 4: time 2.0 s does not increase"),
    ("# note\ntime [s],speed [km/h]\n0,10\n1,x\n", "line 4 is not numeric"),
])
def test_bad_speed_tables_are_refused_with_the_row(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(UserError, match=match):
        read_speed_table(_write(tmp_path, text))


def test_a_speed_jump_beyond_the_friction_limit_is_refused(tmp_path: Path) -> None:
    _write(tmp_path, "time [s],speed [km/h]\n0,50\n10,50\n11,0\n20,0\n")
    scenario = {"name": "jump", "duration": 20.0, "speed": {"kind": "table",
                                                             "file": "profile.csv"}}
    with pytest.raises(UserError, match=r"at t = 10\.\d+ s the profile asks for .* friction"):
        from_dict(scenario, source=str(tmp_path / "s.toml"))


@pytest.mark.parametrize("table, match", [
    ({"kind": "warp"}, "speed.kind"),
    ({"kind": "table"}, "speed.file is required"),
    ({"kind": "cycle", "phase": "rush-hour"}, "speed.phase"),
    ({"kind": "cycle", "cycle": "nedc"}, "wltc3b"),
    ({"kind": "sine", "amplitude": 3.0, "frequency_hz": 0.05, "speed_kmh": 20.0}, "stop the car"),
    ({"kind": "sine", "amplitud": 1.0}, "did you mean 'amplitude'"),
])
def test_bad_speed_tables_in_a_scenario_are_named(table: dict, match: str) -> None:
    with pytest.raises(UserError, match=match):
        from_dict({"name": "x", "duration": 10.0, "speed": table})


def test_profile_and_speed_kmh_together_are_refused() -> None:
    with pytest.raises(UserError, match="sets the initial speed"):
        from_dict({"name": "x", "duration": 10.0, "vehicle": {"speed_kmh": 50.0},
                   "speed": {"kind": "sine", "amplitude": 1.0}})


def test_fore_aft_sine_is_realised_through_the_vehicle_fmu(tmp_path: Path) -> None:
    """The controller's lag compensation makes the car's longitudinal acceleration the
    commanded sine (1 m/s^2 at 0.2 Hz) in amplitude and phase; the speed follows."""
    scenario = {"name": "foreaft", "duration": 40.0, "output_interval": 0.05,
                "speed": {"kind": "sine", "amplitude": 1.0, "frequency_hz": 0.2,
                          "speed_kmh": 50.0},
                "steering": {"kind": "none"}}
    result = run_scenario(scenario)
    assert result.complete
    df = result.df[result.df["time"] >= 10.0]
    t = df["time"].to_numpy()
    want = np.sin(2 * math.pi * 0.2 * t)
    np.testing.assert_allclose(df["long_acc"], want, atol=0.03)
    np.testing.assert_allclose(df["seat_ax"], df["long_acc"], atol=0.02)
    ref = SpeedProfile("sine", amplitude=1.0, frequency_hz=0.2, speed_kmh=50.0).reference()
    np.testing.assert_allclose(df["speed"], ref.speed(t), atol=0.05)
    assert df["pitch"].abs().max() > 1e-3  # the body pitches with the fore-aft motion
    assert result.summary["long_acc_amplitude"] == pytest.approx(1.0, abs=0.03)


def test_wltc_urban_ride_follows_the_cycle_and_stops(tmp_path: Path) -> None:
    result = run_scenario(ROOT / "scenarios" / "wltc-urban.toml")
    assert result.complete
    df = result.df
    ref = SpeedProfile("cycle", phase="low").reference()
    err = np.abs(df["speed"].to_numpy() - ref.speed(df["time"].to_numpy()))
    assert err.max() < 0.15  # m/s
    assert df["speed"].min() == 0.0  # it stops, and never reverses
    # The distance of the urban phase: 3.1 km (UN GTR No. 15: 3095 m).
    assert result.summary["distance_m"] == pytest.approx(3095.0, rel=0.01)


def test_svc_sees_fore_aft_as_it_sees_lateral_motion(fmu_dir: Path) -> None:
    """The same 1 m/s^2, 0.2 Hz sine at the rigid passenger's seat, fore-aft or lateral, with
    no rotation: the head specific force differs only in its axis, and the 6-DOF SVC is
    isotropic at omega = 0, so the MSI is the same (through both FMUs)."""
    from orchestrator.analysis.head_motion import drive_fmu

    t = np.arange(0.0, 600.0 + 1e-9, 0.05)
    sine = np.sin(2 * math.pi * 0.2 * t)
    heads = ["head_fx", "head_fy", "head_fz", "head_wx", "head_wy", "head_wz"]
    msi = {}
    for axis in ("seat_ax", "seat_ay"):
        head = drive_fmu(fmu_dir / "PassengerRigid.fmu", t, {axis: sine}, heads)
        svc_in = {f"f_{c}": head[f"head_f{c}"].to_numpy() for c in "xyz"}
        svc_in.update({f"omega_{c}": head[f"head_w{c}"].to_numpy() for c in "xyz"})
        msi[axis] = drive_fmu(fmu_dir / "SVC.fmu", t, svc_in, ["msi"])["msi"].to_numpy()
    assert msi["seat_ax"][-1] > 1.0  # ten minutes of it make people sick
    np.testing.assert_allclose(msi["seat_ax"], msi["seat_ay"], rtol=1e-9, atol=1e-12)
