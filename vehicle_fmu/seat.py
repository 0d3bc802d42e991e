"""Rigid-body transfer of the vehicle body's motion from the CG to the seat point.

Vehicle (body) axes, ISO 8855: x forward, y left, z up. The body moves with CG velocity
v = (U, V, W) and angular velocity omega = (p, 0, r) (roll rate, no pitch, yaw rate), both in
body axes; the seat point sits at r_s = (seat_x, seat_y, seat_z) from the CG, fixed in the body.

    v_seat = v + omega x r_s
    a_seat = a_cg + alpha x r_s + omega x (omega x r_s)

with the CG's inertial acceleration in body axes, which is exactly what the body equations of
:mod:`vehicle_fmu.dynamics` balance against the forces (U is constant),

    a_cg = dv/dt + omega x v = (-r V,  dV/dt + r U - p W,  dW/dt + p V)

and alpha = d(omega)/dt = (dp/dt, 0, dr/dt). Gravity is excluded (the seat port carries the
inertial acceleration; a consumer adds gravity in its own frame using the roll angle).

Written out::

    seat_vx = U - r y_s
    seat_vy = V + r x_s - p z_s
    seat_vz = W + p y_s
    seat_ax = -r V - dr/dt y_s - r^2 x_s + r p z_s
    seat_ay = dV/dt + r U - p W + dr/dt x_s - dp/dt z_s - (r^2 + p^2) y_s
    seat_az = dW/dt + p V + dp/dt y_s + p r x_s - p^2 z_s

Discrepancy with the seed: its eqs. (25)-(26) read V_s = V + d_y omega_y and
W_s = W - d_x omega_r. The rigid-body formula has the lateral offset paired with the roll rate
and the longitudinal offset with the yaw rate, V_s = V + x_s r (- z_s p), W_s = W + y_s p:
the seed swaps d_x and d_y (and the sign of the vertical term depends on the seed's side
convention). This module implements the rigid-body formula.
"""

from __future__ import annotations

__all__ = ["seat_velocity", "seat_acceleration"]


def seat_velocity(
    speed: float,
    lat_vel: float,
    heave_vel: float,
    roll_rate: float,
    yaw_rate: float,
    seat_x: float,
    seat_y: float,
    seat_z: float,
) -> tuple[float, float, float]:
    """Seat-point velocity (m/s), body axes: v + omega x r_s with omega = (p, 0, r)."""
    return (
        speed - yaw_rate * seat_y,
        lat_vel + yaw_rate * seat_x - roll_rate * seat_z,
        heave_vel + roll_rate * seat_y,
    )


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
) -> tuple[float, float, float]:
    """Seat-point inertial acceleration (m/s^2), body axes, gravity excluded.

    ``lat_vel_dot`` and ``heave_vel_dot`` are the time derivatives of the body-axis velocity
    components V and W (not yet including the omega x v terms, which are added here).
    """
    p = roll_rate
    r = yaw_rate
    ax_cg = -r * lat_vel
    ay_cg = lat_vel_dot + r * speed - p * heave_vel
    az_cg = heave_vel_dot + p * lat_vel
    return (
        ax_cg - yaw_acc * seat_y - r * r * seat_x + r * p * seat_z,
        ay_cg + yaw_acc * seat_x - roll_acc * seat_z - (r * r + p * p) * seat_y,
        az_cg + roll_acc * seat_y + p * r * seat_x - p * p * seat_z,
    )
