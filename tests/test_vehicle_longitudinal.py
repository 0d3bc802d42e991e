"""Longitudinal dynamics and pitch of the vehicle core: braking, coast-down, combined slip,
pitch gradient, standstill, and the constant-speed cases against the model before them."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vehicle_fmu.dynamics import OUTPUT_NAMES, STATE_NAMES, VehicleModel
from vehicle_fmu.params import VehicleParams

ST = {n: i for i, n in enumerate(STATE_NAMES)}
OUT = {n: i for i, n in enumerate(OUTPUT_NAMES)}
BASELINE = Path(__file__).parent / "data" / "vehicle_constant_speed_baseline.json"


def drive(model: VehicleModel, u: list[float], seconds: float, h: float = 0.01,
          x: np.ndarray | None = None) -> np.ndarray:
    x = model.initial_state() if x is None else x
    for _ in range(round(seconds / h)):
        x = model.step(x, u, u, h)
    return x


def test_straight_braking_stops_at_the_kinematic_distance_and_stays_stopped() -> None:
    """100 km/h, 6 m/s^2 on mu = 0.9. With the actuator lag tau, a(t) = a (1 - exp(-t/tau)):
    the car stops at U^2/(2a) + U tau - a tau^2/2 (to exp(-T/tau) ~ 1e-11)."""
    p = VehicleParams(initial_speed=100.0 / 3.6, mu=0.9)
    model = VehicleModel(p)
    u = [0.0, 0.0, 0.0, 0.0, -6.0, 0.0]
    x, h, t, stopped_at = model.initial_state(), 0.001, 0.0, None
    while stopped_at is None:
        x = model.step(x, u, u, h)
        t += h
        if x[ST["speed"]] == 0.0:
            stopped_at = x[ST["x"]]
    speed, a, tau = p.initial_speed, 6.0, p.tau_ax
    expected = speed**2 / (2 * a) + speed * tau - a * tau**2 / 2
    # The closed form assumes the lag's exponential as a linear ramp over tau; the model
    # integrates the exponential, 1e-4 apart here (h = 1 ms).
    assert stopped_at == pytest.approx(expected, rel=1e-4)
    assert t == pytest.approx(speed / a + tau, abs=0.01)
    # Braking on: it stays where it stopped, speed exactly 0, nothing oscillates.
    x = drive(model, u, 10.0, 0.05, x)
    assert x[ST["speed"]] == 0.0
    assert x[ST["x"]] == pytest.approx(stopped_at, abs=1e-9)
    assert abs(x[ST["pitch_rate"]]) < 1e-6


def test_coast_down_follows_the_road_load_ode() -> None:
    p = VehicleParams(initial_speed=100.0 / 3.6, road_load_feedforward=0.0)
    model = VehicleModel(p)
    x = model.initial_state()
    times, speeds = [], []
    for k in range(600):
        x = model.step(x, [0.0] * 6, [0.0] * 6, 0.1)
        times.append((k + 1) * 0.1)
        speeds.append(x[ST["speed"]])

    def road_load(_t: float, v: np.ndarray) -> list[float]:
        drag = 0.5 * p.air_density * p.drag_area * v[0] ** 2
        return [-(drag + p.f_roll * p.m_total * p.gravity) / p.m_total]

    sol = solve_ivp(road_load, (0.0, 60.0), [p.initial_speed], t_eval=times, rtol=1e-10)
    np.testing.assert_allclose(speeds, sol.y[0], rtol=0.01)
    assert speeds[-1] < 0.95 * p.initial_speed  # it really coasted


def test_pitch_gradient_in_steady_braking_is_typical_and_nose_down() -> None:
    model = VehicleModel(VehicleParams(initial_speed=100.0 / 3.6))
    u = [0.0, 0.0, 0.0, 0.0, -3.0, 0.0]
    y = model.outputs(drive(model, u, 3.0), u)
    assert y[OUT["long_acc"]] == pytest.approx(-3.0, rel=1e-3)
    gradient = math.degrees(y[OUT["pitch"]]) / (-y[OUT["long_acc"]] / 9.81)
    assert 1.0 <= gradient <= 2.0
    assert gradient == pytest.approx(1.53, abs=0.02)  # docs/vehicle.md
    # Accelerating pitches the nose up.
    u = [0.0, 0.0, 0.0, 0.0, 1.5, 0.0]
    assert model.outputs(drive(model, u, 3.0), u)[OUT["pitch"]] < 0.0


def test_braking_in_a_turn_lowers_the_lateral_force_against_pure_cornering() -> None:
    """One steady limit turn at 80 km/h, the same state evaluated with the brakes asking for
    nothing, 3, 6 and mu g m/s^2: the lateral acceleration falls, the friction ellipse holds."""
    p = VehicleParams(initial_speed=80.0 / 3.6)
    model = VehicleModel(p)
    steer = [math.radians(3.0), 0.0, 0.0, 0.0, 0.0, 0.0]
    turning = drive(model, steer, 5.0)
    lat = []
    for brake in (0.0, 3.0, 6.0, p.mu * p.gravity):
        x = turning.copy()
        x[ST["ax_act"]] = -brake
        y = model.outputs(x, steer)
        lat.append(y[OUT["lat_acc"]])
        for c in ("fl", "fr", "rl", "rr"):
            fx, fy, fz = y[OUT[f"fx_{c}"]], y[OUT[f"fy_{c}"]], y[OUT[f"fz_{c}"]]
            assert math.hypot(fx, fy) <= p.mu * fz * (1 + 1e-12)
    assert lat[0] > 5.5  # a turn near the limit (mu g = 8.8 m/s^2, Dugoff saturating)
    assert lat[0] > lat[1] > lat[2] > lat[3]
    assert lat[3] < 0.35 * lat[0]  # braking at the limit leaves little for cornering


def test_gentle_braking_in_a_gentle_turn_keeps_the_lateral_force() -> None:
    """In Dugoff's linear range the forces do not interact (f(lambda) = 1)."""
    model = VehicleModel(VehicleParams(initial_speed=50.0 / 3.6))
    steer = [math.radians(1.0), 0.0, 0.0, 0.0, 0.0, 0.0]
    x = drive(model, steer, 5.0)
    pure = model.outputs(x, steer)
    x[ST["ax_act"]] = -1.0
    braked = model.outputs(x, steer)
    for c in ("rl", "rr"):
        assert braked[OUT[f"fy_{c}"]] == pure[OUT[f"fy_{c}"]]


def test_stopped_car_is_not_pushed_by_steering_and_restarts() -> None:
    model = VehicleModel(VehicleParams(initial_speed=0.0))
    u = [math.radians(20.0), 0.0, 0.0, 0.0, 0.0, 0.0]
    x = drive(model, u, 5.0, 0.05)
    assert np.all(x[[ST["lat_vel"], ST["yaw_rate"], ST["speed"], ST["x"], ST["y"]]] == 0.0)
    go = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    x = drive(model, go, 10.0, 0.05, x)
    assert x[ST["speed"]] == pytest.approx(10.0 - model.params.tau_ax, rel=1e-3)


def test_a_city_stop_and_go_never_reverses_or_blows_up() -> None:
    model = VehicleModel(VehicleParams(initial_speed=8.0))
    x = model.initial_state()
    for k in range(1200):  # 60 s of alternating 2 m/s^2 and -3 m/s^2, with steering
        t = k * 0.05
        cmd = 2.0 if (t // 6) % 2 else -3.0
        u = [math.radians(5.0) * math.sin(0.5 * t), 0.0, 0.0, 0.0, cmd, 0.0]
        x = model.step(x, u, u, 0.05)
        assert x[ST["speed"]] >= 0.0
    assert np.all(np.isfinite(x))


def test_active_roll_moment_rolls_the_body_by_the_roll_stiffness() -> None:
    p = VehicleParams()
    model = VehicleModel(p)
    moment = 2000.0
    x = drive(model, [0.0, 0.0, 0.0, 0.0, 0.0, moment], 5.0)
    # Static: K_phi phi = M + m_s g (h_cg - h_rc) phi.
    expected = moment / (p.roll_stiffness - p.m_sprung * p.gravity * p.roll_arm)
    assert x[ST["roll"]] == pytest.approx(expected, rel=1e-4)


def _baseline_errors(name: str, case: dict) -> dict[str, tuple[float, float]]:
    model = VehicleModel(VehicleParams(initial_speed=case["speed_kmh"] / 3.6))
    x, u0, h = model.initial_state(), [0.0] * 4, 0.05
    got: dict[str, list[float]] = {k: [] for k in ("lat_acc", "roll", "yaw_rate")}
    for k in range(800):
        u1 = [math.radians(case["amplitude_deg"]) * math.sin(2 * math.pi * 0.3 * (k + 1) * h),
              0.0, 0.0, 0.0]
        x = model.step(x, u0, u1, h)
        u0 = u1
        if (k + 1) % 10 == 0:
            y = model.outputs(x, u1)
            for key in got:
                got[key].append(y[OUT[key]])
    errors = {}
    for key, values in got.items():
        new, old = np.array(values), np.array(case[key])
        rms = float(np.sqrt(np.mean((new - old) ** 2) / np.mean(old**2)))
        amp = float(np.ptp(new[40:]) / np.ptp(old[40:]) - 1.0)
        errors[key] = (rms, amp)
    return errors


@pytest.mark.parametrize("name", ["CASE1-1", "CASE1-2", "CASE1-3", "CASE1-4", "CASE2-1",
                                  "CASE2-2", "CASE2-3"])
def test_constant_speed_cases_keep_the_motion_of_the_model_before_pitch(name: str) -> None:
    """Speed hold (ax_cmd = 0) against the constant-speed model of commit ccd5543.

    In Dugoff's linear range (lateral acceleration amplitude below ~4 m/s^2) the motion is
    unchanged within 0.1 %. In the saturated cases the pitch degree of freedom and the
    longitudinal load transfer of the kinematic acceleration -V r (which the constant-speed
    model ignored) shift the loads the saturated tyres depend on: lateral acceleration and
    roll amplitudes by up to 0.5 %
    and 1 % r.m.s. (docs/vehicle.md); the yaw rate of CASE1-4 by 0.8 %."""
    case = json.loads(BASELINE.read_text())["cases"][name]
    errors = _baseline_errors(name, case)
    linear = name in ("CASE1-1", "CASE1-2", "CASE2-1")
    for key, (rms, amp) in errors.items():
        assert rms < (1e-3 if linear else 0.012), (key, rms)
        assert abs(amp) < (1e-3 if linear else 0.01), (key, amp)
