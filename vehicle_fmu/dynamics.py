"""Four-wheel vehicle model with Dugoff tyres: the pure-physics core (no FMI).

Seed paper section 2.1, eqs. (1)-(20): lateral velocity V, yaw rate r, roll rate p, heave
velocity W, plus the positions the springs and the plots need (roll angle, heave, yaw angle,
path X, Y); extended with the fore-aft motion the seed leaves out: forward speed U, pitch rate
q and angle theta (positive nose down), and the longitudinal actuators' acceleration ax_act
(docs/vehicle.md).

Axes and signs (ISO 8855)
-------------------------
* Vehicle axes: x forward, y left, z up, origin at the sprung-mass CG ("the CG", height h_cg).
* Yaw angle/rate positive counter-clockwise seen from above (a left turn has r > 0).
* Roll angle/rate positive about +x, i.e. right side down; in a left turn (lateral acceleration
  > 0) the body rolls outward, to the right, so roll > 0. The roll gradient is positive.
* Heave z, W positive up; z is the displacement from static equilibrium, so the static state is
  all zeros and the static wheel loads are the weight split m_T g b / (2 L), m_T g a / (2 L).
* Steering delta: front road-wheel angle, positive to the left (gives r > 0).
* Slip angles: alpha_f = delta - atan2(V_f, U_f), alpha_r = -atan2(V_r, U_r); a positive slip
  angle gives a positive (leftward) tyre force. tan(alpha) is formed in closed form,
  tan(delta - atan2(V_f, U_f)) = (U_f tan delta - V_f) / (U_f + V_f tan delta).
* Inputs ext_force_y, ext_force_z, ext_moment_x: force and moment the passenger exerts on the
  seat, body axes, applied at the seat point r_s = (seat_x, seat_y, seat_z) from the CG. Their
  moment about the CG, r_s x F, enters roll (seat_y F_z - seat_z F_y) and yaw (seat_x F_y); the
  pitch part (-seat_x F_z) has no degree of freedom to act on and is dropped.

Model
-----
Corner kinematics (seed eqs. 1-16). The seed's "w" is multiplied by 1/2 there although it is
called the half-track; here the corners sit at y = +-track/2 (half the track width). Corner
forward speeds U_l = U - (track/2) r, U_r = U + (track/2) r; lateral velocity at the roll axis
(where the unsprung masses and tyres are) V_f = V + a r + (h_cg - h_rc) p,
V_r = V - b r + (h_cg - h_rc) p; body vertical velocity at a corner W +- (track/2) p (+ left).

Suspension (per corner, forces on the body, positive up): wheel rate k and damper c on the
corner's vertical deflection z +- (track/2) phi and velocity W +- (track/2) p, plus an anti-roll
bar per axle whose moment -k_arb phi acts as the force pair -+k_arb phi / track. The rates are
"at the wheel" (motion ratios folded in).

Normal loads. F_z = static share + dynamic suspension force + the non-suspension load transfer.
The tyres' lateral forces act at the ground; each axle's unsprung mass passes them to the body
through the roll centre at h_rc (roll-centre force F_rc = F_y,axle - m_u,axle a_u) and carries
its own inertia at the wheel centre height h_u = wheel_radius. Moment balance of the axle's
unsprung part about its ground line gives the geometric/unsprung transfer

    Delta F_z (right = +, left = -) = (h_rc F_y,axle + (h_u - h_rc) m_u,axle a_u) / track

with a_u = dV/dt + (h_cg - h_rc) dp/dt + U r the unsprung masses' lateral acceleration. The
suspension carries the rest (the sprung mass's inertia at the arm h_cg - h_rc, through roll).
In a steady turn the total transfer is exactly the whole-car moment balance,
sum(y_i F_z,i) = -(m_s h_cg + m_u h_u) a_y - m_s g (h_cg - h_rc) phi. Because F_y depends on
F_z (Dugoff saturation) and a_u on F_y, the loads are found by one fixed-point pass: forces and
accelerations with the suspension-only loads, transfer from those, then the final forces. In
Dugoff's linear range F_y does not depend on F_z and the pass is exact; in saturation the axle
force is nearly insensitive to the left/right split (the contraction factor is about
mu h_rc / track ~ 0.06), so the remaining error is far below the transfer itself.

Tyres: Dugoff's lateral force per corner, with the corner's forward speed for the slip
velocity. Front forces are in wheel axes: F_y cos(delta) acts laterally and, at +-track/2,
(track/2) sin(delta) (F_fl - F_fr) acts in yaw; -F_y sin(delta) acts fore-aft. Drive and brake
forces F_x are imposed (quasi-static wheel slip) up to the grip mu F_z, and the lateral force
follows Dugoff's law within sqrt((mu F_z)^2 - F_x^2) (friction ellipse).

Longitudinal: m_T (dU/dt - V r) = sum F_x,body - F_aero - F_roll; ax_cmd passes a first-order
lag tau_ax (state ax_act) and the wheels are asked for m_T ax_act plus, with
road_load_feedforward, the road loads (balanced at the CG with speed_hold_at_cg, the seed's
implied drive force), so ax_cmd = 0 holds the speed. A stopped car is held (dU/dt >= 0 at
U = 0); below u_low the lateral tyre forces fade to zero at rest.

Pitch: (J_y + m_s h_q^2) dq/dt = M_susp,y - m_s h_q a_x + m_s g h_q theta - seat_x F_ext,z with
h_q = h_cg - h_pc; the corner deflections carry -a theta (front) and +b theta (rear).

Body equations (seed eqs. 17-20), with V, W the sprung CG's body-axis velocity components:

    m_T dV/dt + m_u (h_cg - h_rc) dp/dt
        = sum F_y - m_T U r + m_s p W + F_ext,y                                     (19)
    J_x dp/dt - m_s (h_cg - h_rc) dV/dt
        = M_susp + m_s g (h_cg - h_rc) phi + m_s (h_cg - h_rc) (U r - p W)
          - (h_cg - h_rc + seat_z) F_ext,y + seat_y F_ext,z + M_ext,x                (18)
    J_z dr/dt = a F_y,f cos(delta) - b F_y,r + (track/2) sin(delta) (F_fl - F_fr)
                + seat_x F_ext,y                                                    (17)
    m_s dW/dt = sum F_susp,dyn + F_ext,z - m_s p V                                  (20)

(18) is the sprung body's roll about its own CG: the suspension moment, the weight acting
through the CG displaced by -(h_cg - h_rc) phi from the roll axis (linearised in phi: the model
is first order in the roll angle, sin(phi) differs by < 0.1 % at the 5 deg the car reaches), and
the roll-centre force m_s a_y,s - F_ext,y at the arm h_cg - h_rc below the CG. (19) sums the
sprung mass (acceleration dV/dt + U r - p W) and the unsprung masses (dV/dt + (h_cg - h_rc)
dp/dt + U r; they do not roll). The seed writes the heave cross term with m_T; only the sprung
mass carries W, so m_s is used. The roll-yaw product of inertia is taken as zero (not in the
data set).

Path: yaw' = r, X' = U cos(yaw) - V sin(yaw), Y' = U sin(yaw) + V cos(yaw); roll' = p,
heave' = W (first order in the roll angle, like the body equations).

Outputs: lat_acc = dV/dt + U r at the CG (interface definition); the seat port is the
rigid-body transfer of :mod:`vehicle_fmu.seat`, whose CG acceleration also holds the second
order term -p W, so at a seat on the CG seat_ay = lat_acc - roll_rate * heave_vel.

Integration: :func:`step` is classical RK4 with the input varying linearly across the
communication step (first-order hold, docs/architecture.md) and ceil(h / max_substep)
substeps.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mscosim_slave.jit import ENABLED as _JIT
from mscosim_slave.jit import buffer, jit, vector

from .params import VehicleParams
from .seat import seat_acceleration, seat_velocity

__all__ = [
    "STATE_NAMES",
    "INPUT_NAMES",
    "OUTPUT_NAMES",
    "DEFAULT_MAX_SUBSTEP",
    "VehicleModel",
    "model_for",
    "initial_state",
    "derivatives",
    "outputs",
    "step",
]

STATE_NAMES: tuple[str, ...] = (
    "lat_vel",  # m/s    V, CG lateral velocity (body axes)
    "yaw_rate",  # rad/s  r
    "roll_rate",  # rad/s  p
    "roll",  # rad    phi
    "heave_vel",  # m/s    W
    "heave",  # m      z, from static equilibrium
    "yaw",  # rad    psi
    "x",  # m      X, earth-fixed path
    "y",  # m      Y, earth-fixed path
    "speed",  # m/s    U, forward speed (body axes)
    "pitch_rate",  # rad/s  q, positive nose down
    "pitch",  # rad    theta, positive nose down
    "ax_act",  # m/s^2  acceleration the actuators ask for (ax_cmd through the lag tau_ax)
)

INPUT_NAMES: tuple[str, ...] = (
    "steer",  # rad  front road-wheel angle
    "ext_force_y",  # N    passenger's lateral force on the seat, body axes
    "ext_force_z",  # N    passenger's vertical force on the seat, body axes
    "ext_moment_x",  # N m  passenger's roll moment on the seat
    "ax_cmd",  # m/s^2  commanded longitudinal acceleration (0: hold the speed)
    "roll_moment_cmd",  # N m  active anti-roll moment on the body, about +x
    "road_grade",  # rad  road grade under the car, positive uphill
    "road_bank",  # rad  road bank under the car, positive right side down
)

_SPEED = STATE_NAMES.index("speed")
_AX_ACT = STATE_NAMES.index("ax_act")

#: Inputs a caller may leave out of an input vector (trailing, 0 when absent): a lateral-only
#: input (steer and the passenger's reactions) drives the car at constant speed on a flat
#: road, as before the longitudinal dynamics and the road's grade and bank existed.
OPTIONAL_INPUTS = 4
_GRADE = INPUT_NAMES.index("road_grade")
_BANK = INPUT_NAMES.index("road_bank")

OUTPUT_NAMES: tuple[str, ...] = (
    # interface outputs (the port tables of docs/fmus.md), in this order
    "seat_vy",  # m/s
    "seat_vz",  # m/s
    "seat_ay",  # m/s^2
    "seat_az",  # m/s^2
    "roll",  # rad
    "roll_rate",  # rad/s
    "roll_acc",  # rad/s^2
    "yaw_rate",  # rad/s
    "lat_acc",  # m/s^2
    "lat_vel",  # m/s
    # extras
    "yaw_acc",  # rad/s^2
    "heave",  # m
    "heave_vel",  # m/s
    "heave_acc",  # m/s^2  dW/dt
    "yaw",  # rad
    "x",  # m
    "y",  # m
    "seat_vx",  # m/s
    "seat_ax",  # m/s^2
    "fz_fl",  # N  normal loads (front-left, front-right, rear-left, rear-right)
    "fz_fr",  # N
    "fz_rl",  # N
    "fz_rr",  # N
    "fy_fl",  # N  tyre lateral forces, wheel axes
    "fy_fr",  # N
    "fy_rl",  # N
    "fy_rr",  # N
    "alpha_f",  # rad  front slip angle at the axle centre, delta - atan2(V_f, U)
    "alpha_r",  # rad  rear slip angle at the axle centre, -atan2(V_r, U)
    "speed",  # m/s  forward speed U
    "long_acc",  # m/s^2  CG longitudinal inertial acceleration dU/dt - V r
    "pitch",  # rad    body pitch, positive nose down
    "pitch_rate",  # rad/s
    "pitch_acc",  # rad/s^2
    "fx_fl",  # N  tyre longitudinal forces, wheel axes
    "fx_fr",  # N
    "fx_rl",  # N
    "fx_rr",  # N
    "ax_act",  # m/s^2  acceleration the actuators ask for (ax_cmd through the lag)
)

DEFAULT_MAX_SUBSTEP = 0.025
"""s. Longest RK4 substep of :func:`step` unless the caller gives one; see also
:meth:`VehicleModel.max_substep`, which shortens it at low speed where the tyre modes are fast."""

# |lambda h| kept below this for the fastest tyre (lateral/yaw) mode, about (C_f + C_r) / (m U)
# fast: RK4 is stable up to 2.78, and at 1.0 it damps that (only decaying) mode within 2 % of
# exact per substep, while the response at manoeuvre frequencies is untouched: against the
# monolithic reference the co-simulation error is the same as with 0.5 (docs/convergence.md).
_STIFF_LAMBDA_H = 1.0

# Derived constants of one parameter set, in the order every kernel unpacks them (the kernels
# are module-level so that numba can compile them; the frozen VehicleParams stays the API and
# is converted once, by _constants).
_K_NAMES: tuple[str, ...] = (
    "a", "b", "half", "hp", "m_t", "m_s", "mu0", "a_s", "c_f", "c_r", "two_c_f", "two_c_r",
    "k_f", "k_r", "d_f", "d_r", "arb_f", "arb_r", "act_t", "sx", "sy", "sz", "inv_jz",
    "inv_ms", "inv_mt", "inv_jq", "ms_hq", "ms_g_hq", "fz_static_f", "fz_static_r",
    "unsprung_f", "unsprung_r", "long_transfer", "h_rc_t", "ms_g_hp", "ms_hp", "ext_y_arm",
    "i11", "i12", "i21", "i22", "au1", "au2", "u_low", "inv_u_low", "den_floor", "drag",
    "roll_res", "feedforward", "hold_at_cg", "share_f", "share_r", "power", "lag",
    "tyre_rate_speed", "gravity", "wheel_mass_f", "wheel_mass_r",
)
(_K_A, _K_B, _K_HALF, _K_HP, _K_M_T, _K_M_S, _K_MU0, _K_A_S, _K_C_F, _K_C_R, _K_TWO_C_F,
 _K_TWO_C_R) = range(12)
_K_SX = _K_NAMES.index("sx")
_K_U_LOW = _K_NAMES.index("u_low")
_K_INV_JZ = _K_NAMES.index("inv_jz")
_K_SHARE_F, _K_SHARE_R, _K_POWER, _K_LAG, _K_TYRE_RATE, _K_G = (_K_NAMES.index(n) for n in (
    "share_f", "share_r", "power", "lag", "tyre_rate_speed", "gravity"))


def _constants(p: VehicleParams) -> tuple[float, ...]:
    """The derived constants of ``p`` in the order of _K_NAMES (plain floats)."""
    a, b = float(p.a), float(p.b)
    half = 0.5 * p.track
    inv_track = 1.0 / p.track
    hp, hq, h_rc = p.roll_arm, p.pitch_arm, float(p.h_rc)
    m_t, m_s, m_u = float(p.m_total), float(p.m_sprung), p.m_unsprung
    length, g = p.wheelbase, float(p.gravity)
    # Inverse of the constant lateral/roll mass matrix [[m_T, m_u hp], [-m_s hp, J_x]].
    det = m_t * p.j_x + m_u * m_s * hp * hp
    i11, i12, i21, i22 = p.j_x / det, -m_u * hp / det, m_s * hp / det, m_t / det
    u_low = float(p.u_low)
    values = {
        "a": a, "b": b, "half": half, "hp": hp, "m_t": m_t, "m_s": m_s, "mu0": float(p.mu),
        "a_s": float(p.a_s), "c_f": float(p.c_f), "c_r": float(p.c_r),
        "two_c_f": 2.0 * p.c_f, "two_c_r": 2.0 * p.c_r,
        "k_f": float(p.k_susp_f), "k_r": float(p.k_susp_r), "d_f": float(p.c_susp_f),
        "d_r": float(p.c_susp_r), "arb_f": p.k_arb_f * inv_track, "arb_r": p.k_arb_r * inv_track,
        # The active roll moment acts like an active anti-roll bar, split evenly between the
        # axles.
        "act_t": 0.5 * inv_track,
        "sx": float(p.seat_x), "sy": float(p.seat_y), "sz": float(p.seat_z),
        "inv_jz": 1.0 / p.j_z, "inv_ms": 1.0 / m_s, "inv_mt": 1.0 / m_t,
        "inv_jq": 1.0 / (p.j_y + m_s * hq * hq), "ms_hq": m_s * hq, "ms_g_hq": m_s * g * hq,
        "fz_static_f": m_t * g * b / (2.0 * length), "fz_static_r": m_t * g * a / (2.0 * length),
        # Unsprung masses split like the static loads so that they share the CG's x position.
        "unsprung_f": (p.wheel_radius - h_rc) * m_u * b / length * inv_track,
        "unsprung_r": (p.wheel_radius - h_rc) * m_u * a / length * inv_track,
        # Longitudinal load transfer per wheel that bypasses the pitch springs: the sprung
        # mass's inertia at the pitch axis (anti-dive/anti-squat) and the unsprung masses' own.
        "long_transfer": (m_s * p.h_pc + m_u * p.wheel_radius) / (2.0 * length),
        "h_rc_t": h_rc * inv_track, "ms_g_hp": m_s * g * hp, "ms_hp": m_s * hp,
        "ext_y_arm": hp + p.seat_z,
        "i11": i11, "i12": i12, "i21": i21, "i22": i22,
        # Unsprung acceleration a_u = dV/dt + hp dp/dt + U r, as a combination of R1, R2.
        "au1": i11 + hp * i21, "au2": i12 + hp * i22,
        "u_low": u_low, "inv_u_low": 1.0 / u_low, "den_floor": 1e-9 * u_low,
        "drag": 0.5 * p.air_density * p.drag_area, "roll_res": p.f_roll * m_t * g,
        "feedforward": 1.0 if p.road_load_feedforward == 1.0 else 0.0,
        "hold_at_cg": 1.0 if p.speed_hold_at_cg == 1.0 else 0.0,
        "share_f": float(p.drive_front_share), "share_r": 1.0 - p.drive_front_share,
        "power": float(p.drive_power), "lag": 1.0 / p.tau_ax,
        # Fastest tyre (lateral/yaw) decay rate times the speed, from the diagonal of the
        # bicycle matrix (1/s times m/s): the rate is this over max(U, u_low).
        "tyre_rate_speed": 2.0 * (p.c_f + p.c_r) / p.m_total + 2.0 * (
            p.a**2 * p.c_f + p.b**2 * p.c_r) / p.j_z,
        "gravity": g,
        # Unsprung mass per wheel (kg): on a grade or bank only its weight's normal part
        # changes the load directly; the sprung mass's goes through the springs (heave).
        "wheel_mass_f": 0.5 * m_u * b / length, "wheel_mass_r": 0.5 * m_u * a / length,
    }
    return tuple(float(values[name]) for name in _K_NAMES)


@jit
def _dugoff(t: float, fz: float, two_c: float, c: float, speed: float, mu0: float,
            a_s: float) -> float:
    # Copy of dugoff.lateral_force_scalar (tests keep them identical) without its keyword
    # and default handling.
    if fz <= 0.0:
        return 0.0
    abs_t = t if t >= 0.0 else -t
    mu = mu0 * (1.0 - a_s * speed * abs_t)
    if mu <= 0.0:
        return 0.0
    grip = mu * fz
    demand = two_c * abs_t
    if grip >= demand:
        return c * t
    force = grip - grip * grip / (2.0 * demand)
    return force if t > 0.0 else -force


@jit
def _grip_of(t: float, fz: float, speed: float, mu0: float, a_s: float) -> float:
    # Dugoff's speed-reduced friction times load (N): the most force the tyre can give.
    if fz <= 0.0:
        return 0.0
    mu = mu0 * (1.0 - a_s * speed * (t if t >= 0.0 else -t))
    return mu * fz if mu > 0.0 else 0.0


@jit
def _lateral(t: float, grip: float, two_c: float, c: float) -> float:
    # Dugoff's lateral force for a given grip (dugoff.lateral_force_scalar with mu fz = grip;
    # tests keep the two identical).
    abs_t = t if t >= 0.0 else -t
    demand = two_c * abs_t
    if grip >= demand:
        return c * t
    if grip <= 0.0:
        return 0.0
    force = grip - grip * grip / (2.0 * demand)
    return force if t > 0.0 else -force


@jit
def _combined(t: float, grip: float, fx: float, two_c: float, c: float) -> tuple[float, float]:
    # The longitudinal force fx is imposed (quasi-static wheel slip), up to the grip; the
    # lateral force follows Dugoff's law within the friction left over (friction ellipse).
    if fx > grip:
        return grip, 0.0
    if fx < -grip:
        return -grip, 0.0
    if fx == 0.0:
        return 0.0, _lateral(t, grip, two_c, c)
    return fx, _lateral(t, math.sqrt(grip * grip - fx * fx), two_c, c)


@jit
def _wheels(k, demand: float, ue: float, cd: float, sd: float, n_fl: float, n_fr: float,
            n_rl: float, n_rr: float, t_fl: float, t_fr: float, t_rl: float, t_rr: float,
            f_fl: float, f_fr: float, f_rl: float, f_rr: float, ul: float, ur: float,
            fade: float, fey: float) -> tuple[float, ...]:
    """Share the drive/brake force between the wheels, apply the friction ellipse, and
    sum the forces: (F_y front, F_y rear, dr/dt, F_x body, the four F_x, the four F_y)."""
    a, b, half = k[_K_A], k[_K_B], k[_K_HALF]
    mu0, a_s = k[_K_MU0], k[_K_A_S]
    c_f, c_r, two_c_f, two_c_r = k[_K_C_F], k[_K_C_R], k[_K_TWO_C_F], k[_K_TWO_C_R]
    x_fl = x_fr = x_rl = x_rr = 0.0
    if demand > 0.0:
        cap = k[_K_POWER] / ue
        demand = demand if demand < cap else cap
        x_fl = x_fr = 0.5 * k[_K_SHARE_F] * demand / cd
        x_rl = x_rr = 0.5 * k[_K_SHARE_R] * demand
    elif demand < 0.0:
        # Brake force in proportion to the loads: every wheel at the same share of its grip.
        total = (n_fl + n_fr) + (n_rl + n_rr)
        per_n = demand / total if total > 0.0 else 0.0
        x_fl = per_n * (n_fl if n_fl > 0.0 else 0.0) / cd
        x_fr = per_n * (n_fr if n_fr > 0.0 else 0.0) / cd
        x_rl = per_n * (n_rl if n_rl > 0.0 else 0.0)
        x_rr = per_n * (n_rr if n_rr > 0.0 else 0.0)
    # Only tyres with a drive or brake force need the combined law (and their grip again).
    if x_fl != 0.0 or x_fr != 0.0:
        x_fl, f_fl = _combined(t_fl, _grip_of(t_fl, n_fl, ul, mu0, a_s), x_fl, two_c_f, c_f)
        x_fr, f_fr = _combined(t_fr, _grip_of(t_fr, n_fr, ur, mu0, a_s), x_fr, two_c_f, c_f)
        f_fl *= fade
        f_fr *= fade
    if x_rl != 0.0 or x_rr != 0.0:
        x_rl, f_rl = _combined(t_rl, _grip_of(t_rl, n_rl, ul, mu0, a_s), x_rl, two_c_r, c_r)
        x_rr, f_rr = _combined(t_rr, _grip_of(t_rr, n_rr, ur, mu0, a_s), x_rr, two_c_r, c_r)
        f_rl *= fade
        f_rr *= fade
    fy_f = (f_fl + f_fr) * cd + (x_fl + x_fr) * sd
    fy_r = f_rl + f_rr
    rd = (
        a * fy_f
        - b * fy_r
        + half * sd * (f_fl - f_fr)
        + half * (cd * (x_fr - x_fl) + (x_rr - x_rl))
        + k[_K_SX] * fey
    ) * k[_K_INV_JZ]
    fx_body = ((x_fl + x_fr) * cd - (f_fl + f_fr) * sd) + (x_rl + x_rr)
    return fy_f, fy_r, rd, fx_body, x_fl, x_fr, x_rl, x_rr, f_fl, f_fr, f_rl, f_rr


@jit
def _accel(k, v: float, r: float, pr: float, phi: float, w: float, z: float, u: float,
           q: float, th: float, aa: float, sd: float, cd: float, fey: float, fez: float,
           mx: float, mroll: float, slope: float, lean: float, level: float,
           rise: float) -> tuple[float, ...]:
    """(dV/dt, dr/dt, dp/dt, dW/dt, dU/dt, dq/dt, the four normal loads, the four lateral and
    the four longitudinal tyre forces) for steering sin/cos (sd, cd), the actuators'
    acceleration aa, the external loads and the road's gravity components (:func:`road`);
    ``k`` holds the constants of _K_NAMES."""
    (a, b, half, hp, m_t, m_s, mu0, a_s, c_f, c_r, two_c_f, two_c_r, k_f, k_r, d_f, d_r,
     arb_f, arb_r, act_t, sx, sy, sz, inv_jz, inv_ms, inv_mt, inv_jq, ms_hq, ms_g_hq,
     fz_static_f, fz_static_r, unsprung_f, unsprung_r, long_transfer, h_rc_t, ms_g_hp, ms_hp,
     ext_y_arm, i11, i12, i21, i22, au1, au2, u_low, inv_u_low, den_floor, drag, roll_res,
     feedforward, hold_at_cg, share_f, share_r, power, lag, tyre_rate_speed, gravity,
     wheel_mass_f, wheel_mass_r) = k
    # Expressions are grouped as (left op right) pairs so that mirroring the input swaps
    # left and right terms exactly and the mirrored run is bitwise the negated one.
    ue = u if u > u_low else u_low
    fade = 1.0 if u >= u_low else (u if u > 0.0 else 0.0) * inv_u_low
    ul = ue - half * r
    ur = ue + half * r
    vf = v + a * r + hp * pr
    vr = v - b * r + hp * pr
    td = sd / cd
    den = ul + vf * td
    t_fl = (ul * td - vf) / (den if den > den_floor else den_floor)
    den = ur + vf * td
    t_fr = (ur * td - vf) / (den if den > den_floor else den_floor)
    t_rl = -vr / (ul if ul > den_floor else den_floor)
    t_rr = -vr / (ur if ur > den_floor else den_floor)

    zf = z - a * th
    zb = z + b * th
    wf = w - a * q
    wb = w + b * q
    bar_f = arb_f * phi - act_t * mroll
    bar_r = arb_r * phi - act_t * mroll
    s_fl = (-k_f * (zf + half * phi) - d_f * (wf + half * pr)) - bar_f
    s_fr = (-k_f * (zf - half * phi) - d_f * (wf - half * pr)) + bar_f
    s_rl = (-k_r * (zb + half * phi) - d_r * (wb + half * pr)) - bar_r
    s_rr = (-k_r * (zb - half * phi) - d_r * (wb - half * pr)) + bar_r

    r2 = (
        half * ((s_fl - s_fr) + (s_rl - s_rr))
        + ms_g_hp * level * phi
        + ms_hp * ((u * r - pr * w) + lean)
        - ext_y_arm * fey
        + sy * fez
        + mx
    )
    r1_rest = fey - m_t * u * r + m_s * pr * w - m_t * lean

    # Longitudinal transfer from the acceleration the actuators ask for: exact while the
    # tyres deliver it; at the friction limit the car decelerates less and the transfer
    # is overstated by the shortfall.
    # The grade is a road load (the feed-forward balances it, so ax_cmd = 0 still holds the
    # speed on a hill); the transfer follows the fore-aft specific force, gravity's included.
    road = drag * u * u + (roll_res * level if u > 0.0 else 0.0) + m_t * slope
    ax_est = (aa if feedforward != 0.0 else aa - road * inv_mt) - v * r
    tx = long_transfer * (ax_est + slope)

    # Pass 0: suspension-only loads (plus the longitudinal transfer).
    static_f = fz_static_f - wheel_mass_f * rise
    static_r = fz_static_r - wheel_mass_r * rise
    n_fl = static_f + s_fl - tx
    n_fr = static_f + s_fr - tx
    n_rl = static_r + s_rl + tx
    n_rr = static_r + s_rr + tx
    f_fl = _dugoff(t_fl, n_fl, two_c_f, c_f, ul, mu0, a_s)
    f_fr = _dugoff(t_fr, n_fr, two_c_f, c_f, ur, mu0, a_s)
    f_rl = _dugoff(t_rl, n_rl, two_c_r, c_r, ul, mu0, a_s)
    f_rr = _dugoff(t_rr, n_rr, two_c_r, c_r, ur, mu0, a_s)
    if fade < 1.0:
        f_fl *= fade
        f_fr *= fade
        f_rl *= fade
        f_rr *= fade
    fy_f = (f_fl + f_fr) * cd
    fy_r = f_rl + f_rr
    a_u = au1 * ((fy_f + fy_r) + r1_rest) + au2 * r2 + u * r

    # Pass 1: add the roll-centre/unsprung transfer found from pass 0.
    tr_f = h_rc_t * fy_f + unsprung_f * (a_u + lean)
    tr_r = h_rc_t * fy_r + unsprung_r * (a_u + lean)
    n_fl = n_fl - tr_f
    n_fr = n_fr + tr_f
    n_rl = n_rl - tr_r
    n_rr = n_rr + tr_r
    f_fl = _dugoff(t_fl, n_fl, two_c_f, c_f, ul, mu0, a_s)
    f_fr = _dugoff(t_fr, n_fr, two_c_f, c_f, ur, mu0, a_s)
    f_rl = _dugoff(t_rl, n_rl, two_c_r, c_r, ul, mu0, a_s)
    f_rr = _dugoff(t_rr, n_rr, two_c_r, c_r, ur, mu0, a_s)
    if fade < 1.0:
        f_fl *= fade
        f_fr *= fade
        f_rl *= fade
        f_rr *= fade

    # Drive and brake force the longitudinal controller asks of the wheels (N); with the
    # speed hold at the CG the road loads are balanced there instead (hold).
    hold = 0.0
    if feedforward == 0.0:
        demand = m_t * aa
    elif hold_at_cg != 0.0:
        demand = m_t * aa
        hold = road + sd * (f_fl + f_fr) - m_t * v * r
    else:
        demand = m_t * (aa - v * r) + road + sd * (f_fl + f_fr)
    if demand == 0.0:
        # Speed hold at the CG, or coasting: no tyre carries a longitudinal force.
        fy_f = (f_fl + f_fr) * cd
        fy_r = f_rl + f_rr
        x_fl = x_fr = x_rl = x_rr = 0.0
        rd = (a * fy_f - b * fy_r + half * sd * (f_fl - f_fr) + sx * fey) * inv_jz
        fx_body = -(f_fl + f_fr) * sd
    else:
        fy_f, fy_r, rd, fx_body, x_fl, x_fr, x_rl, x_rr, f_fl, f_fr, f_rl, f_rr = _wheels(
            k, demand, ue, cd, sd, n_fl, n_fr, n_rl, n_rr, t_fl, t_fr, t_rl, t_rr,
            f_fl, f_fr, f_rl, f_rr, ul, ur, fade, fey)
    r1 = (fy_f + fy_r) + r1_rest
    vd = i11 * r1 + i12 * r2
    pd = i21 * r1 + i22 * r2
    wd = (((s_fl + s_fr) + (s_rl + s_rr)) + fez) * inv_ms - pr * v + rise
    ud = v * r + ((fx_body + hold) - road) * inv_mt
    if u <= 0.0 and ud < 0.0:
        ud = 0.0  # the brakes hold a stopped car; it never rolls backwards
    ax = ud - v * r
    qd = (
        b * (s_rl + s_rr) - a * (s_fl + s_fr) - ms_hq * (ax + slope) + ms_g_hq * level * th
        - sx * fez
    ) * inv_jq
    return (vd, rd, pd, wd, ud, qd, n_fl, n_fr, n_rl, n_rr, f_fl, f_fr, f_rl, f_rr,
            x_fl, x_fr, x_rl, x_rr)


@jit
def road(g: float, grade: float, bank: float) -> tuple[float, float, float, float]:
    """Gravity's components on a road of ``grade`` (rad, uphill positive) and ``bank`` (rad,
    right side down positive), for :func:`_accel`: (slope = g sin(grade), the fore-aft
    deceleration; lean = g cos(grade) sin(bank), the pull to the lower side; level =
    cos(grade) cos(bank), the share of g normal to the road; rise = g (1 - level), the weight
    the springs' static preload no longer carries). Gravity in vehicle axes is
    (-slope, -lean, -g level); a flat road gives (0, 0, 1, 0) exactly."""
    cg = math.cos(grade)
    level = cg * math.cos(bank)
    return g * math.sin(grade), g * cg * math.sin(bank), level, g * (1.0 - level)


@jit
def _tyre_rate(k, speed: float, lowest: float) -> float:
    """VehicleModel.tyre_rate_at over the speeds from ``lowest`` to ``speed`` (1/s)."""
    rate_speed, u_low = k[_K_TYRE_RATE], k[_K_U_LOW]
    if lowest >= u_low:
        return rate_speed / lowest
    if speed >= u_low:
        return rate_speed / u_low
    return rate_speed * (speed if speed > 0.0 else 0.0) / (u_low * u_low)


@jit
def _substep(k, speed: float, lowest: float) -> float:
    """VehicleModel.substep_at over the speeds from ``lowest`` to ``speed`` (s)."""
    rate = _tyre_rate(k, speed, lowest)
    return DEFAULT_MAX_SUBSTEP if rate * DEFAULT_MAX_SUBSTEP <= _STIFF_LAMBDA_H else (
        _STIFF_LAMBDA_H / rate)


@jit
def _substeps(k, x, h: float) -> int:
    """RK4 substeps of a step ``h`` from state ``x``: over the step the speed moves by about
    ax_act h (the actuator lag keeps it from more); the substep bounds the fastest tyre mode
    over that range, doubled."""
    speed = x[_SPEED]
    swing = 2.0 * abs(x[_AX_ACT]) * h
    n = math.ceil(h / _substep(k, speed + swing, speed - swing) - 1e-9)
    return n if n > 1 else 1


@jit
def _advance(k, x, u0, u1, h: float, n: int, out) -> float:
    """RK4 over n substeps of h / n, input linear from u0 to u1, into ``out`` (vectors of
    :func:`mscosim_slave.jit.vector`; ``k`` the constants of _K_NAMES). Returns the sum of
    the new state: not finite if any state is not."""
    if n <= 0:
        n = _substeps(k, x, h)
    # Indexed, not unpacked: x and the inputs may carry trailing entries of an extension
    # (the tilting seat's states and command, vehicle_fmu/tilting_seat.py).
    v, r, pr, phi, w, z, psi = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
    px, py, u, q, th, aa = x[7], x[8], x[9], x[10], x[11], x[12]
    d0, y0, z0, m0, c0, o0 = u0[0], u0[1], u0[2], u0[3], u0[4], u0[5]
    # The road changes over metres, a step covers a few centimetres: its mean over the step.
    slope, lean, level, rise = road(k[_K_G], 0.5 * (u0[_GRADE] + u1[_GRADE]),
                                    0.5 * (u0[_BANK] + u1[_BANK]))
    dd = u1[0] - d0
    dy = u1[1] - y0
    dz = u1[2] - z0
    dm = u1[3] - m0
    dc = u1[4] - c0
    do = u1[5] - o0
    hs = h / n
    h2 = 0.5 * hs
    h6 = hs / 6.0
    inv_n = 1.0 / n
    sd_a = math.sin(d0)
    cd_a = math.cos(d0)
    sin = math.sin
    cos = math.cos
    lag = k[_K_LAG]
    for i_sub in range(n):
        s_m = (i_sub + 0.5) * inv_n
        s_b = (i_sub + 1) * inv_n
        s_a = i_sub * inv_n
        ya = y0 + dy * s_a
        za = z0 + dz * s_a
        ma = m0 + dm * s_a
        ca = c0 + dc * s_a
        oa = o0 + do * s_a
        dl_m = d0 + dd * s_m
        sd_m = sin(dl_m)
        cd_m = cos(dl_m)
        ym = y0 + dy * s_m
        zm = z0 + dz * s_m
        mm = m0 + dm * s_m
        cm = c0 + dc * s_m
        om = o0 + do * s_m
        dl_b = d0 + dd * s_b
        sd_b = sin(dl_b)
        cd_b = cos(dl_b)
        yb = y0 + dy * s_b
        zb = z0 + dz * s_b
        mb = m0 + dm * s_b
        cb = c0 + dc * s_b
        ob = o0 + do * s_b

        # stage 1
        a1, b1, c1, e1, g1, j1 = _accel(k, v, r, pr, phi, w, z, u, q, th, aa, sd_a, cd_a,
                                       ya, za, ma, oa, slope, lean, level, rise)[:6]
        l1 = (ca - aa) * lag
        cp = cos(psi)
        sp = sin(psi)
        x1 = u * cp - v * sp
        q1 = u * sp + v * cp
        # stage 2
        v2 = v + h2 * a1
        r2 = r + h2 * b1
        p2 = pr + h2 * c1
        f2 = phi + h2 * pr
        w2 = w + h2 * e1
        z2 = z + h2 * w
        s2 = psi + h2 * r
        u2 = u + h2 * g1
        k2 = q + h2 * j1
        t2 = th + h2 * q
        n2 = aa + h2 * l1
        a2, b2, c2, e2, g2, j2 = _accel(k, v2, r2, p2, f2, w2, z2, u2, k2, t2, n2, sd_m, cd_m,
                                       ym, zm, mm, om, slope, lean, level, rise)[:6]
        l2 = (cm - n2) * lag
        cp = cos(s2)
        sp = sin(s2)
        x2 = u2 * cp - v2 * sp
        q2 = u2 * sp + v2 * cp
        # stage 3
        v3 = v + h2 * a2
        r3 = r + h2 * b2
        p3 = pr + h2 * c2
        f3 = phi + h2 * p2
        w3 = w + h2 * e2
        z3 = z + h2 * w2
        s3 = psi + h2 * r2
        u3 = u + h2 * g2
        k3 = q + h2 * j2
        t3 = th + h2 * k2
        n3 = aa + h2 * l2
        a3, b3, c3, e3, g3, j3 = _accel(k, v3, r3, p3, f3, w3, z3, u3, k3, t3, n3, sd_m, cd_m,
                                       ym, zm, mm, om, slope, lean, level, rise)[:6]
        l3 = (cm - n3) * lag
        cp = cos(s3)
        sp = sin(s3)
        x3 = u3 * cp - v3 * sp
        q3 = u3 * sp + v3 * cp
        # stage 4
        v4 = v + hs * a3
        r4 = r + hs * b3
        p4 = pr + hs * c3
        f4 = phi + hs * p3
        w4 = w + hs * e3
        z4 = z + hs * w3
        s4 = psi + hs * r3
        u4 = u + hs * g3
        k4 = q + hs * j3
        t4 = th + hs * k3
        n4 = aa + hs * l3
        a4, b4, c4, e4, g4, j4 = _accel(k, v4, r4, p4, f4, w4, z4, u4, k4, t4, n4, sd_b, cd_b,
                                       yb, zb, mb, ob, slope, lean, level, rise)[:6]
        l4 = (cb - n4) * lag
        cp = cos(s4)
        sp = sin(s4)
        x4 = u4 * cp - v4 * sp
        q4 = u4 * sp + v4 * cp

        # Positions first: their stage derivatives are the old velocities.
        phi = phi + h6 * (pr + 2.0 * (p2 + p3) + p4)
        z = z + h6 * (w + 2.0 * (w2 + w3) + w4)
        psi = psi + h6 * (r + 2.0 * (r2 + r3) + r4)
        px = px + h6 * (x1 + 2.0 * (x2 + x3) + x4)
        py = py + h6 * (q1 + 2.0 * (q2 + q3) + q4)
        th = th + h6 * (q + 2.0 * (k2 + k3) + k4)
        v = v + h6 * (a1 + 2.0 * (a2 + a3) + a4)
        r = r + h6 * (b1 + 2.0 * (b2 + b3) + b4)
        pr = pr + h6 * (c1 + 2.0 * (c2 + c3) + c4)
        w = w + h6 * (e1 + 2.0 * (e2 + e3) + e4)
        u = u + h6 * (g1 + 2.0 * (g2 + g3) + g4)
        q = q + h6 * (j1 + 2.0 * (j2 + j3) + j4)
        aa = aa + h6 * (l1 + 2.0 * (l2 + l3) + l4)
        if u < 0.0:
            u = 0.0  # a stage may overshoot the stop by a rounding error
        sd_a = sd_b
        cd_a = cd_b
    out[0] = v
    out[1] = r
    out[2] = pr
    out[3] = phi
    out[4] = w
    out[5] = z
    out[6] = psi
    out[7] = px
    out[8] = py
    out[9] = u
    out[10] = q
    out[11] = th
    out[12] = aa
    # One sum tells the caller whether every state stayed finite.
    return v + r + pr + phi + w + z + psi + px + py + u + q + th + aa


@jit
def _outputs(k, x, u, out) -> None:
    """Outputs (order of OUTPUT_NAMES) for state x and input u, into ``out``."""
    a, b, hp = k[_K_A], k[_K_B], k[_K_HP]
    sx, sy, sz, u_low = k[_K_SX], k[_K_SX + 1], k[_K_SX + 2], k[_K_U_LOW]
    v, r, pr, phi, w, z, psi = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
    px, py, us, q, th, aa = x[7], x[8], x[9], x[10], x[11], x[12]
    delta, fey, fez, mx, mroll = u[0], u[1], u[2], u[3], u[5]
    grade, bank = u[_GRADE], u[_BANK]
    slope, lean, level, rise = road(k[_K_G], grade, bank)
    (vd, rd, pd, wd, ud, qd, n_fl, n_fr, n_rl, n_rr, f_fl, f_fr, f_rl, f_rr,
     x_fl, x_fr, x_rl, x_rr) = _accel(k, v, r, pr, phi, w, z, us, q, th, aa, math.sin(delta),
                                      math.cos(delta), fey, fez, mx, mroll, slope, lean,
                                      level, rise)
    svx, svy, svz = seat_velocity(us, v, w, pr, r, sx, sy, sz, q)
    sax, say, saz = seat_acceleration(us, v, w, pr, r, vd, wd, pd, rd, sx, sy, sz, ud, q, qd)
    ue = us if us > u_low else u_low
    alpha_f = delta - math.atan2(v + a * r + hp * pr, ue)
    alpha_r = -math.atan2(v - b * r + hp * pr, ue)
    # Loads of lifted wheels are reported as 0, as the tyre sees them.
    # Roll and pitch are the body's attitude to the gravity vertical (what the passenger's
    # gravity needs): the suspension's angle plus the road's.
    values = (
        svy, svz, say, saz, phi + bank, pr, pd, r, vd + us * r, v, rd, z, w, wd, psi, px, py,
        svx, sax, max(n_fl, 0.0), max(n_fr, 0.0), max(n_rl, 0.0), max(n_rr, 0.0),
        f_fl, f_fr, f_rl, f_rr, alpha_f, alpha_r, us, ud - v * r, th - grade, q, qd,
        x_fl, x_fr, x_rl, x_rr, aa,
    )
    for i in range(len(values)):
        out[i] = values[i]


_F64 = np.dtype(np.float64)


def _as_floats(values: ArrayLike, size: int, what: str, optional: int = 0) -> Any:
    """A kernel vector (:func:`mscosim_slave.jit.vector`: float64 array for numba, plain floats
    for Python) of ``size`` entries; up to ``optional`` trailing entries may be left out,
    they are 0."""
    if _JIT:
        if type(values) is np.ndarray and values.shape == (size,) and values.dtype is _F64:
            return values  # the adapter's case: no copy
        out = np.ascontiguousarray(values, dtype=np.float64).reshape(-1)
        n = out.shape[0]
    else:
        if type(values) is np.ndarray:
            out = values.tolist()
        else:
            out = [float(v) for v in values]  # type: ignore[union-attr]
        n = len(out)
    if not size - optional <= n <= size:
        expected = size if not optional else f"{size - optional} to {size}"
        raise ValueError(f"{what} has {n} entries, expected {expected}")
    if n == size:
        return out
    return vector([*out.tolist(), *[0.0] * (size - n)] if _JIT else out + [0.0] * (size - n))


def _inputs(u: ArrayLike, what: str) -> Any:
    return _as_floats(u, len(INPUT_NAMES), what, OPTIONAL_INPUTS)


class VehicleModel:
    """The vehicle core bound to one parameter set, with its derived constants precomputed.

    The module-level functions of the core contract (:func:`derivatives`, :func:`outputs`,
    :func:`step`) are thin wrappers that look this object up by parameter identity; an FMU
    adapter can hold a ``VehicleModel`` directly and skip that look-up.
    """

    def __init__(self, params: VehicleParams) -> None:
        self.params = params.validate()
        self._k = vector(_constants(params))
        self.tyre_rate = self.tyre_rate_at(params.initial_speed)
        self.max_substep = self.substep_at(params.initial_speed)
        """Default RK4 substep (s) at the initial speed; :meth:`step` re-evaluates it at the
        speed of each step."""

    def tyre_rate_at(self, speed: float, lowest: float | None = None) -> float:
        """1/s. Fastest tyre mode's decay rate at forward speed ``speed`` (m/s), or the
        largest over speeds from ``lowest`` to ``speed``.

        It grows as 1/U down to u_low; below, the faded tyre forces make it fall as U/u_low^2
        to 0 at rest.
        """
        speed = float(speed)
        return _tyre_rate(self._k, speed, speed if lowest is None else float(lowest))

    def substep_at(self, speed: float, lowest: float | None = None) -> float:
        """s. Longest RK4 substep for speeds from ``lowest`` to ``speed``: |lambda h| <= 1 for
        the fastest tyre mode, at most DEFAULT_MAX_SUBSTEP."""
        speed = float(speed)
        return _substep(self._k, speed, speed if lowest is None else float(lowest))

    def initial_state(self) -> NDArray[np.float64]:
        """Static equilibrium, straight ahead at the origin at the initial speed."""
        x = np.zeros(len(STATE_NAMES))
        x[_SPEED] = self.params.initial_speed
        return x

    def derivatives(self, x: ArrayLike, u: ArrayLike) -> NDArray[np.float64]:
        """dx/dt in the order of STATE_NAMES for state x and input u (order of INPUT_NAMES)."""
        v, r, pr, phi, w, z, psi, _, _, us, q, th, aa = _as_floats(x, len(STATE_NAMES), "state")
        delta, fey, fez, mx, ax_cmd, mroll, grade, bank = _inputs(u, "input")
        vd, rd, pd, wd, ud, qd = _accel(
            self._k, v, r, pr, phi, w, z, us, q, th, aa, math.sin(delta), math.cos(delta), fey,
            fez, mx, mroll, *road(float(self.params.gravity), grade, bank),
        )[:6]
        cp = math.cos(psi)
        sp = math.sin(psi)
        return np.array([vd, rd, pd, pr, wd, w, r, us * cp - v * sp, us * sp + v * cp, ud, qd, q,
                         (ax_cmd - aa) / self.params.tau_ax])

    def outputs(self, x: ArrayLike, u: ArrayLike) -> NDArray[np.float64]:
        """Output vector in the order of OUTPUT_NAMES."""
        out = buffer(len(OUTPUT_NAMES))
        _outputs(self._k, _as_floats(x, len(STATE_NAMES), "state"), _inputs(u, "input"), out)
        return out if _JIT else np.array(out)

    def step(
        self,
        x: ArrayLike,
        u0: ArrayLike,
        u1: ArrayLike,
        h: float,
        max_substep: float | None = None,
    ) -> NDArray[np.float64]:
        """Advance the state by one communication step h (s), input linear from u0 to u1.

        RK4 with ceil(h / max_substep) substeps; ``max_substep`` defaults to
        :meth:`substep_at` the lowest speed the step may reach. Raises ``FloatingPointError``
        if the state becomes non-finite.
        """
        xs = _as_floats(x, len(STATE_NAMES), "state")
        ua = _inputs(u0, "u0")
        ub = _inputs(u1, "u1")
        if not h > 0.0:
            if h == 0.0:
                return np.array(xs, dtype=float)
            raise ValueError(f"communication step h = {h!r} must be >= 0")
        if max_substep is None:
            n = 0  # the kernel finds the substeps from the speed (_substeps)
        elif max_substep > 0.0:
            n = max(1, math.ceil(h / max_substep - 1e-9))
        else:
            raise ValueError(f"max_substep = {max_substep!r} must be > 0")
        out = buffer(len(STATE_NAMES))
        try:
            finite = math.isfinite(_advance(self._k, xs, ua, ub, h, n, out))
        except (ValueError, OverflowError, ZeroDivisionError):
            # math.sin/cos raise ValueError on an infinite yaw angle.
            finite = False
        if not finite:
            # Checked only now: a non-finite input always gives a non-finite state.
            ua, ub = [float(v) for v in ua], [float(v) for v in ub]
            if not math.isfinite(sum(ua) + sum(ub)):
                raise ValueError(f"non-finite vehicle input: u0={ua}, u1={ub}")
            n = n or _substeps(self._k, xs, h)
            raise FloatingPointError(
                f"vehicle state became non-finite over a step of {h} s ({n} substeps) from "
                f"x={list(xs)}, u0={ua}, u1={ub}. Likely causes: max_substep too long for the "
                f"tyre modes at speed {xs[_SPEED]:.4g} m/s "
                f"(try <= {self.substep_at(float(xs[_SPEED])):.4g} s), "
                "a slip angle beyond 90 deg (yaw rate or steer far out of range), or inputs "
                "(ext_force_*, ext_moment_x, roll_moment_cmd) large enough to overturn the body."
            )
        return out if _JIT else np.array(out)



# Identity-keyed cache: hashing a 28-field dataclass on every step() would cost ~2 us.
_MODELS: dict[int, tuple[VehicleParams, VehicleModel]] = {}
_MODELS_MAX = 64


def model_for(p: VehicleParams) -> VehicleModel:
    """The (cached) :class:`VehicleModel` of parameter object ``p``."""
    hit = _MODELS.get(id(p))
    if hit is not None and hit[0] is p:
        return hit[1]
    model = VehicleModel(p)
    if len(_MODELS) >= _MODELS_MAX:
        _MODELS.clear()
    # Keeping p in the entry keeps it alive, so its id cannot be reused while cached.
    _MODELS[id(p)] = (p, model)
    return model


def initial_state(p: VehicleParams) -> NDArray[np.float64]:
    """Static equilibrium, straight ahead at the origin: all states zero."""
    return model_for(p).initial_state()


def derivatives(x: ArrayLike, u: ArrayLike, p: VehicleParams) -> NDArray[np.float64]:
    """dx/dt (order of STATE_NAMES) for state x and input u (order of INPUT_NAMES)."""
    return model_for(p).derivatives(x, u)


def outputs(x: ArrayLike, u: ArrayLike, p: VehicleParams) -> NDArray[np.float64]:
    """Output vector (order of OUTPUT_NAMES) for state x and input u."""
    return model_for(p).outputs(x, u)


def step(
    x: ArrayLike,
    u0: ArrayLike,
    u1: ArrayLike,
    h: float,
    p: VehicleParams,
    max_substep: float | None = None,
) -> NDArray[np.float64]:
    """Advance x over one communication step h with the input linear from u0 to u1 (RK4)."""
    return model_for(p).step(x, u0, u1, h, max_substep)
