"""Rigid-body transfer of the vehicle body's motion from the CG to the seat point.

Vehicle (body) axes, ISO 8855: x forward, y left, z up. The body moves with CG velocity
v = (U, V, W) and angular velocity omega = (p, q, r) (roll, pitch and yaw rate; pitch positive
nose down, the right-hand rule about y), both in body axes; the seat point sits at
r_s = (seat_x, seat_y, seat_z) from the CG, fixed in the body.

    v_seat = v + omega x r_s
    a_seat = a_cg + alpha x r_s + omega x (omega x r_s)

with alpha = d(omega)/dt and the CG's acceleration in body axes as the body equations of
:mod:`vehicle_fmu.dynamics` balance it against the forces,

    a_cg = (dU/dt - r V,  dV/dt + r U - p W,  dW/dt + p V).

The body's roll and pitch are rotations relative to the road plane, along which the CG moves:
the terms q W and -q U of a free body's omega x v are therefore absent (a pitching car does not
climb), as -p W and p V stand for the small roll-heave cross terms the seed keeps. Gravity is
excluded: the seat port carries the inertial acceleration, and a consumer adds gravity in its
own frame from the roll and pitch angles.

Written out, with omega . r_s = p x_s + q y_s + r z_s and |omega|^2 = p^2 + q^2 + r^2::

    seat_vx = U + q z_s - r y_s
    seat_vy = V + r x_s - p z_s
    seat_vz = W + p y_s - q x_s
    seat_ax = a_cg,x + dq/dt z_s - dr/dt y_s + p (omega . r_s) - |omega|^2 x_s
    seat_ay = a_cg,y + dr/dt x_s - dp/dt z_s + q (omega . r_s) - |omega|^2 y_s
    seat_az = a_cg,z + dp/dt y_s - dq/dt x_s + r (omega . r_s) - |omega|^2 z_s

Discrepancy with the seed: its eqs. (25)-(26) read V_s = V + d_y omega_y and
W_s = W - d_x omega_r. The rigid-body formula has the lateral offset paired with the roll rate
and the longitudinal offset with the yaw rate, V_s = V + x_s r (- z_s p), W_s = W + y_s p:
the seed swaps d_x and d_y (and the sign of the vertical term depends on the seed's side
convention). This module implements the rigid-body formula.

The tilting seat (:func:`tilted_seat_port`). The seat rolls relative to the body by theta
(positive right side down, like the body's roll) about an axis parallel to x at height d
(``tilt_axis_height``) above the seat point. In body axes the seat point then sits at
r_s + Delta with Delta = (0, d sin(theta), d (1 - cos(theta))) and moves relative to the body
with v_rel = dDelta/dt, a_rel = d^2 Delta/dt^2, so

    v_P = v_seat + omega x Delta + v_rel
    a_P = a_seat + alpha x Delta + omega x (omega x Delta) + 2 omega x v_rel + a_rel

(the terms of the tilt motion about its axis: tangential d theta'', centripetal d theta'^2,
Coriolis 2 omega x v_rel). The passenger sits in the seat's axes, the body's turned by theta
about x: vectors resolve as (x, c y + s z, -s y + c z) with c, s = cos, sin(theta); the seat's
angular velocity is omega_seat = (p + theta', c q + s r, -s q + c r), its roll angle phi +
theta (gravity turns by both: with the body's yaw-pitch-roll angles the tilt adds to the
roll, the pitch stays), and the angular accelerations are the derivatives of omega_seat's
components.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from mscosim_slave.jit import jit

#: The seat port (vehicle -> passenger, orchestrator.cosim.connections.VEHICLE_TO_PASSENGER order).
SEAT_PORT: tuple[str, ...] = ("seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate",
                              "roll_acc", "yaw_rate", "seat_ax", "pitch", "pitch_rate",
                              "pitch_acc")

__all__ = ["seat_velocity", "seat_acceleration", "tilted_port", "tilted_seat_port",
           "SEAT_PORT"]


@jit
def seat_velocity(
    speed: float,
    lat_vel: float,
    heave_vel: float,
    roll_rate: float,
    yaw_rate: float,
    seat_x: float,
    seat_y: float,
    seat_z: float,
    pitch_rate: float = 0.0,
) -> tuple[float, float, float]:
    """Seat-point velocity (m/s), body axes: v + omega x r_s with omega = (p, q, r)."""
    return (
        speed + pitch_rate * seat_z - yaw_rate * seat_y,
        lat_vel + yaw_rate * seat_x - roll_rate * seat_z,
        heave_vel + roll_rate * seat_y - pitch_rate * seat_x,
    )


@jit
def seat_acceleration(
    speed: float,
    lat_vel: float,
    heave_vel: float,
    roll_rate: float,
    yaw_rate: float,
    lat_vel_dot: float,
    heave_vel_dot: float,
    roll_acc: float,
    yaw_acc: float,
    seat_x: float,
    seat_y: float,
    seat_z: float,
    speed_dot: float = 0.0,
    pitch_rate: float = 0.0,
    pitch_acc: float = 0.0,
) -> tuple[float, float, float]:
    """Seat-point inertial acceleration (m/s^2), body axes, gravity excluded.

    ``lat_vel_dot``, ``heave_vel_dot`` and ``speed_dot`` are the time derivatives of the
    body-axis velocity components V, W and U (the omega x v terms are added here).
    """
    p = roll_rate
    q = pitch_rate
    r = yaw_rate
    ax_cg = speed_dot - r * lat_vel
    ay_cg = lat_vel_dot + r * speed - p * heave_vel
    az_cg = heave_vel_dot + p * lat_vel
    dot = p * seat_x + q * seat_y + r * seat_z
    w2 = p * p + q * q + r * r
    return (
        ax_cg + pitch_acc * seat_z - yaw_acc * seat_y + p * dot - w2 * seat_x,
        ay_cg + yaw_acc * seat_x - roll_acc * seat_z + q * dot - w2 * seat_y,
        az_cg + roll_acc * seat_y - pitch_acc * seat_x + r * dot - w2 * seat_z,
    )


@jit
def _cross(a0: float, a1: float, a2: float, b0: float, b1: float,
           b2: float) -> tuple[float, float, float]:
    return (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)


@jit
def tilted_port(vy: float, vz: float, ay: float, az: float, roll: float, p: float, pd: float,
                r: float, ax: float, pitch: float, q: float, qd: float, seat_vx: float,
                yaw_acc: float, tilt: float, tilt_rate: float, tilt_acc: float,
                d: float) -> tuple[float, ...]:
    """:func:`tilted_seat_port` of the port's twelve values (the kernels' form)."""
    c, s = math.cos(tilt), math.sin(tilt)
    # Delta, v_rel and a_rel of the module docstring (their x components are 0).
    dy, dz = d * s, d * (1.0 - c)
    vry, vrz = d * c * tilt_rate, d * s * tilt_rate
    ary = d * (c * tilt_acc - s * tilt_rate * tilt_rate)
    arz = d * (s * tilt_acc + c * tilt_rate * tilt_rate)
    wd0, wd1, wd2 = _cross(p, q, r, 0.0, dy, dz)
    vpy, vpz = vy + wd1 + vry, vz + wd2 + vrz
    t0, t1, t2 = _cross(pd, qd, yaw_acc, 0.0, dy, dz)
    c0, c1, c2 = _cross(p, q, r, wd0, wd1, wd2)
    k0, k1, k2 = _cross(p, q, r, 0.0, vry, vrz)
    apx = ax + t0 + c0 + 2.0 * k0
    apy = ay + t1 + c1 + 2.0 * k1 + ary
    apz = az + t2 + c2 + 2.0 * k2 + arz
    q_s = c * q + s * r
    r_s = -s * q + c * r
    return (c * vpy + s * vpz, -s * vpy + c * vpz, c * apy + s * apz, -s * apy + c * apz,
            roll + tilt, p + tilt_rate, pd + tilt_acc, r_s, apx, pitch, q_s,
            c * qd + s * yaw_acc + tilt_rate * r_s)


def tilted_seat_port(
    port: Sequence[float],
    seat_vx: float,
    yaw_acc: float,
    tilt: float,
    tilt_rate: float,
    tilt_acc: float,
    axis_height: float,
) -> list[float]:
    """The seat port (order of :data:`SEAT_PORT`) of a seat tilted by ``tilt`` (rad, rate
    rad/s, acceleration rad/s^2) about an axis ``axis_height`` (m) above the seat point, in
    the tilted seat's axes; ``port`` is the body-fixed seat's (body axes), ``seat_vx`` and
    ``yaw_acc`` the two body quantities the port does not carry. See the module docstring."""
    if len(port) != len(SEAT_PORT):
        raise ValueError(f"the seat port has {len(SEAT_PORT)} values, got {len(port)}")
    return list(tilted_port(*[float(v) for v in port], float(seat_vx), float(yaw_acc),
                            float(tilt), float(tilt_rate), float(tilt_acc), float(axis_height)))
