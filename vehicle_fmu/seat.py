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
"""

from __future__ import annotations

from fmi_slave.jit import jit

__all__ = ["seat_velocity", "seat_acceleration"]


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
