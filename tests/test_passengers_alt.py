"""The alternative passenger FMUs: ports, rides, the fitted defaults, swapping passengers."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import passenger_driver
import passenger_headroll
import passenger_rigid
from orchestrator.errors import SimulationError, UserError
from orchestrator.head_motion import drive_fmu
from orchestrator.master import run_scenario
from orchestrator.port_check import check_fmu
from orchestrator.scenario import load
from orchestrator.script_build import build_script
from passenger_headroll.fit import fit
from passenger_rigid.core import defaults_from_12dof

ROOT = Path(__file__).resolve().parents[1]
CASE22 = ROOT / "scenarios" / "case2-2.toml"
ALT = ("PassengerRigid", "PassengerHeadRoll", "PassengerDriver")
CORES = {"PassengerRigid": (passenger_rigid, passenger_rigid.RigidParams),
         "PassengerHeadRoll": (passenger_headroll, passenger_headroll.HeadRollParams),
         "PassengerDriver": (passenger_driver, passenger_driver.DriverParams)}


def case22(name: str, duration: float = 300.0):
    return load(CASE22).replace(duration=duration, passenger_fmu=f"{name}.fmu")


@pytest.fixture(scope="module")
def rides(fmu_dir):
    """CASE2-2 shortened to 300 s with each passenger."""
    return {name: run_scenario(case22(name), fmu_dir, build=False)
            for name in ("Passenger12DOF", *ALT)}


@pytest.fixture(scope="module")
def zamzuri(fmu_dir):
    scenario = load(ROOT / "scenarios" / "zamzuri.toml")
    return {name: run_scenario(scenario.replace(passenger_fmu=f"{name}.fmu"), fmu_dir,
                               build=False)
            for name in ("Passenger12DOF", "PassengerHeadRoll")}


# -- ports ------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ALT)
def test_passes_the_port_check_and_fmpy_validate(fmu_dir, name):
    path = fmu_dir / f"{name}.fmu"
    report = check_fmu(path, "passenger")
    assert report.ok and not report.extra, report.text()
    out = subprocess.run([sys.executable, "-c", "from fmpy.cli import main; main()",
                          "validate", str(path)], capture_output=True, text=True)
    assert "No problems found" in out.stdout, (out.stdout, out.stderr)


@pytest.mark.parametrize("name", ALT)
def test_core_declares_the_passenger_port(name):
    module, params = CORES[name]
    from orchestrator.connections import ROLE_PORTS

    ports = ROLE_PORTS["passenger"]
    assert module.INPUT_NAMES == tuple(n for n, c, _ in ports if c == "input")
    assert module.OUTPUT_NAMES == tuple(n for n, c, _ in ports if c == "output")
    assert {n: module.OUTPUT_UNITS[n] for n in module.OUTPUT_NAMES} == {
        n: u for n, c, u in ports if c == "output"}
    for f in dataclasses.fields(params):
        assert f.metadata["unit"] and f.metadata["doc"], f.name


# -- rides ------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ALT)
def test_case2_2_shortened_gives_a_finite_msi(rides, name):
    r = rides[name]
    assert r.complete, r.message
    msi = r.df["msi"].to_numpy()
    assert np.isfinite(msi).all() and msi.min() >= 0.0
    assert math.isfinite(r.summary["msi_final"]) and r.summary["msi_final"] >= 0.0


def test_the_anticipating_passenger_is_less_sick_than_the_passive_12dof(rides):
    assert rides["PassengerDriver"].summary["msi_final"] < \
        0.5 * rides["Passenger12DOF"].summary["msi_final"]


def test_the_driver_tilts_into_the_turn_the_passive_passengers_out_of_it(rides):
    def corr(name):
        df = rides[name].df
        return np.corrcoef(df["head_roll_rel"], df["seat_ay"])[0, 1]

    assert corr("PassengerDriver") < -0.9
    assert corr("Passenger12DOF") > 0.5
    assert corr("PassengerHeadRoll") > 0.5


def test_rigid_head_rolls_exactly_with_the_body(rides):
    df = rides["PassengerRigid"].df
    assert np.array_equal(df["head_roll"], df["roll"])
    assert np.array_equal(df["head_wx"], df["roll_rate"])
    assert not df["head_roll_rel"].any() and not df["head_y_rel"].any()
    assert not df["head_wy"].any()
    assert np.array_equal(df["head_wz"], df["yaw_rate"])


def test_head_roll_passenger_matches_the_12dof_head_roll_on_the_zamzuri_ride(zamzuri):
    ref = zamzuri["Passenger12DOF"].summary["head_roll_amplitude_deg"]
    alt = zamzuri["PassengerHeadRoll"].summary["head_roll_amplitude_deg"]
    assert alt == pytest.approx(ref, rel=0.2)


def test_swapping_passengers_in_one_process_matches_a_fresh_process(fmu_dir, tmp_path):
    a, b = case22("PassengerHeadRoll", 60.0), case22("PassengerDriver", 60.0)
    first = run_scenario(a, fmu_dir, build=False).df
    run_scenario(b, fmu_dir, build=False)
    again = run_scenario(a, fmu_dir, build=False).df
    assert np.array_equal(first.to_numpy(), again.to_numpy())
    out = tmp_path / "fresh.npy"
    code = ("import sys, numpy as np\n"
            "from orchestrator.master import run_scenario\n"
            "from orchestrator.scenario import load\n"
            f"s = load({str(CASE22)!r}).replace(duration=60.0, "
            "passenger_fmu='PassengerHeadRoll.fmu')\n"
            f"np.save({str(out)!r}, run_scenario(s, {str(fmu_dir)!r}, build=False).df"
            ".to_numpy())\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    fresh = np.load(out)
    np.testing.assert_allclose(first.to_numpy(), fresh, rtol=0.0, atol=1e-12)


# -- cores and FMUs agree; exact, stable steps --------------------------------------------------
def seat_inputs(t: np.ndarray) -> dict[str, np.ndarray]:
    w = 2.0 * math.pi * 0.3
    return {"seat_vy": 0.2 * np.sin(w * t), "seat_vz": 0.01 * np.cos(3 * w * t),
            "seat_ay": 3.0 * np.sin(w * t), "seat_az": 0.3 * np.sin(2.1 * w * t),
            "roll": 0.03 * np.sin(w * t - 0.2), "roll_rate": 0.03 * w * np.cos(w * t - 0.2),
            "roll_acc": -0.03 * w * w * np.sin(w * t - 0.2),
            "yaw_rate": 0.2 * np.sin(w * t - 0.1)}


def core_ride(module, p, t: np.ndarray) -> np.ndarray:
    u = np.column_stack(list(seat_inputs(t).values()))
    x = module.initial_state(p)
    y = [module.outputs(x, u[0], p)]
    for k in range(1, len(t)):
        x = module.step(x, u[k - 1], u[k], t[k] - t[k - 1], p)
        y.append(module.outputs(x, u[k], p))
    return np.array(y)


@pytest.mark.parametrize("name", ALT)
def test_fmu_and_core_give_the_same_numbers(fmu_dir, name):
    module, params = CORES[name]
    t = np.arange(1001) * 0.02
    p = params(**({"tau": 0.35} if name == "PassengerDriver" else {}))
    extra = {"tau": 0.35} if name == "PassengerDriver" else None
    df = drive_fmu(fmu_dir / f"{name}.fmu", t, seat_inputs(t), module.OUTPUT_NAMES, extra)
    np.testing.assert_allclose(df[list(module.OUTPUT_NAMES)].to_numpy(), core_ride(module, p, t),
                               rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("name", ["PassengerHeadRoll", "PassengerDriver"])
def test_step_is_the_exact_solution_of_derivatives_and_stable_at_any_step(name):
    """``step`` holds its forcing (f_y, resp. the head-roll target) first-order: it is exact
    against ``derivatives`` when that forcing is linear across the step."""
    module, params = CORES[name]
    p = params()
    model = module.model_for(p)
    u0 = np.array([0.1, 0.0, 2.0, 0.1, 0.02, 0.01, 0.0, 0.1])
    u1 = np.array([0.2, 0.0, -1.0, 0.0, 0.02, 0.02, 0.1, 0.2])  # same roll: f_y linear

    def u_at(s: float, h: float) -> np.ndarray:
        u = u0 + (u1 - u0) * s / h
        if name == "PassengerDriver":  # seat_ay that makes the atan target linear in time
            t0, t1 = model.target(u0), model.target(u1)
            u[2] = p.gravity * math.tan(-(t0 + (t1 - t0) * s / h) / p.gain)
        return u

    x0 = module.initial_state(p) + 0.01
    for h in (0.02, 0.5, 3.0):
        sol = solve_ivp(lambda s, x, h=h: module.derivatives(x, u_at(s, h), p), (0.0, h), x0,
                        method="DOP853", rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(module.step(x0, u0, u1, h, p), sol.y[:, -1], rtol=1e-9,
                                   atol=1e-12)
    x = x0
    for _ in range(50):
        x = module.step(x, u1, u1, 10.0, p)  # far longer than every time constant
    assert np.isfinite(x).all() and np.abs(x).max() < 1.0


@pytest.mark.parametrize("name", ALT)
def test_unphysical_parameters_are_refused_by_name(fmu_dir, name):
    _, params = CORES[name]
    for field, bad in (("mass", -1.0), ("head_height", math.nan), ("gravity", 0.0)):
        with pytest.raises(ValueError, match=field):
            params(**{field: bad}).validate()
    with pytest.raises(UserError, match=r"mass=-5\.0 must be > 0"):
        drive_fmu(fmu_dir / f"{name}.fmu", np.arange(3) * 0.02,
                  seat_inputs(np.arange(3) * 0.02), ("head_fy",), {"mass": -5.0})
    # In the master the passenger's log reaches another FMU's logger (pythonfmu), so the refusal
    # shows at the first step rather than at initialisation; either way it names the field.
    try:
        r = run_scenario(case22(name, 1.0).replace(passenger={"mass": -5.0}), fmu_dir,
                         build=False)
    except UserError as exc:
        assert "mass=-5.0 must be > 0" in str(exc)
    else:
        assert not r.complete and "mass=-5.0 must be > 0" in r.message


def test_model_specific_parameters_are_checked():
    with pytest.raises(ValueError, match="tau"):
        passenger_driver.DriverParams(tau=0.0).validate()
    with pytest.raises(ValueError, match="gain"):
        passenger_driver.DriverParams(gain=-1.0).validate()
    for field, bad in (("omega_n", 0.0), ("zeta", -0.1), ("K", 1.0)):
        with pytest.raises(ValueError, match=field):
            passenger_headroll.HeadRollParams(**{field: bad}).validate()


@pytest.mark.parametrize("name", ALT)
def test_nan_input_is_refused_with_the_rows_computed_so_far(fmu_dir, name):
    t = np.arange(51) * 0.02
    u = seat_inputs(t)
    u["seat_ay"][30] = np.nan
    with pytest.raises(SimulationError, match=r"seat_ay=nan") as info:
        drive_fmu(fmu_dir / f"{name}.fmu", t, u, ("head_fy",))
    assert len(info.value.partial) == 30


def test_driver_gain_and_lag_are_settable(fmu_dir):
    t = np.arange(501) * 0.02
    u = {n: np.zeros_like(t) for n in passenger_driver.INPUT_NAMES}
    u["seat_ay"] = np.full_like(t, 9.81)  # 45 deg gravito-inertial tilt
    df = drive_fmu(fmu_dir / "PassengerDriver.fmu", t, u, ("head_roll_rel", "head_fy"),
                   {"gain": 0.5, "tau": 0.1})
    assert df["head_roll_rel"].iloc[-1] == pytest.approx(-0.5 * math.pi / 4, rel=1e-9)
    df = drive_fmu(fmu_dir / "PassengerDriver.fmu", t, u, ("head_roll_rel", "head_fy"))
    assert df["head_roll_rel"].iloc[-1] == pytest.approx(-math.pi / 4, rel=1e-9)
    assert abs(df["head_fy"].iloc[-1]) < 1e-9  # head aligned with the specific force


# -- defaults and their provenance ----------------------------------------------------------
def test_head_roll_defaults_are_the_fit_to_the_12dof_passenger():
    result = fit()
    p = passenger_headroll.HeadRollParams()
    for name in ("K", "omega_n", "zeta"):
        assert getattr(p, name) == pytest.approx(result[name], rel=1e-6), name


def test_body_defaults_are_the_12dof_occupant_lumped():
    lumped = defaults_from_12dof()
    for params in (passenger_rigid.RigidParams, passenger_headroll.HeadRollParams,
                   passenger_driver.DriverParams):
        p = params()
        for name, value in lumped.items():
            assert getattr(p, name) == pytest.approx(value, rel=1e-9), (params, name)


# -- the documented example -------------------------------------------------------------------
def test_the_docs_example_builds_checks_and_rides(tmp_path, fmu_dir):
    path = build_script(ROOT / "docs" / "examples" / "passenger_example.py", tmp_path)
    assert path.name == "PassengerExample.fmu"
    assert check_fmu(path, "passenger").ok
    out = subprocess.run([sys.executable, "-c", "from fmpy.cli import main; main()",
                          "validate", str(path)], capture_output=True, text=True)
    assert "No problems found" in out.stdout, out.stdout
    r = run_scenario(load(ROOT / "scenarios" / "zamzuri.toml").replace(
        duration=30.0, passenger_fmu=str(path)), fmu_dir, build=False)
    assert r.complete and r.summary["msi_final"] >= 0.0
