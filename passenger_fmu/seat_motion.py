r"""Seat-port kinematics shared by every passenger core: the seat port's names and indices,
the specific force of gravity in the pitched and rolled body, the rigid fore-aft transfer
from the seat to a point above it, and the change from body to head axes.

Knows nothing about FMI. Axes ISO 8855 (x forward, y left, z up); body roll phi positive right
side down (right-hand about x), pitch theta positive nose down (right-hand about y left).

Gravity. With the body attitude yaw-pitch-roll (Z-Y-X), the reaction to gravity in body axes
is g (-sin theta, cos theta sin phi, cos theta cos phi), so the seat's specific force is

    f_seat = (seat_ax - g sin theta, seat_ay + g cos theta sin phi, seat_az + g cos theta cos phi).

Rigid fore-aft transfer. A point at r = (0, y, z) from the seat point, fixed in the body,
adds (alpha x r)_x + (omega x (omega x r))_x with omega = (roll_rate, pitch_rate, yaw_rate)
and alpha = (roll_acc, pitch_acc, yaw_acc):

    a_x(r) - a_x(seat) = pitch_acc z - yaw_acc y + roll_rate (pitch_rate y + yaw_rate z).

``yaw_acc`` is not on the seat port: its term, yaw_acc y, is below 0.01 m/s^2 for the few
centimetres a head sways sideways (and 0 for a head on the centreline). The lateral and
vertical components of the pitch terms (pitch_rate yaw_rate z, -pitch_rate^2 z) are dropped as
the passengers drop those of the roll rate (~0.01 m/s^2): a passenger with no pitch input then
gives the same lateral, vertical and roll outputs as before the port had pitch.

Head axes. A head pitched by beta about the body's y axis, then rolled by theta about its own x
axis (the order of the body's attitude) has f_head = R_x(theta)^T R_y(beta)^T f_b and angular
velocity R_x(theta)^T (R_y(beta)^T omega_b + (0, beta', 0)) + (theta', 0, 0). Written so that
beta = 0 and pitch_rate = 0 reproduce the roll-only expressions bit for bit.
"""

from __future__ import annotations

import math

from numpy.typing import ArrayLike

from mscosim_slave.jit import jit

SEAT_PORT: tuple[str, ...] = (
    "seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate", "roll_acc", "yaw_rate",
    "seat_ax", "pitch", "pitch_rate", "pitch_acc",
)
"""The seat port (vehicle -> passenger), in the order of every passenger's INPUT_NAMES: seat
velocity (m/s) and inertial acceleration (m/s^2, gravity excluded) in vehicle axes, body roll
angle/rate/acceleration (rad, rad/s, rad/s^2), yaw rate (rad/s), seat longitudinal inertial
acceleration (m/s^2), body pitch angle/rate/acceleration (rad, rad/s, rad/s^2)."""

(U_VY, U_VZ, U_AY, U_AZ, U_ROLL, U_ROLL_RATE, U_ROLL_ACC, U_YAW_RATE,
 U_AX, U_PITCH, U_PITCH_RATE, U_PITCH_ACC) = range(len(SEAT_PORT))


def seat_specific_force(u: ArrayLike, g: float) -> tuple[float, float, float]:
    """Specific force at the seat point, body axes (m/s^2): (seat_ax - g sin theta,
    seat_ay + g cos theta sin phi, seat_az + g cos theta cos phi)."""
    phi, theta = float(u[U_ROLL]), float(u[U_PITCH])
    gc = g * math.cos(theta)
    return (float(u[U_AX]) - g * math.sin(theta), float(u[U_AY]) + gc * math.sin(phi),
            float(u[U_AZ]) + gc * math.cos(phi))


def lateral_gravity(u: ArrayLike, g: float) -> float:
    """g cos theta sin phi, the lateral component of gravity's reaction in body axes."""
    return g * math.cos(float(u[U_PITCH])) * math.sin(float(u[U_ROLL]))


def vertical_gravity_change(u: ArrayLike, g: float) -> float:
    """g (cos theta cos phi - 1), without cancellation at small angles: -2 g sin^2(phi/2)
    - 2 g sin^2(theta/2) cos phi (m/s^2)."""
    phi, theta = float(u[U_ROLL]), float(u[U_PITCH])
    hr, hp = math.sin(0.5 * phi), math.sin(0.5 * theta)
    return -2.0 * g * hr * hr - 2.0 * g * hp * hp * math.cos(phi)


def fore_aft_transfer(u: ArrayLike, z: float, y: float = 0.0) -> float:
    """Longitudinal acceleration (m/s^2) of a body-fixed point at height ``z`` and lateral
    offset ``y`` (m) from the seat point, relative to the seat's: pitch_acc z + roll_rate
    (pitch_rate y + yaw_rate z) (the yaw-acceleration term is not on the port)."""
    return (float(u[U_PITCH_ACC]) * z
            + float(u[U_ROLL_RATE]) * (float(u[U_PITCH_RATE]) * y + float(u[U_YAW_RATE]) * z))


def head_axes(f_b: tuple[float, float, float], w_b: tuple[float, float, float],
              theta: float, theta_dot: float, beta: float = 0.0,
              beta_dot: float = 0.0) -> tuple[float, float, float, float, float, float]:
    """(f_x, f_y, f_z, w_x, w_y, w_z) in head axes from the specific force ``f_b`` and the
    body's angular velocity ``w_b`` (roll_rate, pitch_rate, yaw_rate) in body axes, for a head
    pitched by ``beta`` then rolled by ``theta`` relative to the body (rad), at the rates
    ``beta_dot``, ``theta_dot`` (rad/s)."""
    fx, fy, fz = f_b
    p, q, r = w_b
    cb, sb = math.cos(beta), math.sin(beta)
    fx, fz = cb * fx - sb * fz, sb * fx + cb * fz
    wx, wy, wz = cb * p - sb * r, q + beta_dot, sb * p + cb * r
    c, s = math.cos(theta), math.sin(theta)
    return (fx, c * fy + s * fz, -s * fy + c * fz,
            wx + theta_dot, c * wy + s * wz, -s * wy + c * wz)


# Compiled copies for the kernels (passenger_fmu.core); callers in Python keep the plain
# functions, for which a call into compiled code would cost more than the arithmetic saves.
seat_specific_force_k = jit(seat_specific_force)
lateral_gravity_k = jit(lateral_gravity)
vertical_gravity_change_k = jit(vertical_gravity_change)
fore_aft_transfer_k = jit(fore_aft_transfer)
head_axes_k = jit(head_axes)
