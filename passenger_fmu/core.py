r"""Physics core of the 12-DOF seated passenger (after Wu & Qiu 2020; seed section 2.2).

Knows nothing about FMI (see docs/architecture.md for the contract).

Model
-----
Four rigid modules stacked on the seat, bottom to top: pelvis/buttocks B3, lower torso B2,
upper torso B1, head H, with heights h_i, masses m_i and roll inertias I_i. Module i's centre
sits at height Z_i = sum_{j<i} h_j + h_i/2 above the seat point (the seat-pan surface on the
passenger's centreline); its mass centre is taken at that mid-height, as the h/2 lever arms
of eqs. 21-24 imply. Each module has a lateral y_i, vertical z_i and roll theta_i
coordinate relative to the *seat frame*: the vehicle body frame (ISO 8855: x forward, y left,
z up; roll positive right side down) carried along at the seat point. A positive theta
turns a module's top toward -y: its top point is at y - (h/2) theta, its bottom at
y + (h/2) theta (seed eqs. 21-24).

Coordinates. q = (y, z, theta) of B3, B2, B1, H (DOF_NAMES), measured as *deflections from
the static equilibrium under 1 g*, so the rest state is x = 0. State x = (q, dq/dt): the 12
positions, then the 12 velocities (STATE_NAMES).

Elements. Lateral, vertical and torsional spring-dampers join seat-B3 ("seat"), B3-B2
("lumbar"), B2-B1 ("thoracic"), B1-H ("neck") and the seat back to B2 ("back", contact at
``backrest_height``, offset e = backrest_height - Z_B2 from B2's centre). Each element's
deflection is linear in q, d_e = b_e . q (its connection vector): for a joint between a lower
module L and an upper module U

    lateral:   d = (y_U + h_U/2 theta_U) - (y_L - h_L/2 theta_L)   (seed eqs. 21-23)
    vertical:  d = z_U - z_L,         torsional:  d = theta_U - theta_L,

for the seat pan the lower body is the seat (eq. 24: d = y_B3 + h_B3/2 theta_B3, z_B3,
theta_B3) and for the backrest d = y_B2 - e theta_B2, z_B2, theta_B2. Then
K = sum k_e b_e b_e^T and C = sum c_e b_e b_e^T; M = diag(m, m, I) per module.

Gravity's geometric (P-delta) stiffness K_g. At rest the vertical elements carry
compressive preloads N_e (the weight above them, shared between seat pan and backrest as the
static solution K_zz z_s = -m g gives). A rolled module lifts or lowers its joint points at
second order, (h/2)(1 - cos theta) ~ (h/4) theta^2, and a preloaded element contributes
-N * (second-order gap change) to the potential energy. The vertical elements are sliders:
the seat pan and backrest along the seat's z axis, a joint along the mean axis of its two
modules (angle (theta_L + theta_U)/2), whose tilt adds the cross term N * Delta_y * psi
(Delta_y the joint's lateral shear). Hence, per element,

    seat pan:  K_g += -N (h_B3/2) E_thB3
    joint:     K_g += -N [(h_L/2) E_thL + (h_U/2) E_thU] + N (c s^T + s c^T),
               c = lateral connection vector of the joint, s = (e_thL + e_thU)/2
    backrest:  K_g += +N e E_thB2

The cross term is what makes the internal forces moment-free: in a steady lateral load the
seat reactions balance the body forces about the seat point exactly. For a rigid roll of the
whole stack about the seat point K_g reduces to the inverted pendulum's -sum m_i g Z_i, plus
N_back * backrest_height for the share of the weight the backrest carries (support from above
the seat stabilises). Without K_g the body would lean far too little under a lateral load and
the roll modes would be too high.

Loads. In the seat frame module i feels the pseudo-force -m_i (a_seat + alpha x r_i) plus
its weight m_i g_body, i.e. -m_i (f_seat + alpha x r_i) with the seat's specific force
(passenger_fmu.seat_motion; gravity in body axes tilts with roll phi and pitch theta)

    f_seat = (a_x - g sin(theta), a_y + g cos(theta) sin(phi), a_z + g cos(theta) cos(phi))

and alpha = (roll_acc, pitch_acc, d yaw_rate/dt), r_i = (0, 0, Z_i): the lateral part of
alpha x r_i is -roll_acc Z_i (pitch and yaw accelerations have no lateral component for r_i
on the z axis). The roll equation is written for relative roll: I_i (roll_acc + theta_i'')
= moment, so the frame's roll acceleration enters as -I_i roll_acc. With q measured from the
1-g equilibrium the forcing is

    M q'' + C q' + (K + K_g) q = B_w w,    w = (f_y, f_z - g, roll_acc),
    B_w: y_i <- -m_i f_y + m_i Z_i roll_acc,  z_i <- -m_i (f_z - g),  theta_i <- -I_i roll_acc.

Fore-aft and pitch (rigid transfer). The model has no fore-aft or pitch degree of freedom:
the body is taken as rigid in the sagittal plane, and the seat's longitudinal motion is
carried rigidly to the head's current position r_H = (0, y_H, Z_H + z_H) (from the 12-DOF
state, so a body leaning out of a turn carries its head off the centreline):

    f_bx = a_x - g sin(theta) + pitch_acc (Z_H + z_H) + roll_rate (pitch_rate y_H
           + yaw_rate (Z_H + z_H))

(alpha x r and omega x (omega x r), x components; the yaw-acceleration term yaw_acc y_H is not
on the port and below 0.01 m/s^2). The head does not pitch relative to the body: head_pitch =
theta. Pitch still acts on the lateral, vertical and roll dynamics through gravity's
components g cos(theta) sin(phi) and g cos(theta) cos(phi) in f_seat. Limits: no fore-aft
sway of the trunk, no nodding of the head, no fore-aft seat reaction; the trunk's fore-aft
compliance (a mode near 1-2 Hz in seated people) is not represented.

Linearisation and validity. The equations are linear in the deflections: rotation of the
element directions, the change of K_g with the vertical load (f_z != g), centripetal and
Coriolis terms of the frame rates (roll_rate^2 Z ~ 0.01 m/s^2, 2 yaw_rate dy/dt) and
products of deflections are dropped. The neglected terms are relative O(theta^2/6) against
kept ones: 0.7 % at 11.5 deg and 2 % at 20 deg of module roll, so the model is valid for
module rolls up to about 20 deg, more than the ~15 deg head roll of the Zamzuri ride. The
large seat motion stays exact on the input side: sin(phi) and cos(phi) are evaluated in w.

Discretisation. x' = A x + B w is integrated exactly with w varying linearly across a step
(first-order hold): one expm of [[A, B, 0], [0, 0, I], [0, 0, 0]] h gives Phi, G0, G1 with
x1 = Phi x0 + G0 w0 + G1 w1; they are cached per (params, h). ``step`` evaluates w at both
ends of the step from u0 and u1 and interpolates w, which is exact when w is linear in time;
it differs from interpolating u only through the curvature of sin/cos(phi) across one step
(O(h^2 roll_rate^2)). Being exact, any step size is stable.

Outputs. The head's inertial acceleration in body axes is a_seat + alpha x r_H + relative
acceleration; adding the gravity reaction gives the specific force in body axes

    f_b = (f_bx above, f_y - roll_acc Z_H + y_H'', f_z + z_H'')

Head axes are body axes rolled by theta_H about x, so f_head = R_x(theta_H)^T f_b, exactly
(cos/sin: the SVC model downstream is sensitive to the direction of gravity). The head's
angular velocity in body axes, (roll_rate + theta_H', pitch_rate, yaw_rate), in head axes is
(roll_rate + theta_H', cos(theta_H) pitch_rate + sin(theta_H) yaw_rate, -sin(theta_H)
pitch_rate + cos(theta_H) yaw_rate): a head rolled right side down tilts its y axis up, onto
the yaw axis.
Seat reactions are the forces the seat pan and backrest elements exert on the seat, plus the
static preloads: seat_force_z = -(supported mass) g at rest; seat_moment_x about the seat
point includes the backrest's lateral force at its height and the preloads acting at the
displaced contact points (weight times lateral offset).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from mscosim_slave.jit import ENABLED as JIT
from mscosim_slave.jit import buffer, jit, matrix, matvec, matvec_add, nonfinite, total, vector

from .params import MODULES, PassengerParams
from .seat_motion import (
    SEAT_PORT,
    U_AY,
    U_AZ,
    U_PITCH,
    U_PITCH_RATE,
    U_ROLL,
    U_ROLL_ACC,
    U_ROLL_RATE,
    U_YAW_RATE,
    fore_aft_transfer_k,
    head_axes_k,
    lateral_gravity_k,
    seat_specific_force_k,
    vertical_gravity_change_k,
)

Array = NDArray[np.float64]

INPUT_NAMES: tuple[str, ...] = SEAT_PORT
"""Seat port (passenger_fmu.seat_motion.SEAT_PORT): seat velocity (m/s) and inertial
acceleration (m/s^2, gravity excluded) in vehicle axes, body roll angle/rate/acceleration
(rad, rad/s, rad/s^2), yaw rate (rad/s), seat longitudinal acceleration (m/s^2), body pitch
angle/rate/acceleration (rad, rad/s, rad/s^2); seat_vy and seat_vz are not used."""

OUTPUT_NAMES: tuple[str, ...] = (
    "head_fx", "head_fy", "head_fz", "head_wx", "head_wy", "head_wz",
    "head_roll", "head_pitch", "head_roll_rel", "head_y_rel",
    "seat_force_y", "seat_force_z", "seat_moment_x",
    "head_z_rel", "pelvis_y_rel", "pelvis_roll_rel", "lower_torso_roll_rel",
    "upper_torso_roll_rel", "head_fy_body", "head_fz_body",
)
"""Head port (docs/fmus.md), seat reactions, then extras: head vertical and pelvis lateral
displacement (m), module rolls relative to the vehicle (rad), head specific force in vehicle
axes (m/s^2)."""

OUTPUT_UNITS: dict[str, str] = {
    "head_fx": "m/s2", "head_fy": "m/s2", "head_fz": "m/s2",
    "head_wx": "rad/s", "head_wy": "rad/s", "head_wz": "rad/s",
    "head_roll": "rad", "head_pitch": "rad", "head_roll_rel": "rad", "head_y_rel": "m",
    "seat_force_y": "N", "seat_force_z": "N", "seat_moment_x": "N.m",
    "head_z_rel": "m", "pelvis_y_rel": "m", "pelvis_roll_rel": "rad",
    "lower_torso_roll_rel": "rad", "upper_torso_roll_rel": "rad",
    "head_fy_body": "m/s2", "head_fz_body": "m/s2",
}

DOF_NAMES: tuple[str, ...] = tuple(f"{m}_{d}" for m in MODULES for d in ("y", "z", "theta"))
"""Generalised coordinates: deflections from static equilibrium, relative to the seat frame
(m, m, rad per module, bottom to top)."""

STATE_NAMES: tuple[str, ...] = DOF_NAMES + tuple(f"{n}_dot" for n in DOF_NAMES)
"""State: the 12 deflections, then their 12 rates."""

N_DOF = len(DOF_NAMES)
N_STATE = len(STATE_NAMES)
N_FORCING = 3


def iy(i: int) -> int:
    """Index of module i's lateral DOF."""
    return 3 * i


def iz(i: int) -> int:
    """Index of module i's vertical DOF."""
    return 3 * i + 1


def ith(i: int) -> int:
    """Index of module i's roll DOF."""
    return 3 * i + 2


HEAD = 3
PELVIS, LOWER, UPPER = 0, 1, 2


@dataclass(frozen=True, eq=False)
class Element:
    """One spring-damper: deflection d = b . q, force law k d + c d'."""

    name: str
    direction: str
    b: Array
    k: float
    c: float
    on_seat: bool
    """True if the element's other end is the seat (seat pan or backrest)."""


@dataclass(frozen=True, eq=False)
class Matrices:
    """Second-order model M q'' + C q' + (K + G) q = Bw w and its geometry."""

    M: Array
    K: Array
    """Elastic stiffness."""
    G: Array
    """Gravity geometric (P-delta) stiffness; K + G is what the dynamics use."""
    C: Array
    Bw: Array
    elements: tuple[Element, ...]
    centres: Array
    """Module centre heights above the seat point, m."""
    preloads: dict[str, float]
    """Static compressive force of each vertical element under 1 g, N."""


def _unit(i: int) -> Array:
    e = np.zeros(N_DOF)
    e[i] = 1.0
    return e


def assemble(p: PassengerParams) -> Matrices:
    """Mass, stiffness (elastic and geometric), damping and forcing matrices for ``p``.

    Does not validate ``p`` (``PassengerParams.validate`` calls this).
    """
    h = np.array(p.module_heights, dtype=float)
    bottoms = np.concatenate(([0.0], np.cumsum(h)[:-1]))
    centres = bottoms + 0.5 * h
    masses = np.array(p.module_masses, dtype=float)
    inertias = np.array(p.roll_inertias, dtype=float)
    e_back = p.backrest_height - centres[LOWER]

    elements: list[Element] = []

    def add(name: str, direction: str, b: Array, on_seat: bool) -> None:
        elements.append(Element(name, direction, b, p.stiffness(name, direction),
                                p.damping(name, direction), on_seat))

    b = np.zeros(N_DOF)
    b[iy(PELVIS)], b[ith(PELVIS)] = 1.0, 0.5 * h[PELVIS]
    add("seat", "y", b, True)
    add("seat", "z", _unit(iz(PELVIS)), True)
    add("seat", "roll", _unit(ith(PELVIS)), True)
    for lo, name in zip(range(3), ("lumbar", "thoracic", "neck")):
        up = lo + 1
        b = np.zeros(N_DOF)
        b[iy(up)], b[ith(up)] = 1.0, 0.5 * h[up]
        b[iy(lo)], b[ith(lo)] = -1.0, 0.5 * h[lo]
        add(name, "y", b, False)
        add(name, "z", _unit(iz(up)) - _unit(iz(lo)), False)
        add(name, "roll", _unit(ith(up)) - _unit(ith(lo)), False)
    b = np.zeros(N_DOF)
    b[iy(LOWER)], b[ith(LOWER)] = 1.0, -e_back
    add("back", "y", b, True)
    add("back", "z", _unit(iz(LOWER)), True)
    add("back", "roll", _unit(ith(LOWER)), True)

    K = np.zeros((N_DOF, N_DOF))
    C = np.zeros((N_DOF, N_DOF))
    for el in elements:
        K += el.k * np.outer(el.b, el.b)
        C += el.c * np.outer(el.b, el.b)
    M = np.diag(np.column_stack((masses, masses, inertias)).ravel())

    # Static 1-g solution of the vertical subsystem (decoupled from lateral/roll) gives the
    # preloads that K_g needs.
    zi = [iz(i) for i in range(4)]
    kzz = K[np.ix_(zi, zi)]
    try:
        np.linalg.cholesky(kzz)
    except np.linalg.LinAlgError:
        raise ValueError(
            "vertical stiffness matrix is singular: some module has no vertical spring path to "
            "the seat; give the k_*_z of the seat pan and every joint a positive value."
        ) from None
    z_static = np.zeros(N_DOF)
    z_static[zi] = np.linalg.solve(kzz, -masses * p.gravity)
    preloads = {el.name: -el.k * float(el.b @ z_static)
                for el in elements if el.direction == "z"}

    G = np.zeros((N_DOF, N_DOF))
    G[ith(PELVIS), ith(PELVIS)] -= preloads["seat"] * 0.5 * h[PELVIS]
    lateral = {el.name: el.b for el in elements if el.direction == "y"}
    for lo, name in zip(range(3), ("lumbar", "thoracic", "neck")):
        up = lo + 1
        n = preloads[name]
        G[ith(lo), ith(lo)] -= n * 0.5 * h[lo]
        G[ith(up), ith(up)] -= n * 0.5 * h[up]
        s = 0.5 * (_unit(ith(lo)) + _unit(ith(up)))
        c = lateral[name]
        G += n * (np.outer(c, s) + np.outer(s, c))
    G[ith(LOWER), ith(LOWER)] += preloads["back"] * e_back

    Bw = np.zeros((N_DOF, N_FORCING))
    for i in range(4):
        Bw[iy(i), 0] = -masses[i]
        Bw[iz(i), 1] = -masses[i]
        Bw[iy(i), 2] = masses[i] * centres[i]
        Bw[ith(i), 2] = -inertias[i]
    return Matrices(M=M, K=K, G=G, C=C, Bw=Bw, elements=tuple(elements), centres=centres,
                    preloads=preloads)


# Rows of the linear output map y_lin = Cl x + Dl w + l0 (before the head-frame rotation).
(L_FBY, L_FBZ, L_THH, L_THH_DOT, L_YH, L_SFY, L_SFZ, L_SMX, L_ZH, L_TH_B1, L_TH_B2, L_TH_B3,
 L_YB3) = range(13)
N_LIN = 13


@jit
def _forcing(g: float, u: Any) -> tuple[float, float, float]:
    """w = (f_y, f_z - g, roll_acc) of input ``u``; g (cos theta cos phi - 1) without
    cancellation at small angles."""
    return (u[U_AY] + lateral_gravity_k(u, g), u[U_AZ] + vertical_gravity_change_k(u, g),
            u[U_ROLL_ACC])


@jit
def _step(phi: Any, gam: Any, g: float, x: Any, u0: Any, u1: Any, w01: Any) -> Any:
    """Phi x + [G0 G1] (w(u0), w(u1)); ``w01`` is a scratch vector of 6."""
    w01[0], w01[1], w01[2] = _forcing(g, u0)
    w01[3], w01[4], w01[5] = _forcing(g, u1)
    return matvec_add(gam, w01, matvec(phi, x))


@jit
def _outputs(cd: Any, l0: Any, g: float, head_height: float, x: Any, u: Any, xw: Any,
             out: Any) -> None:
    """Outputs (order of OUTPUT_NAMES) into ``out``; ``xw`` is a scratch vector for (x, w)."""
    xw[0:N_STATE] = x
    xw[N_STATE], xw[N_STATE + 1], xw[N_STATE + 2] = _forcing(g, u)
    lin = matvec_add(cd, xw, l0)
    th = lin[L_THH]
    fby, fbz = lin[L_FBY], lin[L_FBZ]
    # Fore-aft: rigid transfer from the seat to the head's current position.
    y_head, z_head = lin[L_YH], head_height + lin[L_ZH]
    fbx = seat_specific_force_k(u, g)[0] + fore_aft_transfer_k(u, z_head, y_head)
    head = head_axes_k((fbx, fby, fbz), (u[U_ROLL_RATE], u[U_PITCH_RATE], u[U_YAW_RATE]), th,
                     lin[L_THH_DOT], 0.0, 0.0)
    for i in range(6):
        out[i] = head[i]
    out[6] = u[U_ROLL] + th
    out[7] = u[U_PITCH]
    out[8] = th
    out[9] = lin[L_YH]
    out[10] = lin[L_SFY]
    out[11] = lin[L_SFZ]
    out[12] = lin[L_SMX]
    out[13] = lin[L_ZH]
    out[14] = lin[L_YB3]
    out[15] = lin[L_TH_B3]
    out[16] = lin[L_TH_B2]
    out[17] = lin[L_TH_B1]
    out[18] = fby
    out[19] = fbz


@jit
def _advance(ops: Any, io: Any, h: float) -> float:
    """The FMU's step (PassengerModel.kernel): _step from x, then, if the new state is
    finite, it into x, its outputs into y and u1 into u0. Returns a number that is not
    finite if a new state or an input is not."""
    phi, gam, cd, l0, g, head_height, w01, xw = ops
    x, u0, u1, xn, y = io
    x1 = _step(phi, gam, g, x, u0, u1, w01)
    for i in range(N_STATE):
        xn[i] = x1[i]
    check = total(xn) + nonfinite(u1)
    if math.isfinite(check):
        _outputs(cd, l0, g, head_height, xn, u1, xw, y)
        x[:] = xn
        u0[:] = u1
    return check


class PassengerModel:
    """The passenger core for one validated parameter set (matrices built once).

    Provides the methods the FMU slave needs (``initial_state``, ``step``, ``outputs``) and
    the linear state-space matrices ``A``, ``B`` (x' = A x + B w) and ``Cl``, ``Dl``, ``l0``
    (linear outputs before the head-frame rotation) for analysis.
    """

    def __init__(self, p: PassengerParams) -> None:
        self.params = p.validate()
        mats = assemble(p)
        self.matrices = mats
        minv = np.diag(1.0 / np.diag(mats.M))
        n = N_DOF
        A = np.zeros((N_STATE, N_STATE))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -minv @ (mats.K + mats.G)
        A[n:, n:] = -minv @ mats.C
        B = np.zeros((N_STATE, N_FORCING))
        B[n:, :] = minv @ mats.Bw
        self.A, self.B = A, B
        self.gravity = float(p.gravity)
        self.head_height = float(mats.centres[HEAD])

        Cl = np.zeros((N_LIN, N_STATE))
        Dl = np.zeros((N_LIN, N_FORCING))
        l0 = np.zeros(N_LIN)
        Cl[L_FBY] = A[n + iy(HEAD)]
        Dl[L_FBY] = B[n + iy(HEAD)] + np.array([1.0, 0.0, -self.head_height])
        Cl[L_FBZ] = A[n + iz(HEAD)]
        Dl[L_FBZ] = B[n + iz(HEAD)] + np.array([0.0, 1.0, 0.0])
        l0[L_FBZ] = self.gravity
        Cl[L_THH, ith(HEAD)] = 1.0
        Cl[L_THH_DOT, n + ith(HEAD)] = 1.0
        Cl[L_YH, iy(HEAD)] = 1.0
        Cl[L_ZH, iz(HEAD)] = 1.0
        Cl[L_TH_B1, ith(UPPER)] = 1.0
        Cl[L_TH_B2, ith(LOWER)] = 1.0
        Cl[L_TH_B3, ith(PELVIS)] = 1.0
        Cl[L_YB3, iy(PELVIS)] = 1.0
        hb = p.backrest_height
        for el in mats.elements:
            if not el.on_seat:
                continue
            # Force on the seat is +(k d + c d') along the element (d = passenger - seat).
            row = np.concatenate((el.k * el.b, el.c * el.b))
            if el.direction == "y":
                Cl[L_SFY] += row
                if el.name == "back":
                    Cl[L_SMX] -= hb * row  # M_x = y F_z - z F_y at the backrest height
            elif el.direction == "z":
                Cl[L_SFZ] += row
            else:
                Cl[L_SMX] += row
        # Static preloads act at the displaced contact points: moment = -N * lateral offset.
        by = {el.name: el.b for el in mats.elements if el.direction == "y"}
        for name in ("seat", "back"):
            Cl[L_SMX, :n] -= mats.preloads[name] * by[name]
        l0[L_SFZ] = -(mats.preloads["seat"] + mats.preloads["back"])
        self.Cl, self.Dl, self.l0 = Cl, Dl, l0
        self._CD = matrix(np.hstack((Cl, Dl)))
        self._l0 = vector(l0)
        self._xw, self._w01 = buffer(N_STATE + N_FORCING), buffer(2 * N_FORCING)
        self._disc: dict[float, tuple[Array, Array]] = {}
        self._last_h = math.nan
        self._last_disc: tuple[Array, Array] | None = None

    # -- input map ----------------------------------------------------------------------
    def forcing(self, u: ArrayLike) -> Array:
        """w = (f_y, f_z - g, roll_acc) from an input vector (order of INPUT_NAMES)."""
        return np.array(_forcing(self.gravity, np.asarray(u, dtype=float)))

    # -- the contract -------------------------------------------------------------------
    def initial_state(self) -> Array:
        """The static equilibrium under 1 g: all deflections and rates zero."""
        return np.zeros(N_STATE)

    def derivatives(self, x: ArrayLike, u: ArrayLike) -> Array:
        """dx/dt = A x + B w(u)."""
        return self.A @ np.asarray(x, dtype=float) + self.B @ self.forcing(u)

    def linear_outputs(self, x: ArrayLike, u: ArrayLike) -> Array:
        """y_lin = Cl x + Dl w + l0 (rows L_*)."""
        w = self.forcing(u)
        return self._CD @ np.concatenate((np.asarray(x, dtype=float), w)) + self.l0

    def outputs(self, x: ArrayLike, u: ArrayLike) -> Array:
        """Output vector in the order of OUTPUT_NAMES."""
        out = buffer(len(OUTPUT_NAMES))
        _outputs(self._CD, self._l0, self.gravity, self.head_height, vector(x),
                 np.asarray(u, dtype=float), self._xw, out)
        return out if JIT else np.array(out)

    def discrete(self, h: float) -> tuple[Array, Array]:
        """(Phi, [G0 G1]) of the exact first-order-hold discretisation for step ``h``."""
        if h == self._last_h and self._last_disc is not None:
            return self._last_disc
        d = self._disc.get(h)
        if d is None:
            if not (h > 0.0 and math.isfinite(h)):
                raise ValueError(f"passenger step size h={h!r} s must be finite and > 0")
            d = tuple(matrix(m) for m in foh_discretize(self.A, self.B, h))
            if len(self._disc) >= 64:  # a master with adaptive steps must not grow this forever
                self._disc.clear()
            self._disc[h] = d
        self._last_h, self._last_disc = h, d
        return d

    def step(self, x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float) -> Array:
        """State after a step ``h`` with w interpolated linearly from w(u0) to w(u1)."""
        phi, gam = self.discrete(float(h))
        x1 = _step(phi, gam, self.gravity, vector(x), np.asarray(u0, dtype=float),
                   np.asarray(u1, dtype=float), self._w01)
        return x1 if JIT else np.array(x1)

    def kernel(self, h: float) -> tuple[Any, tuple[Any, ...]]:
        """The FMU's fused step for step size ``h`` (mscosim_slave.core_slave.FusedModel)."""
        phi, gam = self.discrete(h)
        return _advance, (phi, gam, self._CD, self._l0, self.gravity, self.head_height,
                          self._w01, self._xw)


def foh_discretize(a: Array, b: Array, h: float) -> tuple[Array, Array]:
    """Exact discretisation of x' = A x + B w, w linear from w0 to w1 over ``h``.

    Returns (Phi, [G0 G1]) with x(h) = Phi x(0) + G0 w0 + G1 w1. With the augmented states
    w and s = (w1 - w0)/h (w' = s, s' = 0), expm([[A, B, 0], [0, 0, I], [0, 0, 0]] h)
    = [[Phi, Ga, Gb], ...] and x(h) = Phi x0 + Ga w0 + Gb s.
    """
    n, m = b.shape
    z = np.zeros((n + 2 * m, n + 2 * m))
    z[:n, :n] = a
    z[:n, n:n + m] = b
    z[n:n + m, n + m:] = np.eye(m)
    e = expm(z * h)
    phi = e[:n, :n]
    ga = e[:n, n:n + m]
    gb = e[:n, n + m:] / h
    return phi, np.hstack((ga - gb, gb))


# -- module-level functions of the contract ---------------------------------------------------
def contract_functions(model_type: Callable[[Any], Any], size: int = 16) -> tuple[Callable, ...]:
    """(model_for, initial_state, derivatives, outputs, step) of a core whose model class is
    ``model_type`` (the module-level functions of docs/architecture.md). ``model_for(p)`` builds
    (and so validates) the model of ``p`` on first use and keeps those of up to ``size``
    parameter sets, with what they cache (the discretisation of a step size); the others call
    that model. The passenger packages all use it."""
    models: dict[Any, Any] = {}
    last: list[Any] = [None, None]

    def model_for(p: Any) -> Any:
        # Identity fast path: hashing a many-field dataclass would cost more than a step.
        if p is last[0]:
            return last[1]
        model = models.get(p)
        if model is None:
            if len(models) >= size:
                models.clear()
            model = models[p] = model_type(p)
        last[:] = [p, model]
        return model

    def initial_state(p: Any) -> Array:
        """The state the model starts from (its equilibrium)."""
        return model_for(p).initial_state()

    def derivatives(x: ArrayLike, u: ArrayLike, p: Any) -> Array:
        """dx/dt for state ``x`` and input ``u`` (order of INPUT_NAMES)."""
        return model_for(p).derivatives(x, u)

    def outputs(x: ArrayLike, u: ArrayLike, p: Any) -> Array:
        """Outputs in the order of OUTPUT_NAMES."""
        return model_for(p).outputs(x, u)

    def step(x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float, p: Any) -> Array:
        """Advance ``x`` by ``h`` with the input linear from ``u0`` to ``u1``."""
        return model_for(p).step(x, u0, u1, h)

    return model_for, initial_state, derivatives, outputs, step


model_for, initial_state, derivatives, outputs, step = contract_functions(PassengerModel)


def rest_input() -> Array:
    """Input of a seat at rest (level, no motion)."""
    return np.zeros(len(INPUT_NAMES))
