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
from series_compare import rounding_atol

import alt_passengers.driver
import alt_passengers.headroll
import alt_passengers.rigid
from alt_passengers.headroll.fit import fit
from alt_passengers.rigid.core import defaults_from_12dof
from orchestrator.analysis.head_motion import drive_fmu
from orchestrator.build.script_build import build_script
from orchestrator.cosim.master import run_scenario
from orchestrator.cosim.port_check import check_fmu
from orchestrator.errors import SimulationError, UserError
from orchestrator.inputs.scenario import load

ROOT = Path(__file__).resolve().parents[1]
CASE22 = ROOT / "scenarios" / "case2-2.toml"
ALT = ("PassengerRigid", "PassengerHeadRoll", "PassengerDriver")
CORES = {"PassengerRigid": (alt_passengers.rigid, alt_passengers.rigid.RigidParams),
         "PassengerHeadRoll": (alt_passengers.headroll, alt_passengers.headroll.HeadRollParams),
         "PassengerDriver": (alt_passengers.driver, alt_passengers.driver.DriverParams)}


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
    from orchestrator.cosim.connections import ROLE_PORTS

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
    assert np.array_equal(df["head_wy"], df["pitch_rate"])
    assert np.array_equal(df["head_pitch"], df["pitch"])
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
            "from orchestrator.cosim.master import run_scenario\n"
            "from orchestrator.inputs.scenario import load\n"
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
            "yaw_rate": 0.2 * np.sin(w * t - 0.1), "seat_ax": -2.0 * np.sin(0.7 * w * t),
            "pitch": 0.02 * np.sin(0.7 * w * t), "pitch_rate": 0.014 * w * np.cos(0.7 * w * t),
            "pitch_acc": -0.0098 * w * w * np.sin(0.7 * w * t)}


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
    # Same roll and pitch at both ends: f_y linear.
    u0 = np.array([0.1, 0.0, 2.0, 0.1, 0.02, 0.01, 0.0, 0.1, -3.0, 0.03, 0.01, 0.2])
    u1 = np.array([0.2, 0.0, -1.0, 0.0, 0.02, 0.02, 0.1, 0.2, 1.5, 0.03, 0.0, -0.1])

    def u_at(s: float, h: float) -> np.ndarray:
        u = u0 + (u1 - u0) * s / h
        if name == "PassengerDriver":  # seat_ay, seat_ax making the atan targets linear
            t0, t1 = model.target(u0), model.target(u1)
            u[2] = p.gravity * math.tan(-(t0 + (t1 - t0) * s / h) / p.gain)
            b0, b1 = model.pitch_target(u0), model.pitch_target(u1)
            u[8] = p.gravity * math.tan((b0 + (b1 - b0) * s / h) / p.pitch_gain)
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
        alt_passengers.driver.DriverParams(tau=0.0).validate()
    with pytest.raises(ValueError, match="gain"):
        alt_passengers.driver.DriverParams(gain=-1.0).validate()
    with pytest.raises(ValueError, match="pitch_tau"):
        alt_passengers.driver.DriverParams(pitch_tau=-0.1).validate()
    with pytest.raises(ValueError, match="pitch_gain"):
        alt_passengers.driver.DriverParams(pitch_gain=3.0).validate()
    for field, bad in (("omega_n", 0.0), ("zeta", -0.1), ("K", 1.0)):
        with pytest.raises(ValueError, match=field):
            alt_passengers.headroll.HeadRollParams(**{field: bad}).validate()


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
    u = {n: np.zeros_like(t) for n in alt_passengers.driver.INPUT_NAMES}
    u["seat_ay"] = np.full_like(t, 9.81)  # 45 deg gravito-inertial tilt
    df = drive_fmu(fmu_dir / "PassengerDriver.fmu", t, u, ("head_roll_rel", "head_fy"),
                   {"gain": 0.5, "tau": 0.1})
    assert df["head_roll_rel"].iloc[-1] == pytest.approx(-0.5 * math.pi / 4, rel=1e-9)
    df = drive_fmu(fmu_dir / "PassengerDriver.fmu", t, u, ("head_roll_rel", "head_fy"))
    assert df["head_roll_rel"].iloc[-1] == pytest.approx(-math.pi / 4, rel=1e-9)
    assert abs(df["head_fy"].iloc[-1]) < 1e-9  # head aligned with the specific force


def test_driver_pitches_the_head_back_when_braking(fmu_dir):
    t = np.arange(501) * 0.02
    u = {n: np.zeros_like(t) for n in alt_passengers.driver.INPUT_NAMES}
    u["seat_ax"] = np.full_like(t, -3.5)  # braking, ISO 15622's strongest automatic
    outs = ("head_pitch", "head_fx", "head_fz", "head_roll_rel", "head_wy")
    df = drive_fmu(fmu_dir / "PassengerDriver.fmu", t, u, outs)
    # Nose up (negative) by the gravito-inertial tilt; the head's up axis is along f.
    assert df["head_pitch"].iloc[-1] == pytest.approx(-math.atan2(3.5, 9.81), rel=1e-9)
    assert abs(df["head_fx"].iloc[-1]) < 1e-9
    assert df["head_fz"].iloc[-1] == pytest.approx(math.hypot(3.5, 9.81), rel=1e-9)
    assert not df["head_roll_rel"].any()
    # The head pitches back through the lag: rate nose up at first, then settled.
    assert df["head_wy"].iloc[1] < 0 and abs(df["head_wy"].iloc[-1]) < 1e-9
    # Its own gain and lag: half the tilt with pitch_gain 0.5; a slow lag lags.
    df = drive_fmu(fmu_dir / "PassengerDriver.fmu", t, u, outs,
                   {"pitch_gain": 0.5, "pitch_tau": 2.0})
    settled = 0.5 * -math.atan2(3.5, 9.81)
    assert df["head_pitch"].iloc[25] == pytest.approx(settled * -math.expm1(-0.5 / 2.0),
                                                      rel=1e-6)
    # Accelerating: nose down.
    u["seat_ax"] = np.full_like(t, 2.0)
    df = drive_fmu(fmu_dir / "PassengerDriver.fmu", t, u, outs)
    assert df["head_pitch"].iloc[-1] == pytest.approx(math.atan2(2.0, 9.81), rel=1e-9)


# -- fore-aft and pitch: every passenger ------------------------------------------------------
def _example_core():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "passenger_example_core", ROOT / "docs" / "examples" / "passenger_example.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


class _Example:
    """The docs example's core with the module-level functions of the contract."""

    def __init__(self) -> None:
        module = _example_core()
        self.INPUT_NAMES, self.OUTPUT_NAMES = module.INPUT_NAMES, module.OUTPUT_NAMES
        self.core = module.ExampleCore(module.ExampleParams())

    def initial_state(self, p):
        return self.core.initial_state()

    def step(self, x, u0, u1, h, p):
        return self.core.step(x, u0, u1, h)

    def outputs(self, x, u, p):
        return self.core.outputs(x, u)


def _passengers():
    import passenger_fmu

    return {"Passenger12DOF": (passenger_fmu, passenger_fmu.default_params()),
            **{name: (module, params()) for name, (module, params) in CORES.items()},
            "PassengerExample": (_Example(), None)}


PASSENGERS = ("Passenger12DOF", *ALT, "PassengerExample")


def _settle(module, p, u, t_end=30.0, h=0.05):
    x = module.initial_state(p)
    for _ in range(int(round(t_end / h))):
        x = module.step(x, u, u, h, p)
    return dict(zip(module.OUTPUT_NAMES, module.outputs(x, u, p)))


def _port_u(**values: float) -> np.ndarray:
    from passenger_fmu.seat_motion import SEAT_PORT

    u = np.zeros(len(SEAT_PORT))
    for name, value in values.items():
        u[SEAT_PORT.index(name)] = value
    return u


@pytest.mark.parametrize("name", PASSENGERS)
def test_at_rest_the_head_feels_gravity_and_msi_stays_zero(name):
    import svc_fmu

    module, p = _passengers()[name]
    y = _settle(module, p, _port_u(), t_end=10.0)
    assert (y["head_fx"], y["head_fy"], y["head_fz"]) == (0.0, 0.0, 9.81)
    assert (y["head_wx"], y["head_wy"], y["head_wz"], y["head_pitch"]) == (0.0,) * 4
    q = svc_fmu.IN1
    f_w = np.array([y[n] for n in ("head_fx", "head_fy", "head_fz", "head_wx", "head_wy",
                                   "head_wz")])
    xs = svc_fmu.initial_state(q)
    for _ in range(200):
        xs = svc_fmu.step(xs, f_w, f_w, 0.5, q)
    assert svc_fmu.outputs(xs, f_w, q)[0] == 0.0


@pytest.mark.parametrize("name", PASSENGERS)
def test_steady_pitch_gives_minus_g_sin_theta_fore_and_aft(name):
    module, p = _passengers()[name]
    theta = math.radians(5.0)
    y = _settle(module, p, _port_u(pitch=theta))
    assert y["head_fx"] == pytest.approx(-9.81 * math.sin(theta), rel=1e-12)
    assert y["head_pitch"] == pytest.approx(theta, rel=1e-12)
    assert abs(y["head_fy"]) < 1e-12


@pytest.mark.parametrize("name", PASSENGERS)
def test_seat_ax_reaches_the_head_as_head_fx_and_pitch_rate_as_head_wy(name):
    module, p = _passengers()[name]
    y = _settle(module, p, _port_u(seat_ax=-2.5))
    if name == "PassengerDriver":  # the head pitches back, its up axis along f
        assert y["head_pitch"] == pytest.approx(-math.atan2(2.5, 9.81), rel=1e-9)
        assert abs(y["head_fx"]) < 1e-12
    else:
        assert y["head_fx"] == -2.5 and y["head_fz"] == 9.81 and y["head_pitch"] == 0.0
    y = dict(zip(module.OUTPUT_NAMES,
                 module.outputs(module.initial_state(p), _port_u(pitch_rate=0.07), p)))
    assert y["head_wy"] == 0.07 and y["head_wx"] == 0.0 and y["head_wz"] == 0.0


@pytest.mark.numerics
@pytest.mark.parametrize("name", [*ALT, "PassengerExample"])
def test_lateral_outputs_are_bit_identical_to_before_the_pitch_port(name):
    """Zero fore-aft and pitch inputs: every output but head_fx equals that of the core before
    the port had them (commit ccd5543; data generated then, on another machine: equal to
    rounding, tests/series_compare.py)."""
    golden = np.load(ROOT / "tests" / "data" / "lateral_outputs_ccd5543.npz")
    module, p = _passengers()[name]
    if name == "PassengerHeadRoll":  # its defaults then: the fit to that commit's 12-DOF
        p = dataclasses.replace(p, K=0.06993172018137188, omega_n=5.35412352956555,
                                zeta=0.20706650664345153)
    u8 = golden["inputs"]
    us = np.hstack((u8, np.zeros((len(u8), 4))))
    x = module.initial_state(p)
    ys = [module.outputs(x, us[0], p)]
    for k in range(1, len(us)):
        x = module.step(x, us[k - 1], us[k], 0.05, p)
        ys.append(module.outputs(x, us[k], p))
    ys = np.array(ys)
    for i, out in enumerate(str(n) for n in golden["names"]):
        if out != "head_fx":
            ref = golden[name][:, i]
            np.testing.assert_allclose(ys[:, module.OUTPUT_NAMES.index(out)], ref, rtol=0.0,
                                       atol=rounding_atol(ref, terms=max(len(x), 8),
                                                          steps=len(us)), err_msg=out)


# -- defaults and their provenance ----------------------------------------------------------
def test_head_roll_defaults_are_the_fit_to_the_12dof_passenger():
    result = fit()
    p = alt_passengers.headroll.HeadRollParams()
    for name in ("K", "omega_n", "zeta"):
        assert getattr(p, name) == pytest.approx(result[name], rel=1e-6), name


def test_body_defaults_are_the_12dof_occupant_lumped():
    lumped = defaults_from_12dof()
    for params in (alt_passengers.rigid.RigidParams, alt_passengers.headroll.HeadRollParams,
                   alt_passengers.driver.DriverParams):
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
