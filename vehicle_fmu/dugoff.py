"""Dugoff tyre model (Dugoff, Fancher & Segel 1970, SAE 700377).

For a tyre with slip angle alpha, longitudinal slip s, normal load F_z, cornering stiffness C_y
and longitudinal stiffness C_x::

    mu     = mu0 * (1 - A_s * V_s),   V_s = U * sqrt(s^2 + tan(alpha)^2)   (clamped at >= 0)
    lambda = mu * F_z * (1 + s) / (2 * sqrt((C_x s)^2 + (C_y tan(alpha))^2))
    f      = (2 - lambda) * lambda  if lambda < 1  else 1
    F_y    = C_y * tan(alpha) / (1 + s) * f
    F_x    = C_x * s / (1 + s) * f

Sign convention: a positive slip angle gives a positive lateral force (tyre axes, y to the left,
ISO 8855), a positive slip (driving) a positive longitudinal force.

Guards, both continuous so that they do not upset an ODE solver:

* F_z <= 0 (wheel lifted): no force. The force tends to 0 as F_z -> 0+, so this is continuous.
* alpha = 0 and s = 0 (lambda -> infinity): f = 1 and the force is C_y tan(alpha) = 0; no
  division is attempted.

With s = 0 the lateral force reduces to the closed form used by the hot path of the vehicle
model (:func:`lateral_force_scalar`)::

    F_y = C_y tan(alpha)                                     if mu F_z >= 2 C_y |tan(alpha)|
    F_y = sign(alpha) * mu F_z * (1 - mu F_z / (4 C_y |tan(alpha)|))     otherwise

which is C^1 at the switch (f'(1) = 0) and has no division by zero: the second branch is used
only when 2 C_y |tan(alpha)| > mu F_z >= 0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["tyre_forces", "lateral_force", "lateral_force_scalar", "friction_coefficient"]


def friction_coefficient(
    tan_alpha: ArrayLike, slip: ArrayLike, speed: ArrayLike, mu0: ArrayLike, a_s: float
) -> NDArray[np.float64]:
    """Dugoff's speed-reduced friction mu0 (1 - a_s V_s), clamped at 0 (dimensionless)."""
    t = np.asarray(tan_alpha, dtype=float)
    s = np.asarray(slip, dtype=float)
    v_slip = np.abs(np.asarray(speed, dtype=float)) * np.hypot(s, t)
    return np.maximum(np.asarray(mu0, dtype=float) * (1.0 - a_s * v_slip), 0.0)


def tyre_forces(
    tan_alpha: ArrayLike,
    fz: ArrayLike,
    c_y: ArrayLike,
    mu0: ArrayLike,
    speed: ArrayLike,
    a_s: float = 0.0115,
    slip: ArrayLike = 0.0,
    c_x: ArrayLike = 1.0e5,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Longitudinal and lateral Dugoff forces (N), element-wise (e.g. over the four corners).

    Parameters
    ----------
    tan_alpha : tangent of the slip angle (-); positive gives a positive (leftward) F_y.
    fz : normal load (N); values <= 0 mean a lifted wheel and give zero force.
    c_y : cornering stiffness (N/rad).
    mu0 : friction coefficient at zero slip velocity (-).
    speed : wheel forward speed U (m/s), for the slip velocity V_s = U sqrt(s^2 + tan^2 alpha).
    a_s : friction reduction per slip velocity (s/m).
    slip : longitudinal slip s (-), > -1.
    c_x : longitudinal stiffness (N per unit slip).

    Returns
    -------
    (F_x, F_y) as float arrays broadcast from the inputs.
    """
    t = np.asarray(tan_alpha, dtype=float)
    s = np.asarray(slip, dtype=float)
    load = np.maximum(np.asarray(fz, dtype=float), 0.0)
    cy = np.asarray(c_y, dtype=float)
    cx = np.asarray(c_x, dtype=float)
    mu = friction_coefficient(t, s, speed, mu0, a_s)
    grip = mu * load * (1.0 + s)
    demand = 2.0 * np.hypot(cx * s, cy * t)
    # lambda >= 1 (including the lambda -> infinity of zero slip) means the linear branch f = 1;
    # the quotient is formed only where demand > grip >= 0, hence demand > 0.
    saturated = demand > grip
    lam = np.divide(grip, demand, out=np.ones_like(demand * grip), where=saturated)
    f = np.where(saturated, (2.0 - lam) * lam, 1.0)
    fx = cx * s / (1.0 + s) * f
    fy = cy * t / (1.0 + s) * f
    return fx, fy


def lateral_force(
    tan_alpha: ArrayLike,
    fz: ArrayLike,
    c_y: ArrayLike,
    mu0: ArrayLike,
    speed: ArrayLike,
    a_s: float = 0.0115,
) -> NDArray[np.float64]:
    """Lateral Dugoff force (N) at zero longitudinal slip, element-wise (see module docstring)."""
    return tyre_forces(tan_alpha, fz, c_y, mu0, speed, a_s)[1]


def lateral_force_scalar(
    tan_alpha: float, fz: float, c_y: float, mu0: float, speed: float, a_s: float = 0.0115
) -> float:
    """Scalar twin of :func:`lateral_force` (s = 0), written for speed in the vehicle's RHS.

    Kept here beside the array version so the two stay one formula; the tests compare them.
    """
    if fz <= 0.0:
        return 0.0
    abs_t = tan_alpha if tan_alpha >= 0.0 else -tan_alpha
    mu = mu0 * (1.0 - a_s * speed * abs_t)
    if mu <= 0.0:
        return 0.0
    grip = mu * fz
    demand = 2.0 * c_y * abs_t
    if grip >= demand:
        return c_y * tan_alpha
    force = grip - grip * grip / (2.0 * demand)
    return force if tan_alpha > 0.0 else -force
