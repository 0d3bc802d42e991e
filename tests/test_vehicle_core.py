"""Tests of the four-wheel vehicle physics core (vehicle_fmu, no FMI)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from vehicle_fmu import bicycle
from vehicle_fmu.calibration import lat_acc_amplitude, steer_amplitude_for_lat_acc
from vehicle_fmu.dugoff import lateral_force, lateral_force_scalar, tyre_forces
from vehicle_fmu.dynamics import (
    DEFAULT_MAX_SUBSTEP,
    INPUT_NAMES,
    OUTPUT_NAMES,
    STATE_NAMES,
    VehicleModel,
    derivatives,
    initial_state,
    outputs,
    step,
)
from vehicle_fmu.params import VehicleParams
from vehicle_fmu.seat import seat_acceleration, seat_velocity

#: Compared with stored data and closed forms; CI runs them again on an emulated CPU.
pytestmark = pytest.mark.numerics

G = 9.81
OUT = {name: i for i, name in enumerate(OUTPUT_NAMES)}
ST = {name: i for i, name in enumerate(STATE_NAMES)}
Input = Callable[[float], list[float]]


def simulate(
    p: VehicleParams, u_of_t: Input, t_end: float, h: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Run the core with communication step h; return times, states and outputs after each step."""
    model = VehicleModel(p)
    n = round(t_end / h)
    x = model.initial_state()
    u0 = u_of_t(0.0)
    times = np.empty(n)
    states = np.empty((n, len(STATE_NAMES)))
    outs = np.empty((n, len(OUTPUT_NAMES)))
    for k in range(n):
        t1 = (k + 1) * h
        u1 = u_of_t(t1)
        x = model.step(x, u0, u1, h)
        u0 = u1
        times[k] = t1
        states[k] = x
        outs[k] = model.outputs(x, u1)
    return times, states, outs


def ramp_steer(delta: float, ramp: float = 0.5) -> Input:
    return lambda t: [delta * min(t / ramp, 1.0), 0.0, 0.0, 0.0]


def sine_steer(amplitude: float, frequency: float) -> Input:
    return lambda t: [amplitude * math.sin(2.0 * math.pi * frequency * t), 0.0, 0.0, 0.0]


# --- interface -------------------------------------------------------------------------------


def test_port_names_follow_the_interface() -> None:
    assert INPUT_NAMES == ("steer", "ext_force_y", "ext_force_z", "ext_moment_x", "ax_cmd",
                           "roll_moment_cmd", "road_grade", "road_bank")
    assert STATE_NAMES == (
        "lat_vel", "yaw_rate", "roll_rate", "roll", "heave_vel", "heave", "yaw", "x", "y",
        "speed", "pitch_rate", "pitch", "ax_act",
    )  # fmt: skip
    assert OUTPUT_NAMES[:10] == (
        "seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate", "roll_acc",
        "yaw_rate", "lat_acc", "lat_vel",
    )  # fmt: skip
    assert len(set(OUTPUT_NAMES)) == len(OUTPUT_NAMES)
    fields = VehicleParams.__dataclass_fields__
    for name in ("initial_speed", "mu", "seat_x", "seat_y", "seat_z"):
        assert name in fields


# --- static equilibrium ----------------------------------------------------------------------


def test_static_wheel_loads_sum_to_weight_and_split_by_axle_position() -> None:
    p = VehicleParams()
    x0 = initial_state(p)
    u = [0.0, 0.0, 0.0, 0.0]
    out = outputs(x0, u, p)
    loads = out[[OUT["fz_fl"], OUT["fz_fr"], OUT["fz_rl"], OUT["fz_rr"]]]
    assert np.sum(loads) == pytest.approx(p.m_total * p.gravity, rel=1e-12)
    front = loads[0] + loads[1]
    assert front / np.sum(loads) == pytest.approx(p.b / p.wheelbase, rel=1e-12)
    assert loads[0] == loads[1] and loads[2] == loads[3]
    # The initial state is an equilibrium: nothing moves but the car along its path.
    dx = derivatives(x0, u, p)
    assert np.all(dx[: ST["x"]] == 0.0)
    assert dx[ST["x"]] == p.initial_speed and dx[ST["y"]] == 0.0


def test_straight_driving_stays_straight_for_60_s() -> None:
    p = VehicleParams()
    _, states, outs = simulate(p, lambda t: [0.0, 0.0, 0.0, 0.0], 60.0, 0.02)
    moving = [ST[n] for n in ("lat_vel", "yaw_rate", "roll_rate", "roll", "heave_vel", "heave")]
    assert np.max(np.abs(states[:, moving])) == 0.0
    assert np.max(np.abs(states[:, [ST["yaw"], ST["y"]]])) == 0.0
    assert states[-1, ST["x"]] == pytest.approx(60.0 * p.initial_speed, rel=1e-12)
    assert np.max(np.abs(outs[:, [OUT["seat_ay"], OUT["seat_az"], OUT["lat_acc"]]])) == 0.0


def test_every_mode_is_damped_back_to_straight_driving() -> None:
    model = VehicleModel(VehicleParams())
    x = model.initial_state()
    x[[ST["lat_vel"], ST["yaw_rate"], ST["roll_rate"], ST["roll"], ST["heave_vel"]]] = [
        0.5, 0.2, 0.3, 0.05, 0.2,
    ]  # fmt: skip
    x[ST["heave"]] = -0.03
    u = [0.0, 0.0, 0.0, 0.0]
    for _ in range(500):  # 10 s
        x = model.step(x, u, u, 0.02)
    assert np.max(np.abs(x[: ST["yaw"]])) < 1e-5


# --- symmetry --------------------------------------------------------------------------------


def test_mirrored_inputs_give_exactly_mirrored_motion() -> None:
    p = VehicleParams(seat_x=0.3, seat_y=0.0, seat_z=0.2)

    def u_left(t: float) -> list[float]:
        delta = math.radians(6.0) * math.sin(2.0 * math.pi * 0.4 * t) + math.radians(2.0)
        return [
            delta,
            60.0 * math.sin(t),
            -700.0 + 40.0 * math.cos(3.0 * t),
            25.0 * math.sin(2 * t),
        ]

    def u_right(t: float) -> list[float]:
        d, fy, fz, mx = u_left(t)
        return [-d, -fy, fz, -mx]

    _, xa, oa = simulate(p, u_left, 12.0, 0.02)
    _, xb, ob = simulate(p, u_right, 12.0, 0.02)
    odd = [ST[n] for n in ("lat_vel", "yaw_rate", "roll_rate", "roll", "yaw", "y")]
    even = [ST[n] for n in ("heave_vel", "heave", "x")]
    assert np.max(np.abs(xa[:, odd])) > 0.05  # the run is not trivially zero
    assert np.array_equal(xa[:, odd], -xb[:, odd])
    assert np.array_equal(xa[:, even], xb[:, even])
    # Left and right wheels swap.
    for left, right in (("fz_fl", "fz_fr"), ("fz_rl", "fz_rr")):
        assert np.array_equal(oa[:, OUT[left]], ob[:, OUT[right]])
    assert np.array_equal(oa[:, OUT["fy_fl"]], -ob[:, OUT["fy_fr"]])


# --- steady cornering against the linear references ------------------------------------------


@pytest.mark.parametrize("kmh", [30.0, 50.0, 80.0])
def test_small_steady_steering_matches_the_bicycle_model(kmh: float) -> None:
    p = VehicleParams(initial_speed=kmh / 3.6)
    # About 0.5 m/s^2, well inside Dugoff's linear range.
    delta = 0.5 / bicycle.lat_acc_gain(p)
    _, states, outs = simulate(p, ramp_steer(delta), 15.0, 0.02)
    model = VehicleModel(p)
    dx = model.derivatives(states[-1], [delta, 0.0, 0.0, 0.0])
    assert np.max(np.abs(dx[: ST["yaw"]])) < 1e-9, "not in steady state"
    r = outs[-1, OUT["yaw_rate"]]
    gain = r / delta
    assert gain == pytest.approx(bicycle.yaw_rate_gain(p), rel=0.01)
    # Understeer: below the neutral-steer gain U / L (and by the bicycle model's margin).
    neutral = bicycle.neutral_yaw_rate_gain(p)
    assert gain < neutral
    assert (neutral - gain) / (neutral - bicycle.yaw_rate_gain(p)) == pytest.approx(1.0, abs=0.1)
    assert outs[-1, OUT["lat_acc"]] == pytest.approx(p.initial_speed * r, rel=0.01)


def test_understeer_parameters_make_a_mildly_understeering_car() -> None:
    p = VehicleParams()
    assert p.c_r * p.b > p.c_f * p.a
    assert 0.5 < bicycle.understeer_gradient_deg_per_g(p) < 4.0


def test_roll_gradient_is_typical_of_a_sedan_and_matches_the_roll_equation() -> None:
    p = VehicleParams()
    delta = 2.0 / bicycle.lat_acc_gain(p)  # ~2 m/s^2
    _, _, outs = simulate(p, ramp_steer(delta), 12.0, 0.02)
    ay = outs[-1, OUT["lat_acc"]]
    gradient = math.degrees(outs[-1, OUT["roll"]]) / (ay / p.gravity)
    assert 3.0 <= gradient <= 7.0
    assert gradient > 0.0  # left turn, body rolls to the right (positive roll)
    assert gradient == pytest.approx(bicycle.roll_gradient_deg_per_g(p), rel=0.01)


def test_steady_load_transfer_is_the_whole_car_moment_balance() -> None:
    p = VehicleParams()
    delta = math.radians(3.0)  # ~3 m/s^2, inner front tyre partly saturated
    _, _, outs = simulate(p, ramp_steer(delta), 12.0, 0.02)
    o = outs[-1]
    half = p.track / 2.0
    moment = half * (o[OUT["fz_fl"]] - o[OUT["fz_fr"]] + o[OUT["fz_rl"]] - o[OUT["fz_rr"]])
    ay = o[OUT["lat_acc"]]
    expected = -(p.m_sprung * p.h_cg + p.m_unsprung * p.wheel_radius) * ay - (
        p.m_sprung * p.gravity * p.roll_arm * o[OUT["roll"]]
    )
    assert moment == pytest.approx(expected, rel=0.005)
    total = o[OUT["fz_fl"]] + o[OUT["fz_fr"]] + o[OUT["fz_rl"]] + o[OUT["fz_rr"]]
    assert total == pytest.approx(p.m_total * p.gravity, rel=1e-9)


def test_large_steering_saturates_at_the_friction_limit() -> None:
    p = VehicleParams(initial_speed=80.0 / 3.6)
    _, states, outs = simulate(p, ramp_steer(math.radians(15.0), ramp=0.1), 10.0, 0.02)
    assert np.all(np.isfinite(states)) and np.all(np.isfinite(outs))
    ay = np.abs(outs[:, OUT["lat_acc"]])
    assert ay.max() < 1.05 * p.mu * p.gravity
    # The linear model would ask for ~30 m/s^2; the tyres must be what limits it.
    assert bicycle.lat_acc_gain(p) * math.radians(15.0) > 3.0 * p.mu * p.gravity
    assert ay.max() > 0.7 * p.mu * p.gravity
    for corner in ("fl", "fr", "rl", "rr"):
        assert np.all(np.abs(outs[:, OUT["fy_" + corner]]) <= p.mu * outs[:, OUT["fz_" + corner]])


# --- seat port -------------------------------------------------------------------------------


def test_seat_on_the_cg_reports_the_cg_motion() -> None:
    p = VehicleParams(seat_x=0.0, seat_y=0.0, seat_z=0.0)
    _, states, o = simulate(p, sine_steer(math.radians(5.0), 0.3), 8.0, 0.02)
    assert np.array_equal(o[:, OUT["seat_vy"]], o[:, OUT["lat_vel"]])
    assert np.array_equal(o[:, OUT["seat_vz"]], o[:, OUT["heave_vel"]])
    assert np.all(o[:, OUT["seat_vx"]] == p.initial_speed)
    p_w = o[:, OUT["roll_rate"]] * o[:, OUT["heave_vel"]]
    p_v = o[:, OUT["roll_rate"]] * o[:, OUT["lat_vel"]]
    # lat_acc is the interface's dV/dt + U r; the seat's inertial acceleration also holds the
    # second-order -p W of the rotating axes (and +p V vertically).
    np.testing.assert_allclose(o[:, OUT["seat_ay"]], o[:, OUT["lat_acc"]] - p_w, atol=1e-12)
    np.testing.assert_allclose(o[:, OUT["seat_az"]], o[:, OUT["heave_acc"]] + p_v, atol=1e-12)
    assert np.max(np.abs(p_w)) < 1e-3 * np.max(np.abs(o[:, OUT["lat_acc"]]))
    np.testing.assert_array_equal(o[:, OUT["roll"]], states[:, ST["roll"]])


def _skew(w: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def test_seat_motion_matches_finite_differences_of_the_seat_position() -> None:
    """Integrate the body's attitude R and CG position P from the model's body-axis velocity
    (U, V, W) and rate (p, 0, r), then difference the seat point P + R r_s in time.

    The pitch inertia is made huge so the body does not pitch: the pitch terms of the transfer
    are checked against a general rigid-body formula in the next test."""
    r_s = np.array([0.8, -0.5, 0.4])
    p = VehicleParams(seat_x=r_s[0], seat_y=r_s[1], seat_z=r_s[2], j_y=1e15)
    model = VehicleModel(p)

    def u_of_t(t: float) -> list[float]:
        # 2 deg at 1 Hz: linear tyre range (smooth RHS), brisk roll and yaw accelerations.
        return [math.radians(2.0) * math.sin(2.0 * math.pi * t), 30.0, -300.0, 10.0]

    def rhs(t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        x = y[:13]
        rot = y[13:22].reshape(3, 3)
        omega = np.array([x[ST["roll_rate"]], 0.0, x[ST["yaw_rate"]]])
        vel = np.array([p.initial_speed, x[ST["lat_vel"]], x[ST["heave_vel"]]])
        return np.concatenate(
            [model.derivatives(x, u_of_t(t)), (rot @ _skew(omega)).ravel(), rot @ vel]
        )

    y0 = np.concatenate([model.initial_state(), np.eye(3).ravel(), np.zeros(3)])
    sol = solve_ivp(rhs, (0.0, 3.0), y0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    assert sol.success

    def seat_position(t: float) -> NDArray[np.float64]:
        y = sol.sol(t)
        return y[22:25] + y[13:22].reshape(3, 3) @ r_s

    h = 0.01
    worst_v = worst_a = 0.0
    naive_miss = 0.0
    for t in np.linspace(0.5, 2.9, 13):
        s = {k: seat_position(t + k * h) for k in (-2, -1, 0, 1, 2)}
        vel = (s[-2] - 8.0 * s[-1] + 8.0 * s[1] - s[2]) / (12.0 * h)
        acc = (-s[-2] + 16.0 * s[-1] - 30.0 * s[0] + 16.0 * s[1] - s[2]) / (12.0 * h * h)
        y = sol.sol(t)
        rot = y[13:22].reshape(3, 3)
        vel_b = rot.T @ vel
        acc_b = rot.T @ acc
        o = model.outputs(y[:13], u_of_t(t))
        got_v = o[[OUT["seat_vx"], OUT["seat_vy"], OUT["seat_vz"]]]
        got_a = o[[OUT["seat_ax"], OUT["seat_ay"], OUT["seat_az"]]]
        worst_v = max(worst_v, float(np.max(np.abs(got_v - vel_b))))
        worst_a = max(worst_a, float(np.max(np.abs(got_a - acc_b))))
        # The seed's eq. (25), V_s = V + d_y r, pairs the wrong offset with the yaw rate.
        naive = y[ST["lat_vel"]] + r_s[1] * y[ST["yaw_rate"]]
        naive_miss = max(naive_miss, abs(naive - vel_b[1]))
    assert worst_v < 1e-6
    assert worst_a < 1e-4
    assert naive_miss > 1e3 * max(worst_v, 1e-6)


def test_seat_transfer_is_the_rigid_body_formula_with_pitch() -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        r_s = rng.normal(size=3)
        omega = rng.normal(size=3)  # (p, q, r)
        alpha = rng.normal(size=3)
        u, v, w, ud, vd, wd = rng.normal(size=6)
        vel = seat_velocity(u, v, w, omega[0], omega[2], *r_s, pitch_rate=omega[1])
        acc = seat_acceleration(u, v, w, omega[0], omega[2], vd, wd, alpha[0], alpha[2], *r_s,
                                speed_dot=ud, pitch_rate=omega[1], pitch_acc=alpha[1])
        np.testing.assert_allclose(vel, np.array([u, v, w]) + np.cross(omega, r_s), atol=1e-12)
        # CG acceleration without the q W and -q U terms: the body pitches relative to the
        # road, along which the CG moves (vehicle_fmu/seat.py).
        a_cg = np.array([ud - omega[2] * v, vd + omega[2] * u - omega[0] * w,
                         wd + omega[0] * v])
        want = a_cg + np.cross(alpha, r_s) + np.cross(omega, np.cross(omega, r_s))
        np.testing.assert_allclose(acc, want, atol=1e-12)


# --- integration -----------------------------------------------------------------------------


def test_communication_steps_agree_on_case2_2() -> None:
    """CASE2-2: 50 km/h, 5 deg road-wheel amplitude, 0.3 Hz, 20 s."""
    p = VehicleParams(initial_speed=50.0 / 3.6)
    steer = sine_steer(math.radians(5.0), 0.3)
    results = {}
    for h in (0.001, 0.005, 0.02):
        model = VehicleModel(p)
        x = model.initial_state()
        n = round(20.0 / h)
        every = round(0.02 / h)
        u0 = steer(0.0)
        rows = []
        for k in range(n):
            u1 = steer((k + 1) * h)
            x = model.step(x, u0, u1, h)
            u0 = u1
            if (k + 1) % every == 0:
                rows.append(model.outputs(x, u1)[[OUT["lat_acc"], OUT["roll"]]])
        results[h] = np.array(rows)
    ref = results[0.001]
    for h in (0.005, 0.02):
        err = np.sqrt(np.mean((results[h] - ref) ** 2, axis=0)) / np.sqrt(np.mean(ref**2, axis=0))
        assert np.all(err < 0.005), (h, err)


def test_substeps_follow_max_substep_and_converge_at_fourth_order() -> None:
    p = VehicleParams()
    x0 = initial_state(p)
    u0, u1 = [0.0, 0.0, 0.0, 0.0], [0.05, 0.0, 0.0, 0.0]
    two_substeps = step(x0, u0, u1, 0.04, p, max_substep=0.02)
    u_mid = [0.025, 0.0, 0.0, 0.0]
    two_steps = step(step(x0, u0, u_mid, 0.02, p, 0.02), u_mid, u1, 0.02, p, 0.02)
    np.testing.assert_allclose(two_substeps, two_steps, rtol=1e-13, atol=1e-15)
    fine = step(x0, u0, u1, 0.04, p, max_substep=0.0005)
    err_1 = np.max(np.abs(step(x0, u0, u1, 0.04, p, max_substep=0.04) - fine))
    err_4 = np.max(np.abs(step(x0, u0, u1, 0.04, p, max_substep=0.01) - fine))
    assert err_1 > 0.0
    assert err_4 < err_1 / 100.0  # RK4: 4 substeps cut the error by ~4^4 = 256
    default = VehicleModel(p).max_substep
    assert default == DEFAULT_MAX_SUBSTEP  # at 50 km/h the tyre-rate bound (0.036 s) is looser
    assert VehicleModel(VehicleParams(initial_speed=30 / 3.6)).max_substep < DEFAULT_MAX_SUBSTEP
    assert np.array_equal(step(x0, u0, u1, 0.04, p), step(x0, u0, u1, 0.04, p, default))
    assert np.array_equal(step(x0, u0, u1, 0.0, p), x0)


def test_low_speed_default_substep_is_stable_but_a_forced_long_one_raises() -> None:
    p = VehicleParams(initial_speed=1.0)
    model = VehicleModel(p)
    assert model.max_substep < 0.01  # shortened for the fast tyre modes at 1 m/s
    u = [0.1, 0.0, 0.0, 0.0]
    x = model.initial_state()
    for _ in range(200):
        x = model.step(x, u, u, 0.05)
    assert np.all(np.isfinite(x))
    with pytest.raises(FloatingPointError, match="max_substep"):
        x = model.initial_state()
        for _ in range(2000):
            x = model.step(x, u, u, 0.3, max_substep=0.3)
    with pytest.raises(ValueError, match="non-finite"):
        model.step(model.initial_state(), u, [math.nan, 0.0, 0.0, 0.0], 0.02)


# --- passenger loads -------------------------------------------------------------------------


def test_passenger_weight_at_the_cg_lowers_the_body_by_the_static_deflection() -> None:
    p = VehicleParams(seat_x=0.0, seat_y=0.0, seat_z=0.0)
    weight = 75.0 * p.gravity
    u = [0.0, 0.0, -weight, 0.0]
    _, states, outs = simulate(p, lambda t: u, 10.0, 0.02)
    # Heave and pitch springs: front corners deflect by z - a theta, rear by z + b theta; the
    # weight of the pitched body about the pitch axis softens pitch by m_s g (h_cg - h_pc).
    kf, kr = 2.0 * p.k_susp_f, 2.0 * p.k_susp_r
    soft = p.m_sprung * p.gravity * p.pitch_arm
    stiffness = np.array([[kf + kr, kr * p.b - kf * p.a],
                          [kr * p.b - kf * p.a, kf * p.a**2 + kr * p.b**2 - soft]])
    z, theta = np.linalg.solve(stiffness, [-weight, 0.0])
    assert states[-1, ST["heave"]] == pytest.approx(z, rel=1e-6)
    assert states[-1, ST["pitch"]] == pytest.approx(theta, rel=1e-6)
    assert np.max(np.abs(states[:, ST["roll"]])) == 0.0
    total = sum(outs[-1, OUT["fz_" + c]] for c in ("fl", "fr", "rl", "rr"))
    assert total == pytest.approx(p.m_total * p.gravity + weight, rel=1e-6)


def test_off_centre_passenger_weight_and_roll_moment_roll_the_body() -> None:
    p = VehicleParams(seat_x=0.1, seat_y=-0.37, seat_z=0.0)
    weight = 75.0 * p.gravity
    moment = 40.0
    _, states, _ = simulate(p, lambda t: [0.0, 0.0, -weight, moment], 10.0, 0.02)
    net_stiffness = p.roll_stiffness - p.m_sprung * p.gravity * p.roll_arm
    expected = (p.seat_y * -weight + moment) / net_stiffness
    assert expected > 0.0  # a right-seat passenger pushes the right side down: positive roll
    assert states[-1, ST["roll"]] == pytest.approx(expected, rel=1e-3)


def test_steady_lateral_push_at_the_seat_rolls_the_body_about_the_roll_axis() -> None:
    p = VehicleParams(seat_x=0.2, seat_y=-0.37, seat_z=0.5)
    push = 300.0
    _, states, outs = simulate(p, lambda t: [0.0, push, 0.0, 0.0], 20.0, 0.02)
    o = outs[-1]
    assert np.max(np.abs(derivatives(states[-1], [0.0, push, 0.0, 0.0], p)[:6])) < 1e-9
    r = o[OUT["yaw_rate"]]
    fy_f = o[OUT["fy_fl"]] + o[OUT["fy_fr"]]
    fy_r = o[OUT["fy_rl"]] + o[OUT["fy_rr"]]
    # Steady turn: tyres and push supply the centripetal force and balance in yaw.
    assert p.m_total * p.initial_speed * r == pytest.approx(fy_f + fy_r + push, rel=1e-9)
    assert p.a * fy_f - p.b * fy_r + p.seat_x * push == pytest.approx(0.0, abs=1e-6)
    # Roll: the push acts (h_cg - h_rc + seat_z) above the roll axis, against the turn's roll.
    net = p.roll_stiffness - p.m_sprung * p.gravity * p.roll_arm
    lever = p.roll_arm + p.seat_z
    expected = (p.m_sprung * p.roll_arm * p.initial_speed * r - lever * push) / net
    assert o[OUT["roll"]] == pytest.approx(expected, rel=1e-6)


def test_outputs_obey_newtons_laws_at_every_instant() -> None:
    """Restate the body equations from the outputs during a saturating, loaded transient."""
    p = VehicleParams(seat_x=0.3, seat_y=-0.37, seat_z=0.3)

    def u_of_t(t: float) -> list[float]:
        steer = math.radians(8.0) * math.sin(2.0 * math.pi * 0.3 * t)
        return [steer, 80.0 * math.sin(1.3 * t), -735.0 + 50.0 * math.sin(4.0 * t), 20.0]

    times, states, outs = simulate(p, u_of_t, 8.0, 0.02)
    half = p.track / 2.0
    m_u, hp = p.m_unsprung, p.roll_arm
    for t, o in zip(times[::7], outs[::7], strict=True):
        delta, fey, fez, mx = u_of_t(t)
        pr, r, v, w = (
            o[OUT["roll_rate"]],
            o[OUT["yaw_rate"]],
            o[OUT["lat_vel"]],
            o[OUT["heave_vel"]],
        )
        fy = {c: o[OUT["fy_" + c]] for c in ("fl", "fr", "rl", "rr")}
        fz = {c: o[OUT["fz_" + c]] for c in ("fl", "fr", "rl", "rr")}
        assert min(fz.values()) > 0.0
        lateral = (fy["fl"] + fy["fr"]) * math.cos(delta) + fy["rl"] + fy["rr"] + fey
        # Sprung mass at dV/dt + U r - p W, unsprung (no roll) at dV/dt + hp dp/dt + U r.
        inertia = p.m_sprung * (o[OUT["lat_acc"]] - pr * w) + m_u * (
            o[OUT["lat_acc"]] + hp * o[OUT["roll_acc"]]
        )
        assert inertia == pytest.approx(lateral, rel=1e-9, abs=1e-6)
        yaw = (
            p.a * (fy["fl"] + fy["fr"]) * math.cos(delta)
            - p.b * (fy["rl"] + fy["rr"])
            + half * math.sin(delta) * (fy["fl"] - fy["fr"])
            + p.seat_x * fey
        )
        assert p.j_z * o[OUT["yaw_acc"]] == pytest.approx(yaw, rel=1e-9, abs=1e-6)
        vertical = sum(fz.values()) - p.m_total * p.gravity + fez
        assert p.m_sprung * (o[OUT["heave_acc"]] + pr * v) == pytest.approx(vertical, abs=1e-6)
        # The vehicle's tyre forces are Dugoff's, per corner, with each corner's own speed.
        tan_d = math.tan(delta)
        for c in ("fl", "fr", "rl", "rr"):
            u_c = p.initial_speed + (half if c[1] == "r" else -half) * r
            if c[0] == "f":
                v_c = v + p.a * r + hp * pr
                tan_a = (u_c * tan_d - v_c) / (u_c + v_c * tan_d)
                stiffness = p.c_f
            else:
                tan_a = -(v - p.b * r + hp * pr) / u_c
                stiffness = p.c_r
            ref = lateral_force_scalar(tan_a, fz[c], stiffness, p.mu, u_c, p.a_s)
            assert fy[c] == pytest.approx(ref, rel=1e-9, abs=1e-6)
    assert np.max(np.abs(outs[:, OUT["lat_acc"]])) > 5.0  # the run reached the nonlinear range
    assert np.all(np.isfinite(states))


# --- parameters ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("initial_speed", -5.0),
        ("initial_speed", math.inf),
        ("mu", 0.0),
        ("mu", -0.3),
        ("mu", math.nan),
        ("m_total", -1530.0),
        ("m_sprung", -10.0),
        ("m_sprung", 2000.0),
        ("j_x", 0.0),
        ("track", 0.0),
        ("c_f", -80_000.0),
        ("k_susp_r", 0.0),
        ("c_susp_f", -1.0),
        ("k_arb_r", -1.0),
        ("h_rc", 0.6),
    ],
)

def test_validate_names_the_bad_field(field: str, value: float) -> None:
    bad = VehicleParams(**{field: value})
    with pytest.raises(ValueError, match=f"VehicleParams.{field}"):
        bad.validate()
    with pytest.raises(ValueError, match=field):
        VehicleModel(bad)


def test_validate_accepts_the_defaults_and_rejects_a_roll_unstable_body() -> None:
    assert VehicleParams().validate() == VehicleParams()
    assert VehicleParams().replace(initial_speed=20.0).initial_speed == 20.0
    assert VehicleParams().replace(c_susp_f=0.0, k_arb_f=0.0).k_arb_f == 0.0
    with pytest.raises(ValueError, match="roll stiffness"):
        VehicleParams().replace(k_susp_f=1000.0, k_susp_r=1000.0, k_arb_f=0.0, k_arb_r=0.0)
    with pytest.raises(ValueError, match="initial_speed"):
        VehicleParams().replace(initial_speed=-1.0)


# --- Dugoff tyre -----------------------------------------------------------------------------


def test_dugoff_guards_signs_and_limits() -> None:
    c, mu, fz, u = 80_000.0, 0.9, 4000.0, 20.0
    assert lateral_force_scalar(0.0, fz, c, mu, u) == 0.0
    assert lateral_force_scalar(0.1, 0.0, c, mu, u) == 0.0
    assert lateral_force_scalar(0.1, -500.0, c, mu, u) == 0.0
    assert lateral_force_scalar(0.001, fz, c, mu, u) == pytest.approx(c * 0.001)
    assert lateral_force_scalar(0.02, fz, c, mu, u) > 0.0  # positive slip -> leftward force
    assert lateral_force_scalar(-0.02, fz, c, mu, u) == -lateral_force_scalar(0.02, fz, c, mu, u)
    # No friction reduction: the force approaches mu F_z and never exceeds it.
    big = lateral_force_scalar(50.0, fz, c, mu, u, a_s=0.0)
    assert big == pytest.approx(mu * fz, rel=0.01) and big <= mu * fz
    # Continuous, with continuous slope, where lambda = 1: mu(t) F_z = 2 C t with
    # mu(t) = mu0 (1 - a_s u t).
    for a_s in (0.0, 0.0115):
        t1 = mu * fz / (2.0 * c + mu * fz * a_s * u)
        eps = 1e-7

        def force(t: float, a_s: float = a_s) -> float:
            return lateral_force_scalar(t, fz, c, mu, u, a_s)

        assert abs(force(t1 + eps) - force(t1 - eps)) < 3.0 * eps * c
        slope_lo = (force(t1) - force(t1 - 2e-6)) / 2e-6
        slope_hi = (force(t1 + 2e-6) - force(t1)) / 2e-6
        assert slope_hi == pytest.approx(slope_lo, rel=1e-3)
        assert slope_lo == pytest.approx(c, rel=1e-6)  # linear branch up to lambda = 1
        # Past the switch the curve bends below the linear slope.
        assert (force(1.5 * t1 + 1e-6) - force(1.5 * t1)) / 1e-6 < 0.7 * c
    # Speed-dependent friction lowers the saturated force.
    assert lateral_force_scalar(0.3, fz, c, mu, 30.0) < lateral_force_scalar(0.3, fz, c, mu, 5.0)


def test_dugoff_array_version_matches_the_scalar_one_and_is_bounded() -> None:
    t = np.linspace(-1.5, 1.5, 61)
    t[30] = 0.0
    fz = np.array([-100.0, 0.0, 1000.0, 4500.0])
    tt, ff = np.meshgrid(t, fz)
    speed = 15.0
    vec = lateral_force(tt, ff, 90_000.0, 0.9, speed)
    ref = np.vectorize(lambda a, b: lateral_force_scalar(a, b, 90_000.0, 0.9, speed))(tt, ff)
    assert np.all(np.isfinite(vec))
    np.testing.assert_allclose(vec, ref, rtol=1e-12, atol=1e-9)
    # Combined slip: the resultant stays inside the friction circle, F_x follows the slip sign.
    slip = np.array([-0.5, -0.05, 0.0, 0.05, 0.5])
    fx, fy = tyre_forces(0.1, 4000.0, 80_000.0, 0.9, 20.0, a_s=0.0, slip=slip, c_x=1e5)
    assert np.all(np.hypot(fx, fy) <= 0.9 * 4000.0 * (1.0 + 1e-12))
    assert np.array_equal(np.sign(fx), np.sign(slip))
    fx0, fy0 = tyre_forces(0.0, 4000.0, 80_000.0, 0.9, 20.0, slip=0.0)
    assert fx0 == 0.0 and fy0 == 0.0


# --- calibration and the paper's cases -------------------------------------------------------


def test_calibration_hits_the_zamzuri_lateral_acceleration() -> None:
    p = VehicleParams(initial_speed=30.0 / 3.6)
    amplitude = steer_amplitude_for_lat_acc(p, 3.0, 0.21)
    # Check with an independent run: finer step, longer settling, several periods.
    times, _, outs = simulate(p, sine_steer(amplitude, 0.21), 35.0, 0.005)
    ay = outs[times > 35.0 - 3.0 / 0.21, OUT["lat_acc"]]
    assert 0.5 * (ay.max() - ay.min()) == pytest.approx(3.0, abs=0.1)
    assert abs(ay.mean()) < 0.01


def test_table1_lateral_acceleration_grows_with_steering_and_speed() -> None:
    base = VehicleParams()
    by_steer = [lat_acc_amplitude(base, math.radians(d), 0.3) for d in (2.0, 4.0, 6.0, 8.0)]
    by_speed = [
        lat_acc_amplitude(base.replace(initial_speed=kmh / 3.6), math.radians(5.0), 0.3)
        for kmh in (40.0, 50.0, 60.0)
    ]
    assert np.all(np.diff(by_steer) > 0.0) and np.all(np.diff(by_speed) > 0.0)
    # Dugoff saturation: doubling 4 -> 8 deg gives clearly less than double.
    assert by_steer[3] < 1.8 * by_steer[1]
    assert by_steer[3] < base.mu * base.gravity
