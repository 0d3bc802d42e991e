"""Grade and bank in the vehicle core: a car held on a hill, a banked curve at its balance
speed, coast-down on a grade against the ODE, and a level road bit for bit as before."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vehicle_fmu.dynamics import INPUT_NAMES, OUTPUT_NAMES, STATE_NAMES, VehicleModel
from vehicle_fmu.params import VehicleParams

ST = {n: i for i, n in enumerate(STATE_NAMES)}
OUT = {n: i for i, n in enumerate(OUTPUT_NAMES)}
GRADE_6 = math.atan(0.06)  # rad, a 6 % grade


def road_input(steer: float = 0.0, ax_cmd: float = 0.0, grade: float = 0.0,
               bank: float = 0.0) -> list[float]:
    u = [0.0] * len(INPUT_NAMES)
    u[INPUT_NAMES.index("steer")] = steer
    u[INPUT_NAMES.index("ax_cmd")] = ax_cmd
    u[INPUT_NAMES.index("road_grade")] = grade
    u[INPUT_NAMES.index("road_bank")] = bank
    return u


def settle(model: VehicleModel, u: list[float], seconds: float, h: float = 0.01,
           x: np.ndarray | None = None) -> tuple[np.ndarray, list[float]]:
    """State after ``seconds`` of a constant input, and the largest speed on the way."""
    x = model.initial_state() if x is None else x
    speeds = []
    for _ in range(round(seconds / h)):
        x = model.step(x, u, u, h)
        speeds.append(float(x[ST["speed"]]))
    return x, speeds


def passenger_fx(y: np.ndarray, g: float) -> float:
    """The fore-aft specific force a passenger's gravity model reads from the port (the seat
    inertial acceleration plus the reaction to gravity, -g sin(pitch), pitch to the level)."""
    return float(y[OUT["seat_ax"]] - g * math.sin(y[OUT["pitch"]]))


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["uphill", "downhill"])
def test_a_car_standing_on_a_6_percent_grade_is_held_and_feels_it(sign: float) -> None:
    """At rest on a 6 % grade the car stays put (the brakes hold, ax_cmd = 0); the seat feels
    +g sin(grade) fore-aft facing uphill and -g sin(grade) facing downhill (0.586 m/s^2),
    less the body's own pitch on its springs; the loads carry m g cos(grade) and shift
    downhill by the weight's fore-aft part at the CG height."""
    p = VehicleParams(initial_speed=0.0)
    model = VehicleModel(p)
    grade = sign * GRADE_6
    x, speeds = settle(model, road_input(grade=grade), 20.0)
    assert max(speeds) == 0.0
    y = model.outputs(x, road_input(grade=grade))
    g = p.gravity
    body_pitch = float(y[OUT["pitch"]] + grade)  # on the springs: nose up facing uphill
    assert -sign * body_pitch > 0.0
    assert abs(body_pitch) < math.radians(0.1)  # 1.5 deg/g x 0.06 g = 0.09 deg
    assert passenger_fx(y, g) == pytest.approx(g * math.sin(grade - body_pitch), abs=1e-9)
    # The body's 0.1 deg on its springs adds 0.017 m/s^2 to the road's 0.5865.
    assert passenger_fx(y, g) == pytest.approx(sign * 0.5865, abs=0.02)
    loads = [float(y[OUT[f"fz_{c}"]]) for c in ("fl", "fr", "rl", "rr")]
    assert sum(loads) == pytest.approx(p.m_total * g * math.cos(grade), rel=1e-9)
    rear_gain = (loads[2] + loads[3]) - p.m_total * g * math.cos(grade) * p.a / p.wheelbase
    weight_moment = (p.m_sprung * p.h_cg + p.m_unsprung * p.wheel_radius) * g * math.sin(grade)
    assert rear_gain == pytest.approx(weight_moment / p.wheelbase, rel=0.05)


def steady_right_turn(model: VehicleModel, radius: float, bank: float) -> np.ndarray:
    """State of a steady right turn of ``radius`` (m) at the model's speed: the steer found by
    the secant method on the yaw rate."""
    speed = model.params.initial_speed
    target = -speed / radius

    def yaw_rate(steer: float) -> float:
        x, _ = settle(model, road_input(steer=steer, bank=bank), 8.0, 0.02)
        return float(x[ST["yaw_rate"]])

    s0, s1 = -model.params.wheelbase / radius, -1.2 * model.params.wheelbase / radius
    r0, r1 = yaw_rate(s0), yaw_rate(s1)
    for _ in range(4):
        s0, s1, r0 = s1, s1 + (target - r1) * (s1 - s0) / (r1 - r0), r1
        r1 = yaw_rate(s1)
    x, _ = settle(model, road_input(steer=s1, bank=bank), 8.0, 0.02)
    assert float(x[ST["yaw_rate"]]) == pytest.approx(target, rel=1e-4)
    return model.outputs(x, road_input(steer=s1, bank=bank))


def test_a_curve_banked_for_its_speed_has_no_lateral_specific_force() -> None:
    """R = 100 m at U = 12 m/s banked at atan(U^2/(g R)) = 8.4 deg: the lateral specific force
    at the CG is g (sin(bank) - tan(bank)) = -0.016 m/s^2, the remainder of the road plane's
    tilt (the model turns in the road's plane), against 1.44 m/s^2 on a level road; the body
    hardly rolls on its springs."""
    p = VehicleParams(initial_speed=12.0)
    model = VehicleModel(p)
    radius, g = 100.0, p.gravity
    bank = math.atan(p.initial_speed**2 / (g * radius))
    level = steady_right_turn(model, radius, 0.0)
    banked = steady_right_turn(model, radius, bank)

    def road_lateral_force(y: np.ndarray, bank: float) -> float:
        """m/s^2, lateral specific force in the road's axes (the body's roll on its springs
        left out): what the tyres must carry per unit mass."""
        return float(y[OUT["lat_acc"]] + g * math.cos(y[OUT["pitch"]]) * math.sin(bank))

    assert road_lateral_force(level, 0.0) == pytest.approx(-1.44, abs=0.01)
    assert road_lateral_force(banked, bank) == pytest.approx(
        g * (math.sin(bank) - math.tan(bank)), abs=2e-3)
    body_roll = float(banked[OUT["roll"]] - bank)
    assert abs(body_roll) < 0.05 * abs(float(level[OUT["roll"]]))


@pytest.mark.parametrize("grade", [GRADE_6, -GRADE_6], ids=["uphill", "downhill"])
def test_coast_down_on_a_grade_follows_the_ode(grade: float) -> None:
    """Coasting (no feed-forward, ax_cmd = 0) up and down a 6 % grade: m dU/dt = -1/2 rho
    C_d A U^2 - f_r m g cos(grade) - m g sin(grade), solved by scipy to 1e-11."""
    p = VehicleParams(initial_speed=20.0, road_load_feedforward=0.0)
    model = VehicleModel(p)
    g, m = p.gravity, p.m_total

    def ode(_t: float, v: np.ndarray) -> list[float]:
        return [-(0.5 * p.air_density * p.drag_area * v[0] ** 2
                  + p.f_roll * m * g * math.cos(grade) + m * g * math.sin(grade)) / m]

    times = np.arange(1, 21) * 1.0  # uphill, the car stops after 27 s
    exact = solve_ivp(ode, (0.0, 20.0), [20.0], t_eval=times, rtol=1e-11, atol=1e-11).y[0]
    x, u, model_speeds = model.initial_state(), road_input(grade=grade), []
    for _ in times:
        x, _ = settle(model, u, 1.0, 0.05, x)
        model_speeds.append(float(x[ST["speed"]]))
    # RK4 on the smooth road-load ODE at 0.025 s substeps: ~1e-9 m/s.
    np.testing.assert_allclose(model_speeds, exact, rtol=0, atol=1e-7)


def test_a_level_road_gives_the_results_of_the_model_without_the_inputs_bit_for_bit() -> None:
    """Zero grade and bank, given or left out of the input vector: the same state and outputs
    to the last bit."""
    model = VehicleModel(VehicleParams(initial_speed=20.0))
    full, short = model.initial_state(), model.initial_state()
    for k in range(300):
        steer = 0.03 * math.sin(0.5 * k * 0.02)
        u_full = road_input(steer=steer, ax_cmd=-0.5)
        u_short = u_full[:6]
        full = model.step(full, u_full, u_full, 0.02)
        short = model.step(short, u_short, u_short, 0.02)
    assert full.tobytes() == short.tobytes()
    assert model.outputs(full, road_input(ax_cmd=-0.5)).tobytes() == model.outputs(
        short, [0.0, 0.0, 0.0, 0.0, -0.5, 0.0]).tobytes()
