"""The SVC physics core: equilibrium, the published check, symmetry, integrator accuracy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import svc_fmu
from svc_fmu import equations as eq
from svc_fmu.integrator import SVCStepper, rotate_gravity

#: Compared with stored data and closed forms; CI runs them again on an emulated CPU.
pytestmark = pytest.mark.numerics

G = 9.81


def ride(stepper: SVCStepper, u_of_t, duration: float, h: float) -> np.ndarray:
    """States at every communication point of a ride with input u_of_t(t) -> (n, 6)."""
    t = np.arange(int(round(duration / h)) + 1) * h
    u = u_of_t(t)
    x = stepper.initial_state()
    out = np.empty((len(t), 23))
    out[0] = x
    for k in range(len(t) - 1):
        x = stepper.step(x, u[k], u[k + 1], h)
        out[k + 1] = x
    return out


def vertical_sine(rms_g: float, freq: float):
    amp = G * np.sqrt(2.0) * rms_g

    def u(t: np.ndarray) -> np.ndarray:
        out = np.zeros((len(t), 6))
        out[:, 2] = G + amp * np.sin(2 * np.pi * freq * t)
        return out

    return u


def axis_sine(axis: int, amp: float, freq: float, sign: float = 1.0):
    def u(t: np.ndarray) -> np.ndarray:
        out = np.zeros((len(t), 6))
        out[:, 2] = G
        out[:, axis] += sign * amp * np.sin(2 * np.pi * freq * t)
        return out

    return u


def car_like(t: np.ndarray) -> np.ndarray:
    """Head motion of a car in a slalom: lateral force, roll and yaw rates, some heave."""
    w = 2 * np.pi * 0.3
    roll = 0.08 * np.sin(w * t - 0.4)
    u = np.zeros((len(t), 6))
    u[:, 0] = 0.2 * np.sin(0.7 * t)
    u[:, 1] = 2.5 * np.sin(w * t) + G * np.sin(roll)
    u[:, 2] = G * np.cos(roll) + 0.4 * np.sin(2 * np.pi * 1.7 * t)
    u[:, 3] = 0.08 * w * np.cos(w * t - 0.4)
    u[:, 4] = 0.02 * np.sin(0.5 * t)
    u[:, 5] = 0.25 * np.sin(w * t)
    return u


def test_initial_state_is_an_equilibrium_of_the_equations():
    for p in svc_fmu.PARAMETER_SETS.values():
        x = svc_fmu.initial_state(p)
        assert np.abs(svc_fmu.derivatives(x, svc_fmu.rest_input(p), p)).max() == 0.0


def test_rest_for_one_hour_gives_no_sickness():
    st = SVCStepper(svc_fmu.IN1)
    x = ride(st, lambda t: np.tile(svc_fmu.rest_input(svc_fmu.IN1), (len(t), 1)), 3600.0, 0.1)
    assert np.abs(x[:, eq.MSI]).max() < 1e-6


def test_published_check_vertical_0234g_rms_at_02hz_gives_71_percent_after_2h():
    st = SVCStepper(svc_fmu.IN1)
    x = ride(st, vertical_sine(0.234, 0.2), 7200.0, 0.05)
    assert x[-1, eq.MSI] == pytest.approx(71.0, abs=1.5)


def test_isotropic_without_rotation_and_sign_blind():
    st = SVCStepper(svc_fmu.IN1)
    finals = [ride(st, axis_sine(axis, 2.0, 0.25, sign), 1200.0, 0.05)[-1, eq.MSI]
              for axis in (0, 1, 2) for sign in (1.0, -1.0)]
    assert finals[0] > 5.0  # the ride does make people sick, so the comparison means something
    np.testing.assert_allclose(finals, finals[0], rtol=1e-9)


def test_older_parameter_set_is_selectable_and_differs():
    x_in1 = ride(SVCStepper(svc_fmu.IN1), vertical_sine(0.234, 0.2), 1800.0, 0.1)[-1, eq.MSI]
    x_old = ride(SVCStepper(svc_fmu.WFD2018), vertical_sine(0.234, 0.2), 1800.0, 0.1)[-1, eq.MSI]
    assert svc_fmu.parameter_set("WFD2018").K_omega == 0.8
    assert abs(x_in1 - x_old) > 0.5


def test_msi_rises_with_acceleration_amplitude():
    st = SVCStepper(svc_fmu.IN1)
    finals = [ride(st, vertical_sine(rms, 0.2), 1800.0, 0.1)[-1, eq.MSI]
              for rms in (0.05, 0.1, 0.2)]
    assert finals[0] < finals[1] < finals[2]


def test_gravity_rotation_is_exact_for_constant_rate():
    g = np.array((0.0, 0.0, G))
    omega = np.array((0.3, 0.0, 0.0))
    out = rotate_gravity(g, omega.tolist(), 2.0, G)
    angle = -0.3 * 2.0
    # dg/dt = -omega x g about x: g_y = G sin(0.6) (head rolled right, gravity reaction tilts)
    np.testing.assert_allclose(out, (0.0, -G * np.sin(angle), G * np.cos(angle)), atol=1e-12)


def test_scalar_transport_and_outputs_match_the_equations():
    st = SVCStepper(svc_fmu.IN1)
    z = np.random.default_rng(3).normal(size=18)
    omega = np.array((0.3, -0.2, 0.5))
    np.testing.assert_allclose(st._transport(z.tolist(), omega.tolist()),
                               eq.transport(z, omega, svc_fmu.IN1), rtol=1e-13, atol=1e-13)
    x = np.concatenate((z, np.zeros(5)))
    np.testing.assert_allclose(st.outputs(x, None), eq.outputs(x, None, svc_fmu.IN1),
                               rtol=1e-14)


@pytest.mark.slow  #
def test_exponential_integrator_is_second_order_against_solve_ivp():
    """ETD2RK against DOP853 on the same piecewise-linear input: error falls as h^2."""
    p = svc_fmu.IN1
    duration = 60.0
    errors = []
    steps = (0.2, 0.1, 0.05)
    for h in steps:
        t = np.arange(int(round(duration / h)) + 1) * h
        u = car_like(t)

        def rhs(tt, x, t=t, u=u, h=h):
            k = min(int(tt / h), len(t) - 2)
            s = (tt - t[k]) / h
            return svc_fmu.derivatives(x, u[k] + s * (u[k + 1] - u[k]), p)

        ref = solve_ivp(rhs, (0, duration), svc_fmu.initial_state(p), method="DOP853",
                        rtol=1e-10, atol=1e-12, max_step=h / 4)
        x = ride(SVCStepper(p, max_step=1.0), car_like, duration, h)[-1]
        errors.append(np.abs(x[:18] - ref.y[:18, -1]).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.8), (errors, orders)
    assert errors[-1] < 1e-3


def test_default_max_step_keeps_msi_within_0_1_percent_of_fine_substeps():
    """Same samples of the input, default internal step against 20 times finer sub-steps."""
    coarse = ride(SVCStepper(svc_fmu.IN1), car_like, 600.0, 0.1)[-1, eq.MSI]
    fine = ride(SVCStepper(svc_fmu.IN1, max_step=0.005), car_like, 600.0, 0.1)[-1, eq.MSI]
    assert coarse == pytest.approx(fine, rel=1e-3)


@pytest.mark.parametrize(
    "field, value", [("tau", -1.0), ("b", 0.0), ("K_vc", 0.0), ("P", 120.0), ("K_a", np.nan)]
)

def test_unphysical_parameters_are_refused_by_name(field, value):
    with pytest.raises(ValueError, match=field):
        svc_fmu.IN1.replace(**{field: value})
