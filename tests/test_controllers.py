"""Controller FMUs in the loop (docs/controllers.md): the baseline, active anti-roll, the
tilting seat, bad controllers, and the optimiser against a fine scan."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from series_compare import RIDE_RTOL

from controller_fmus.common.actuator import ActuatorLimits, actuator_step
from controller_fmus.common.core import U
from controller_fmus.common.ports import INPUT_NAMES
from controller_fmus.tilting_seat.core import TiltingSeatParams, tilt_demand
from orchestrator.cosim import connections as conn
from orchestrator.cosim.controller import VEHICLE_LIMITS
from orchestrator.cosim.master import run_scenario
from orchestrator.cosim.port_check import check_fmu
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict, load
from vehicle_fmu.params import VehicleParams
from vehicle_fmu.seat import SEAT_PORT, tilted_seat_port

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "scenarios" / "case2-2.toml"
CONTROLLERS = ("PassiveController", "ActiveRollController", "TiltingSeatController")
G = 9.81


def case(duration: float, **changes):
    return load(CASE).replace(duration=duration, **changes)


def controlled(duration: float, fmu_dir: Path, name: str, **params: float):
    s = case(duration, controller_fmu=str(fmu_dir / f"{name}.fmu"), controller=params)
    return run_scenario(s, fmu_dir, build=False)


# -- cores and tables (no FMU) -------------------------------------------------------------

def test_actuator_holds_its_peak_and_rate():
    lim = ActuatorLimits(peak=1.0, rate=2.0, bandwidth_hz=50.0)
    y, ys = 0.0, []
    for _ in range(200):
        y = actuator_step(y, 5.0, lim, 0.01)
        ys.append(y)
    assert max(np.diff([0.0, *ys])) <= 2.0 * 0.01 + 1e-15  # rate-limited ramp
    assert ys[-1] == pytest.approx(1.0, abs=1e-12)  # settles at the clip, not at 5
    assert ys[40] == pytest.approx(0.82, abs=1e-9)  # 41 steps at 0.02 per step, still ramping


def test_tilt_demand_leans_into_a_left_turn_and_cancels_the_lateral_force():
    p = TiltingSeatParams(compensation=1.0)
    u = np.zeros(len(INPUT_NAMES))
    u[U["seat_ay"]], u[U["roll"]] = 3.0, 0.02  # left turn; the body rolls right side down
    theta = tilt_demand(p, u)
    assert theta < 0.0  # left side down, into the curve
    f_y = 3.0 + G * math.sin(0.02)
    f_z = G * math.cos(0.02)
    assert f_y * math.cos(theta) + f_z * math.sin(theta) == pytest.approx(0.0, abs=1e-12)


def test_tilted_seat_port_about_the_seat_point_rotates_and_adds_the_tilt():
    values = [0.0, 0.0, 2.0, 0.5, 0.03, 0.1, 0.2, 0.3, 0.4, 0.01, 0.02, 0.05]
    out = tilted_seat_port(values, 10.0, 0.0, 0.1, 0.5, 1.0, axis_height=0.0)
    assert out[2] == pytest.approx(2.0 * math.cos(0.1) + 0.5 * math.sin(0.1))
    assert out[3] == pytest.approx(-2.0 * math.sin(0.1) + 0.5 * math.cos(0.1))
    assert out[4:7] == pytest.approx([0.13, 0.6, 1.2])
    assert math.hypot(out[2], out[3]) == pytest.approx(math.hypot(2.0, 0.5))
    assert tilted_seat_port(values, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0) == pytest.approx(values)


def test_pendulum_seat_kinematics_match_a_hand_calculation():
    # A car driving straight and level (body at rest in its axes) under a seat hung d = 0.6 m
    # below its tilt axis, swinging at theta = 0.2 rad, 0.5 rad/s, 2 rad/s^2. The seat point
    # moves on a circle of radius d about the axis: tangential d theta'' along the seat's y,
    # centripetal d theta'^2 toward the axis (the seat's +z); v = d theta' along the seat's y.
    d, th, w, a = 0.6, 0.2, 0.5, 2.0
    body = [0.0] * 12
    out = tilted_seat_port(body, 0.0, 0.0, th, w, a, axis_height=d)
    assert out[0] == pytest.approx(d * w)  # seat_vy
    assert out[1] == pytest.approx(0.0, abs=1e-15)  # seat_vz
    assert out[2] == pytest.approx(d * a)  # seat_ay: tangential
    assert out[3] == pytest.approx(d * w**2)  # seat_az: centripetal, toward the axis
    assert out[4:7] == pytest.approx([th, w, a])
    # Turning at r = 0.3 rad/s with the same swing adds the Coriolis term 2 omega x v_rel:
    # along the body's x, -2 r (d cos(theta) theta') (omega = (0, 0, r), v_rel along y).
    r = 0.3
    turning = list(body)
    turning[7] = r
    out = tilted_seat_port(turning, 0.0, 0.0, th, w, a, axis_height=d)
    dy = d * math.sin(th)
    assert out[8] == pytest.approx(-2.0 * r * d * math.cos(th) * w)  # seat_ax
    # ... and the centripetal acceleration of the displaced point, -r^2 dy along the body y.
    ay_body = d * (math.cos(th) * a - math.sin(th) * w**2) - r**2 * dy
    az_body = d * (math.sin(th) * a + math.cos(th) * w**2)
    assert out[2] == pytest.approx(math.cos(th) * ay_body + math.sin(th) * az_body)
    assert out[7] == pytest.approx(math.cos(th) * r)  # the seat's yaw rate
    assert out[10] == pytest.approx(math.sin(th) * r)  # the seat's pitch rate


def test_vehicle_differentiates_the_tilt_command_like_its_first_order_hold():
    from vehicle_fmu.dynamics import OUTPUT_NAMES
    from vehicle_fmu.vehicle_slave import TILT_OUTPUTS, TILTED, TiltingSeatVehicle

    model = TiltingSeatVehicle(VehicleParams(tilt_axis_height=0.4))
    names = [*OUTPUT_NAMES, *TILT_OUTPUTS, *TILTED]
    u = np.zeros(7)
    x = model.initial_state()
    level = model.outputs(x, u)
    body = [level[names.index(n)] for n in SEAT_PORT]
    assert [level[names.index(f"tilted_{n}")] for n in SEAT_PORT] == body  # bit for bit
    h, ramp = 0.05, (0.0, 0.01, 0.02, 0.02)
    rates, accs = [], []
    for a, b in zip(ramp[:-1], ramp[1:]):
        u0, u1 = u.copy(), u.copy()
        u0[-1], u1[-1] = a, b
        x = model.step(x, u0, u1, h)
        y = model.outputs(x, u1)
        rates.append(y[names.index("seat_tilt_rate")])
        accs.append(y[names.index("seat_tilt_acc")])
        assert y[names.index("seat_tilt")] == b
        assert y[names.index("tilted_roll")] == pytest.approx(y[names.index("roll")] + b)
    assert rates == pytest.approx([0.2, 0.2, 0.0])  # the slopes of the hold, rad/s
    assert accs == pytest.approx([4.0, 0.0, -4.0])  # their changes over h, rad/s^2


def test_controller_port_table_is_the_controllers_and_feeds_from_vehicle_outputs():
    vehicle_outputs = {n for n, c, _ in conn.ROLE_PORTS["vehicle"] if c == "output"}
    assert {s for s, _ in conn.VEHICLE_TO_CONTROLLER} <= vehicle_outputs
    assert conn.CONTROLLER_COMMANDS == ("roll_moment_cmd", "seat_tilt_cmd")
    # the passenger gets the tilted seat's port where the vehicle has it, else the body's
    assert conn.seat_port_sources({"tilted_roll", "roll"})[4] == "tilted_roll"
    assert conn.seat_port_sources({"roll"}) == [s for s, _ in conn.VEHICLE_TO_PASSENGER]


def test_scenario_controller_table_is_parsed_and_checked():
    s = from_dict({"name": "x", "duration": 1.0,
                   "controller": {"fmu": "TiltingSeatController.fmu",
                                  "parameters": {"compensation": 0.5}}})
    assert s.controller_fmu == "TiltingSeatController.fmu"
    assert dict(s.controller) == {"compensation": 0.5}
    with pytest.raises(UserError, match="controller.fmu"):
        from_dict({"name": "x", "duration": 1.0, "controller": {"fmu": "nope"}})
    with pytest.raises(UserError, match=r"unknown key \[controller\] .gain.; known keys"):
        from_dict({"name": "x", "duration": 1.0,
                   "controller": {"fmu": "A.fmu", "gain": 1.0}})


# -- FMUs ----------------------------------------------------------------------------------

@pytest.mark.parametrize("name", CONTROLLERS)
def test_reference_controllers_pass_the_port_check(fmu_dir, name):
    report = check_fmu(fmu_dir / f"{name}.fmu", "controller")
    assert report.ok, report.text()


def test_an_fmu_without_the_controller_ports_is_refused_before_the_ride(fmu_dir):
    report = check_fmu(fmu_dir / "SVC.fmu", "controller")
    assert any("missing output 'roll_moment_cmd'" in p for p in report.problems)
    with pytest.raises(UserError, match="cannot be the controller FMU"):
        run_scenario(case(1.0, controller_fmu=str(fmu_dir / "SVC.fmu")), fmu_dir, build=False)


def test_passive_controller_reproduces_the_ride_without_one_bit_for_bit(fmu_dir):
    plain = run_scenario(case(60.0), fmu_dir, build=False)
    passive = controlled(60.0, fmu_dir, "PassiveController")
    assert passive.complete
    assert np.array_equal(plain.df["msi"].to_numpy(), passive.df["msi"].to_numpy())
    assert np.array_equal(plain.df["head_fy"].to_numpy(), passive.df["head_fy"].to_numpy())
    assert passive.summary["actuator_peak"] == 0.0


def test_high_gain_anti_roll_cuts_the_roll_by_the_hand_calculated_factor(fmu_dir):
    p = VehicleParams()
    arm = p.h_cg - p.h_rc
    # Passive roll stiffness (wheel rates at +-track/2 and the bars) less the pendulum term.
    k_net = (p.k_susp_f + p.k_susp_r) * p.track**2 / 2 + p.k_arb_f + p.k_arb_r \
        - p.m_sprung * p.gravity * arm
    k_roll = 200_000.0
    passive = run_scenario(case(60.0), fmu_dir, build=False)
    # Rate feedback is needed: without it the one-step loop delay (0.05 s) and the actuator
    # lag turn this stiffness into a saturating limit cycle near 2.8 Hz (docs/controllers.md).
    active = controlled(60.0, fmu_dir, "ActiveRollController", k_roll=k_roll, c_roll=5000.0)
    ratio = active.summary["roll_amplitude_deg"] / passive.summary["roll_amplitude_deg"]
    predicted = k_net / (k_net + k_roll)  # steady state: phi = m_s h' a_y / (K' + k_roll)
    assert ratio == pytest.approx(predicted, rel=0.10)
    peak = active.summary["actuator_peak"]
    assert 0.0 < peak <= 3000.0  # the controller's own magnitude limit
    assert active.summary["actuator_clipped_s"] == 0.0


def steady_turn(fmu_dir: Path, **params: float):
    s = from_dict({"name": "steady-turn", "duration": 25.0, "step": 0.05,
                   "vehicle": {"speed_kmh": 50.0},
                   "steering": {"kind": "ramp", "rate_deg_s": 1.0, "max_deg": 2.0,
                                "start_s": 1.0},
                   "controller": {"fmu": str(fmu_dir / "TiltingSeatController.fmu"),
                                  "parameters": params}})
    return run_scenario(s, fmu_dir, build=False, record_inputs=True)


def test_full_compensation_zeroes_the_lateral_force_in_the_tilted_seat(fmu_dir):
    r = steady_turn(fmu_dir, compensation=1.0, tilt_rate=0.1)
    assert r.complete, r.message
    end = r.df[r.df["time"] >= 22.0]
    # What the passenger is fed: seat-frame acceleration and roll (body roll + tilt).
    f_y = end["passenger.in.seat_ay"] + G * np.sin(end["passenger.in.roll"])
    a_y = end["lat_acc"].abs().mean()
    assert a_y > 1.5
    assert np.abs(f_y).max() < 0.05 * a_y
    assert end["seat_tilt"].mean() < 0.0  # into the (left) curve
    # The tilt rate never exceeds the actuator's 0.1 rad/s, and the ramp made it reach it.
    assert r.df["seat_tilt_rate"].abs().max() <= 0.1 * (1 + 1e-9)
    assert r.df["seat_tilt_rate"].abs().max() > 0.09


@pytest.fixture(scope="module")
def tilt_rides(fmu_dir):
    rides = {0.0: controlled(120.0, fmu_dir, "PassiveController")}
    for c in (0.25, 0.5, 1.0):
        rides[c] = controlled(120.0, fmu_dir, "TiltingSeatController", compensation=c)
    return rides


@pytest.mark.parametrize("c", (0.25, 0.5, 1.0))
def test_tilting_into_the_curve_lowers_msi_against_passive(tilt_rides, c):
    passive = tilt_rides[0.0].summary["msi_final"]
    tilted = tilt_rides[c].summary
    assert tilted["msi_final"] < passive
    assert tilted["actuator_peak"] <= VEHICLE_LIMITS["seat_tilt_cmd"]
    assert tilted["head_fy_rms"] < tilt_rides[0.0].summary["head_fy_rms"]


NAN_CORE = """
import math
import numpy as np
from controller_fmus.common.core import command_outputs


class NanModel:
    # State (moment, tilt, time): a finite state whose moment output turns NaN after 1 s.
    def initial_state(self):
        return np.zeros(3)

    def step(self, x, u0, u1, h):
        return np.array([0.0, 0.0, x[2] + h])

    def outputs(self, x, u):
        y = command_outputs(x)
        y[0] = math.nan if x[2] > 1.0 else 0.0
        return y
"""
NAN_SLAVE = """
from controller_fmus.common.slave_tables import INPUTS, OUTPUTS
from mscosim_slave.core_slave import CoreSlave
from nan_controller.core import NanModel


class NanController(CoreSlave):
    author = "test"
    description = "commands NaN after 1 s"
    INPUTS = INPUTS
    OUTPUTS = OUTPUTS

    def make_params(self, values):
        return None

    def make_model(self, params):
        return NanModel()
"""


def test_nan_command_stops_the_ride_naming_the_controller_and_keeps_rows(fmu_dir, tmp_path):
    from orchestrator.build.fmu_build import FmuSpec, build_fmu

    pkg = tmp_path / "nan_controller"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "core.py").write_text(NAN_CORE)
    (pkg / "nan_controller_slave.py").write_text(NAN_SLAVE)
    fmu = build_fmu(FmuSpec("NanController", "nan_controller", "nan_controller_slave.py", 0.05,
                            10.0, extra_packages=("controller_fmus.common",), source_dir=str(pkg)),
                    tmp_path)
    assert check_fmu(fmu, "controller").ok
    r = run_scenario(case(5.0, controller_fmu=str(fmu)), fmu_dir, build=False)
    assert not r.complete
    assert "NanController.fmu" in r.message and "refused" in r.message
    assert "roll_moment_cmd = nan" in r.message
    assert 0.85 < r.df["time"].iloc[-1] <= 1.0  # rows up to the refusal (at 1 s) are kept
    assert np.isfinite(r.df["msi"].to_numpy()).all()


def test_commands_over_the_cars_limit_are_clipped_and_reported(fmu_dir):
    r = controlled(20.0, fmu_dir, "ActiveRollController", k_roll=2e6, roll_moment_peak=1e5,
                   roll_moment_rate=1e7)
    assert r.complete
    assert r.df["roll_moment_cmd"].abs().max() == VEHICLE_LIMITS["roll_moment_cmd"]
    assert r.summary["actuator_clipped_s"] > 0.0


@pytest.mark.slow  #
def test_optimize_finds_the_fine_scan_optimum(fmu_dir, tmp_path):
    from orchestrator.studies.optimize import optimize

    s = case(10.0)
    fmu = fmu_dir / "TiltingSeatController.fmu"
    scan = np.round(np.arange(0.5, 1.11, 0.1), 3)
    values = [controlled(10.0, fmu_dir, "TiltingSeatController",
                         compensation=float(c)).summary["msi_final"] for c in scan]
    best_scan = float(scan[int(np.argmin(values))])
    assert 0.5 < best_scan < 1.1  # interior: the scan brackets the optimum
    report = optimize(s, fmu, fmu_dir, {"compensation": (0.5, 1.1)}, "msi_final", [], 10,
                      tmp_path)
    assert abs(report["best_params"]["compensation"] - best_scan) <= 0.1
    assert report["best_value"] <= min(values) * 1.05
    # The re-run (this process) reproduces the trial (a worker process) to rounding.
    assert report["rerun_value"] == pytest.approx(report["best_value"], rel=RIDE_RTOL)
    assert (tmp_path / "trials.csv").is_file() and (tmp_path / "convergence.png").is_file()
    again = optimize(s, fmu, fmu_dir, {"compensation": (0.5, 1.1)}, "msi_final", [], 10,
                     tmp_path)
    assert again["trials"] == 10  # resumed: nothing new to run


def test_optimize_refuses_bad_arguments_before_any_ride(fmu_dir, tmp_path):
    from orchestrator.studies.optimize import optimize, parse_constraints, parse_vary

    with pytest.raises(UserError, match="NAME=LO:HI"):
        parse_vary(["k_roll=5"])
    with pytest.raises(UserError, match="LO < HI"):
        parse_vary(["k_roll=5:1"])
    with pytest.raises(UserError, match="KEY<=VALUE"):
        parse_constraints(["actuator_peak < 3000"])
    assert parse_constraints(["actuator_peak<=3000"])[0].violation({"actuator_peak": 3500}) \
        == 500.0
    with pytest.raises(UserError, match="has no parameter 'gain'"):
        optimize(case(1.0), fmu_dir / "ActiveRollController.fmu", fmu_dir,
                 {"gain": (0.0, 1.0)}, "msi_final", [], 2, tmp_path)
    assert not (tmp_path / "optuna.db").exists()


def test_compare_puts_rides_side_by_side(fmu_dir, tmp_path):
    from orchestrator.studies.compare import compare

    scenarios = [ROOT / "scenarios" / "controllers" / f"case2-2-{n}.toml"
                 for n in ("passive", "tilt-1.0")]
    table = compare(scenarios, fmu_dir, tmp_path, 5.0)
    assert list(table["ride"].str.split("; ", regex=False).str[2]) == ["PassiveController",
                                                          "TiltingSeatController "
                                                          "(compensation=1)"]
    assert table["msi_final"].iloc[1] < table["msi_final"].iloc[0]
    assert (tmp_path / "compare.md").read_text().count("\n") == 4
    assert (tmp_path / "compare_msi.png").stat().st_size > 1000
