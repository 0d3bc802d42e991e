"""Passenger12DOF.fmu through FMPy: agreement with the core and with solve_ivp, refusals."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_passenger_core import _cornering_input

from orchestrator.analysis.head_motion import drive_fmu
from orchestrator.build.fmu_build import ensure_fmus
from orchestrator.errors import UserError
from passenger_fmu import INPUT_NAMES, OUTPUT_NAMES, default_params, derivatives, outputs
from passenger_fmu import initial_state as p_initial_state
from passenger_fmu import step as p_step

OUTS = ("head_fx", "head_fy", "head_fz", "head_wx", "head_wy", "head_roll", "head_pitch",
        "head_y_rel", "seat_force_y", "seat_moment_x")
ZAMZURI = _cornering_input(3.0, 0.21, np.radians(5.0) / 9.81)


def braking_in_a_turn(t: float) -> np.ndarray:
    """The Zamzuri turn with a 0.1 Hz stop-and-go fore-aft sine and the pitch it gives
    (1.5 deg per g, nose down when braking)."""
    u = ZAMZURI(t)
    w = 2 * np.pi * 0.1
    ax = -2.0 * np.sin(w * t)
    k = np.radians(1.5) / 9.81
    u[INPUT_NAMES.index("seat_ax")] = ax
    u[INPUT_NAMES.index("pitch")] = -k * ax
    u[INPUT_NAMES.index("pitch_rate")] = k * 2.0 * w * np.cos(w * t)
    u[INPUT_NAMES.index("pitch_acc")] = -k * 2.0 * w * w * np.sin(w * t)
    return u


@pytest.fixture(scope="module")
def passenger_fmu():
    return ensure_fmus(identifiers=["Passenger12DOF"]) / "Passenger12DOF.fmu"


def run_fmu(path, h, duration=10.0, u_of_t=ZAMZURI, parameters=None):
    t = np.arange(int(round(duration / h)) + 1) * h
    u = np.array([u_of_t(ti) for ti in t])
    return drive_fmu(path, t, {n: u[:, i] for i, n in enumerate(INPUT_NAMES)}, OUTS,
                     parameters), u


@pytest.mark.parametrize("u_of_t", [ZAMZURI, braking_in_a_turn])
def test_fmu_and_core_give_the_same_numbers(passenger_fmu, u_of_t):
    df, u = run_fmu(passenger_fmu, 0.02, u_of_t=u_of_t)
    p = default_params()
    x = p_initial_state(p)
    ref = [outputs(x, u[0], p)]
    for k in range(len(u) - 1):
        x = p_step(x, u[k], u[k + 1], 0.02, p)
        ref.append(outputs(x, u[k + 1], p))
    ref = np.array(ref)
    for name in OUTS:
        np.testing.assert_allclose(df[name], ref[:, OUTPUT_NAMES.index(name)], rtol=0,
                                   atol=1e-9)
    if u_of_t is braking_in_a_turn:  # the fore-aft channel arrives, rigidly transferred
        k = INPUT_NAMES.index
        assert np.corrcoef(df["head_fx"], u[:, k("seat_ax")] - 9.81 * u[:, k("pitch")])[0, 1] \
            > 0.99
        np.testing.assert_array_equal(df["head_pitch"], u[:, k("pitch")])


@pytest.mark.parametrize("h", [0.001, 0.01, 0.05])
def test_discretised_fmu_matches_an_ode_solution_within_half_a_percent(passenger_fmu, h):
    df, _ = run_fmu(passenger_fmu, h)
    p = default_params()
    sol = solve_ivp(lambda t, x: derivatives(x, ZAMZURI(t), p), (0, 10.0), p_initial_state(p),
                    method="DOP853", t_eval=df["time"].to_numpy(), rtol=1e-10, atol=1e-13)
    ref = np.array([outputs(x, ZAMZURI(t), p) for t, x in zip(sol.t, sol.y.T)])
    for name in ("head_fy", "head_roll", "head_y_rel", "seat_force_y"):
        y, r = df[name].to_numpy(), ref[:, OUTPUT_NAMES.index(name)]
        assert np.sqrt(np.mean((y - r) ** 2)) / np.sqrt(np.mean(r**2)) < 5e-3, name


@pytest.mark.parametrize("parameters, message", [
    ({"body_mass": -75.0}, "body_mass"), ({"k_neck_roll": -1.0}, "k_neck_roll"),
    ({"c_seat_y": -10.0}, "c_seat_y"),
    ({"k_seat_roll": 5.0, "k_lumbar_roll": 5.0, "k_thoracic_roll": 5.0, "k_neck_roll": 5.0,
      "k_back_roll": 0.0}, "not positive definite.*buckles"),
])
def test_non_physical_parameter_is_refused_by_name(passenger_fmu, parameters, message):
    with pytest.raises(UserError, match=message):
        run_fmu(passenger_fmu, 0.05, duration=0.5, parameters=parameters)


def test_body_mass_scales_the_seat_reaction(passenger_fmu):
    light, _ = run_fmu(passenger_fmu, 0.05, duration=0.5, parameters={"body_mass": 60.0})
    heavy, _ = run_fmu(passenger_fmu, 0.05, duration=0.5, parameters={"body_mass": 90.0})
    assert heavy["seat_force_y"].abs().max() == pytest.approx(
        1.5 * light["seat_force_y"].abs().max(), rel=1e-6)
