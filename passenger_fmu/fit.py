"""Fit the passenger's stiffness and damping to published seated-body behaviour.

Run ``python -m passenger_fmu.fit`` to fit and print, ``--write`` to store the result in
``passenger_fmu/parameters.toml`` (the single source of the default parameters).

Method. Anthropometry is fixed (de Leva 1996, :func:`anthropometry`). Stiffnesses start from
an engineering distribution (:data:`BASE_STIFFNESS`, reasons there) and are multiplied by seven
group scale factors (:data:`SCALE_GROUPS`: vertical, spine shear, seat-pan shear, backrest
shear, pelvis and backrest torsion, trunk torsion, neck torsion). Each element's damping is
c = 2 zeta_e sqrt(k m_e) with its own ratio zeta_e (m_e in :func:`damping_masses`). The
logarithms of the 7 scales and 15 ratios are fitted with ``scipy.optimize.least_squares``
(bounded, fixed start, tolerances 1e-12: deterministic, about 20 s) to these published
behaviours:

1. vertical apparent-mass peak at 5.0 Hz (textbook 4-6 Hz for seated people);
2. lateral apparent-mass principal peak at 0.7 Hz (Fairley & Griffin 1990), and the second
   lateral-roll mode at 2.0 Hz (low weight: "welcome");
3. head roll relative to gravity of 15 deg amplitude for the Zamzuri et al. (2018) input,
   3 m/s^2 lateral acceleration at 0.21 Hz with the car's roll (5 deg/g, in phase);
4. every mode damped: each of the 12 modes' damping ratio (complex eigenvalues) pulled to
   0.3, the middle of the 0.1-0.5 range (the value is this project's choice);

under one physiological limit (:data:`LIMITS`, a one-sided penalty): in a steady 3 m/s^2
turn the pelvis moves at most 2 cm sideways on the seat (seat-pan friction holds it; only
tissue shear and rocking move it), so the body's lateral compliance must come from the trunk
and the neck. Without it the fit slides the pelvis 9 cm on a 1.5 kN/m seat-pan spring.

Two weak priors make the under-determined problem unique: stiffness scales toward 1 (the
base distribution) and element damping ratios toward 0.3.

Fitted values are rounded to 5 significant digits before the achieved values are computed,
so the stored provenance describes exactly the stored numbers.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from .frequency_response import (
    FAMILY_DOFS,
    Mode,
    modes,
    principal_peak,
    steady_turn,
    undamped_modes,
    zamzuri_head_roll_deg,
)
from .params import DIRECTIONS, ELEMENTS, PARAMETER_FILE, PassengerParams

REFERENCE_BODY_MASS = 75.0
GRAVITY = 9.81


def anthropometry() -> tuple[dict[str, float], dict[str, str]]:
    """Masses, heights, inertias and geometry (values, sources) for a 75 kg adult male.

    de Leva, P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
    J. Biomech. 29:1223-1230, Table 4 (males): mass % of body mass, segment length (mm),
    centre of mass (% from the cranial end) and radii of gyration (% of length). The head and
    upper trunk use the table's alternate definitions with cervicale (C7) as the boundary, so
    that the four modules stack without gaps. Roll uses the "sagittal" radius: for the trunk
    it exceeds the transverse one, as the inertia about the antero-posterior axis (frontal
    plane, the wide dimension) must.
    """
    # de Leva 1996, Table 4, males.
    head = {"mass": 6.94, "len": 0.2429, "r_sag": 30.3}          # vertex - cervicale
    upt = {"mass": 15.96, "len": 0.2421, "r_sag": 50.5}          # cervicale - xiphion
    mpt = {"mass": 16.33, "len": 0.2155, "r_sag": 48.2, "cm": 45.02}  # xiphion - omphalion
    lpt = {"mass": 11.17, "len": 0.1457, "r_sag": 61.5, "cm": 61.15}  # omphalion - hip centre
    thigh = {"mass": 14.16, "len": 0.4222, "r_lon": 14.9}        # each thigh
    upper_arm = {"mass": 2.71, "len": 0.2817, "r_sag": 28.5}
    forearm = {"mass": 1.62, "len": 0.2689, "r_sag": 27.6}
    hand = {"mass": 0.61}
    arm_pct = upper_arm["mass"] + forearm["mass"] + hand["mass"]  # one arm, 4.94 %

    # Assumptions of this model (not from de Leva):
    hip_above_seat = 0.080   # hip joint centres above the compressed seat surface, m
    thigh_share = 0.5        # the seat pan carries half of each thigh, the feet the rest
    hip_half_width = 0.085   # lateral offset of each hip joint centre from the midline, m
    arm_lateral = 0.18       # lateral offset of each arm's centre of mass, m
    arm_below_b1 = 0.12      # arm centre of mass below B1's centre (hands on the lap), m
    backrest_height = 0.30   # backrest contact above the seat pan (car-seat lumbar support), m

    m = REFERENCE_BODY_MASS
    v: dict[str, float] = {}
    s: dict[str, str] = {}
    v["mass_frac_head"] = round(head["mass"] / 100, 6)
    s["mass_frac_head"] = "de Leva 1996 Table 4 (male): head and neck 6.94 %"
    v["mass_frac_upper_trunk"] = round(upt["mass"] / 100, 6)
    s["mass_frac_upper_trunk"] = "de Leva 1996: upper trunk 15.96 % (module B1)"
    v["mass_frac_arms"] = round(2 * arm_pct / 100, 6)
    s["mass_frac_arms"] = ("de Leva 1996: 2 x (upper arm 2.71 + forearm 1.62 + hand 0.61) % = "
                           "9.88 %; the arms ride on the upper torso B1")
    v["mass_frac_middle_trunk"] = round(mpt["mass"] / 100, 6)
    s["mass_frac_middle_trunk"] = "de Leva 1996: middle trunk 16.33 % (module B2)"
    v["mass_frac_lower_trunk"] = round(lpt["mass"] / 100, 6)
    s["mass_frac_lower_trunk"] = "de Leva 1996: lower trunk 11.17 % (module B3)"
    v["mass_frac_thighs_on_seat"] = round(2 * thigh_share * thigh["mass"] / 100, 6)
    s["mass_frac_thighs_on_seat"] = (
        "half of both thighs (de Leva 1996: 14.16 % each) rests on the seat pan, the rest on "
        "the feet; assigned to B3. Supported mass 74.4 % of body mass, in line with the "
        "~75 % seat-pan share usually measured for seated people with feet on the floor")

    v["height_head"] = head["len"]
    s["height_head"] = ("de Leva 1996: head + neck, alternate definition vertex - cervicale, "
                        "242.9 mm")
    v["height_upper_torso"] = upt["len"]
    s["height_upper_torso"] = ("de Leva 1996: upper trunk, alternate definition cervicale - "
                               "xiphion, 242.1 mm")
    v["height_lower_torso"] = mpt["len"]
    s["height_lower_torso"] = "de Leva 1996: middle trunk xiphion - omphalion 215.5 mm"
    v["height_pelvis"] = round(lpt["len"] + hip_above_seat, 6)
    s["height_pelvis"] = (
        "de Leva 1996 lower trunk omphalion - hip centre 145.7 mm + 80 mm hip centre above the "
        "compressed seat surface (assumed); sitting height 0.926 m")

    def radius(mass: float, inertia: float) -> float:
        return _round(math.sqrt(inertia / mass), 5)

    v["gyration_head"] = _round(head["r_sag"] / 100 * head["len"], 5)
    s["gyration_head"] = "de Leva 1996: head (vertex - cervicale) r_sag 30.3 % of 242.9 mm"

    m_mpt = m * v["mass_frac_middle_trunk"]
    i_mpt = m_mpt * (mpt["r_sag"] / 100 * mpt["len"]) ** 2
    # de Leva's CM sits off the module's mid-height; the parallel-axis term keeps the
    # inertia about the point the lumped model uses.
    off = (0.5 - mpt["cm"] / 100) * mpt["len"]
    v["gyration_lower_torso"] = radius(m_mpt, i_mpt + m_mpt * off**2)
    s["gyration_lower_torso"] = ("de Leva 1996: middle trunk r_sag 48.2 % of 215.5 mm, "
                                 "moved to the module centre (CM at 45.02 %)")

    m_upt = m * v["mass_frac_upper_trunk"]
    m_arm = m * arm_pct / 100
    i_upt = m_upt * (upt["r_sag"] / 100 * upt["len"]) ** 2
    i_arm_own = 2 * m * (upper_arm["mass"] / 100 * (upper_arm["r_sag"] / 100
                                                     * upper_arm["len"]) ** 2
                         + forearm["mass"] / 100 * (forearm["r_sag"] / 100
                                                    * forearm["len"]) ** 2)
    i_arm = 2 * m_arm * (arm_lateral**2 + arm_below_b1**2) + i_arm_own
    v["gyration_upper_torso"] = radius(m_upt + 2 * m_arm, i_upt + i_arm)
    s["gyration_upper_torso"] = (
        "de Leva 1996: upper trunk r_sag 50.5 % of 242.1 mm, plus both arms as point masses "
        "0.18 m lateral, 0.12 m below B1's centre (hands on the lap, assumed) and their own "
        "upper-arm/forearm inertias")

    m_lpt = m * v["mass_frac_lower_trunk"]
    m_th = m * v["mass_frac_thighs_on_seat"]
    h3 = v["height_pelvis"]
    lpt_cm = hip_above_seat + (1 - lpt["cm"] / 100) * lpt["len"]  # height above the seat
    i_lpt = m_lpt * ((lpt["r_sag"] / 100 * lpt["len"]) ** 2 + (lpt_cm - h3 / 2) ** 2)
    # Seated, the thighs point forward: their longitudinal axis is the roll axis.
    i_th = m_th * ((thigh["r_lon"] / 100 * thigh["len"]) ** 2 + hip_half_width**2
                   + (hip_above_seat - h3 / 2) ** 2)
    v["gyration_pelvis"] = radius(m_lpt + m_th, i_lpt + i_th)
    s["gyration_pelvis"] = (
        "de Leva 1996: lower trunk r_sag 61.5 % of 145.7 mm (CM at 61.15 %), plus the seated "
        "thigh share: r_lon 14.9 % of 422.2 mm about its (forward) axis, at 85 mm either side "
        "of the midline (hip centres, assumed) and 80 mm above the seat")

    v["backrest_height"] = backrest_height
    s["backrest_height"] = ("assumed car-seat lumbar contact 0.30 m above the seat pan, within "
                            "B2 (0.226-0.441 m)")
    v["body_mass"] = m
    s["body_mass"] = "75 kg adult (reference/passenger-12dof.md)"
    v["reference_body_mass"] = m
    s["reference_body_mass"] = ("body mass of the fitted set; k and c scale with "
                                "body_mass / reference_body_mass (keeps frequencies)")
    v["gravity"] = GRAVITY
    s["gravity"] = "9.81 m/s^2, as the SVC model and interfaces.md (upright reading 9.81)"
    return v, s


#: Starting stiffness distribution (N/m, N*m/rad) before the fitted scale factors, and why.
BASE_STIFFNESS: dict[str, float] = {
    # Buttock tissue on a car cushion carries the whole supported mass: ~60 kN/m puts the
    # body-on-tissue mode near 5 Hz; the stiffer spine and neck sit in series above it.
    "k_seat_z": 60e3, "k_lumbar_z": 150e3, "k_thoracic_z": 150e3, "k_neck_z": 150e3,
    # Backrest friction/shear in the vertical direction is soft compared with the cushion.
    "k_back_z": 10e3,
    # Spinal shear is stiff; the neck's about half the trunk's.
    "k_lumbar_y": 60e3, "k_thoracic_y": 60e3, "k_neck_y": 30e3,
    # The pelvis does not slide on the cushion in a 3 m/s^2 turn (fabric friction 0.34-0.57,
    # Lamsal & Bush 2024, carries 0.34-0.57 g): it moves only by the shear of the buttock
    # tissue (5.6-32 mm thick under the ischium when seated, Sonenblum et al. 2020) and of the
    # cushion's cover. ~180 N of lateral load over ~1.2 cm of shear is ~15 kN/m.
    "k_seat_y": 15e3,
    # The backrest's lateral friction on the back is weaker: it carries less normal load.
    "k_back_y": 2e3,
    # Pelvis rocking on the cushion: its 60 kN/m compression spread over a contact with a
    # ~0.1 m lateral radius of gyration (tuberosities and thighs) gives 60e3 * 0.1^2 N*m/rad.
    "k_seat_roll": 600.0, "k_lumbar_roll": 400.0, "k_thoracic_roll": 400.0,
    "k_neck_roll": 60.0,
    # A car seat's side bolsters resist trunk roll a little.
    "k_back_roll": 50.0,
}

#: Stiffness groups, each multiplied by one fitted scale factor.
SCALE_GROUPS: dict[str, tuple[str, ...]] = {
    "scale_vertical": tuple(f"k_{e}_z" for e in ELEMENTS),
    "scale_spine_lateral": ("k_lumbar_y", "k_thoracic_y", "k_neck_y"),
    "scale_seat_shear": ("k_seat_y",),
    "scale_back_lateral": ("k_back_y",),
    "scale_pelvis_roll": ("k_seat_roll", "k_back_roll"),
    "scale_trunk_roll": ("k_lumbar_roll", "k_thoracic_roll"),
    "scale_neck_roll": ("k_neck_roll",),
}
SCALE_NAMES: tuple[str, ...] = tuple(SCALE_GROUPS)
ZETA_NAMES: tuple[str, ...] = tuple(f"zeta_{e}_{d}" for e in ELEMENTS for d in DIRECTIONS)
#: Fit variables (their logs are fitted): stiffness scale factors, then one damping ratio
#: per element, c = 2 zeta sqrt(k m_e) (m_e from :func:`damping_masses`).
VARIABLE_NAMES: tuple[str, ...] = SCALE_NAMES + ZETA_NAMES
#: Damping ratio every mode is pulled toward (middle of the 0.1-0.5 band), its residual
#: scale, and the scale of the prior that pulls the element ratios toward it (weak: it only
#: makes the under-determined damping fit unique).
ZETA_TARGET = 0.3
ZETA_SCALE = 0.1
PRIOR_SCALE = 3.0
#: Scale (in log units) of the prior that pulls the stiffness scale factors toward 1: four
#: targets cannot pin five stiffness groups, and without it the optimum drifts along a valley
#: (e.g. neck torsion against spine shear) to start-dependent, implausible corners.
STIFFNESS_PRIOR_SCALE = 1.0
START = np.concatenate((np.zeros(len(SCALE_NAMES)),
                        np.full(len(ZETA_NAMES), math.log(ZETA_TARGET))))
#: Bounds of the variables: stiffness scales within a factor 10 of the base distribution
#: (outside it the base reasoning would be void), element damping ratios 0.02-2.
BOUNDS = (np.log(np.r_[np.full(len(SCALE_NAMES), 0.1), np.full(len(ZETA_NAMES), 0.02)]),
          np.log(np.r_[np.full(len(SCALE_NAMES), 10.0), np.full(len(ZETA_NAMES), 2.0)]))
#: Relative step of the finite-difference Jacobian. The residuals are smooth to ~1e-14
#: (peaks are roots of the exact slope, modes are eigenvalues), so 1e-6 costs ~1e-8 of
#: rounding in the Jacobian and ~1e-6 of truncation: far below what moves the optimum.
DIFF_STEP = 1e-6
#: Modes of the model: one per DOF of the two subsystems.
N_MODES = sum(len(dofs) for dofs in FAMILY_DOFS.values())
#: Evaluations allowed; the fit stops on xtol after about 60 (tolerances 1e-12).
MAX_NFEV = 1000
#: Frequency grid of the fit's peak search (each peak refined as a root of the exact slope).
FIT_FREQS = np.geomspace(0.2, 12.0, 240)


@dataclass(frozen=True)
class Target:
    """One fit target: value, residual scale and where it comes from."""

    name: str
    value: float
    scale: float
    source: str


TARGETS: tuple[Target, ...] = (
    Target("vertical_apparent_mass_peak_hz", 5.0, 0.05 * 5.0,
           "passenger-12dof.md target 1: seated vertical apparent-mass resonance near 5 Hz "
           "(4-6 Hz)"),
    Target("lateral_apparent_mass_peak_hz", 0.7, 0.05 * 0.7,
           "target 2: lateral apparent-mass principal resonance ~0.7 Hz (Fairley & Griffin "
           "1990; Mansfield & Lundstrom 1999)"),
    Target("second_lateral_mode_hz", 2.0, 0.25 * 2.0,
           "target 2: second lateral mode near 2 Hz (undamped natural frequency; low "
           "weight)"),
    Target("zamzuri_head_roll_deg", 15.0, 0.05 * 15.0,
           "target 3: Zamzuri et al. 2018, 3 m/s^2 at 0.21 Hz, car roll 5 deg/g: head roll "
           "within about +-15 deg"),
)


@dataclass(frozen=True)
class Limit:
    """A one-sided fit constraint: the quantity ``name`` must not exceed ``limit``; beyond it
    the residual grows by 1 per ``scale``."""

    name: str
    limit: float
    scale: float
    source: str

    def excess(self, value: float) -> float:
        """The residual: ~0 below the limit, (value - limit) / scale above it.

        A softplus of width ``scale`` instead of max(0, .): the optimum sits on the limit,
        where a kink would make the Jacobian jump from one evaluation to the next and the
        trust region stall at a machine-dependent point.
        """
        z = (value - self.limit) / self.scale
        return float(np.logaddexp(0.0, z))


#: Steady-turn lateral acceleration (m/s^2) at which the pelvis sliding is limited.
SLIDING_ACC = 3.0

LIMITS: tuple[Limit, ...] = (
    Limit("pelvis_sliding_3ms2_m", 0.02, 0.0002,
          "physiological bound: in a steady 3 m/s^2 turn (car roll 5 deg/g) the pelvis moves "
          "at most 2 cm sideways on the seat. Seat-pan friction of clothing on car-seat "
          "covers, 0.34-0.57 (Lamsal & Bush 2024, in vivo), holds 0.34-0.57 g, more than the "
          "0.33 g of lateral specific force, so the pelvis does not slide; it moves by the "
          "shear of the buttock and thigh tissue, 5.6-32 mm thick under the ischium when "
          "seated (Sonenblum et al. 2020), and of the cushion cover"),
)


def damping_masses(p: PassengerParams) -> dict[str, float]:
    """Mass (kg) or roll inertia (kg m^2) that sets each element's damping, c = 2 zeta sqrt(k m).

    The geometric mean of what the element carries (everything above it, inertia about the
    element) and of the module it touches: whole-body modes load an element with the first,
    local modes with the second, and the mean keeps both families' damping ratios near the
    element's zeta at the start of the fit.
    """
    masses = np.array(p.module_masses)
    inertia = np.array(p.roll_inertias)
    h = np.array(p.module_heights)
    bottoms = np.concatenate(([0.0], np.cumsum(h)[:-1]))
    centres = bottoms + h / 2
    out: dict[str, float] = {}
    for i, name in enumerate(("seat", "lumbar", "thoracic", "neck")):
        above = slice(i, 4)
        m_carried = float(masses[above].sum())
        i_carried = float(np.sum(inertia[above] + masses[above]
                                 * (centres[above] - bottoms[i]) ** 2))
        out[f"{name}_y"] = out[f"{name}_z"] = math.sqrt(m_carried * masses[i])
        out[f"{name}_roll"] = math.sqrt(i_carried * inertia[i])
    above = slice(1, 4)
    m_carried = float(masses[above].sum())
    i_carried = float(np.sum(inertia[above] + masses[above]
                             * (centres[above] - p.backrest_height) ** 2))
    out["back_y"] = out["back_z"] = math.sqrt(m_carried * masses[1])
    out["back_roll"] = math.sqrt(i_carried * inertia[1])
    return out


def build(theta: np.ndarray, round_digits: int | None = None) -> PassengerParams:
    """Parameter set for the fit variables ``theta`` (logs, order of VARIABLE_NAMES)."""
    values, _ = anthropometry()
    ex = np.exp(np.asarray(theta, dtype=float))
    scale = dict(zip(SCALE_NAMES, ex[:len(SCALE_NAMES)]))
    zeta = dict(zip(ZETA_NAMES, ex[len(SCALE_NAMES):]))
    factor = {k: scale[g] for g, names in SCALE_GROUPS.items() for k in names}
    geometry = PassengerParams(**{**values, **{f"k_{e}_{d}": 1.0 for e in ELEMENTS
                                               for d in DIRECTIONS},
                                  **{f"c_{e}_{d}": 0.0 for e in ELEMENTS for d in DIRECTIONS}})
    m_damp = damping_masses(geometry)
    for e in ELEMENTS:
        for d in DIRECTIONS:
            k = BASE_STIFFNESS[f"k_{e}_{d}"] * factor[f"k_{e}_{d}"]
            c = 2.0 * zeta[f"zeta_{e}_{d}"] * math.sqrt(k * m_damp[f"{e}_{d}"])
            values[f"k_{e}_{d}"] = _round(k, round_digits)
            values[f"c_{e}_{d}"] = _round(c, round_digits)
    return PassengerParams(**values)


def _round(x: float, digits: int | None) -> float:
    if digits is None or x == 0.0:
        return float(x)
    return float(f"{x:.{digits - 1}e}")


def achieved(p: PassengerParams, freqs: np.ndarray = FIT_FREQS) -> dict[str, float]:
    """The fit quantities of ``p`` (names of TARGETS) and its modes' damping ratios.

    Damping ratios are those of the complex eigenvalues (:func:`modes`; an overdamped pair
    would show as zeta >= 1); the second lateral frequency is undamped.
    """
    em = modes(p)
    um = undamped_modes(p)
    zetas = [m.damping for m in em]
    turn = steady_turn(p, SLIDING_ACC)
    return {
        "vertical_apparent_mass_peak_hz": principal_peak(p, "vertical", freqs=freqs).freq,
        "lateral_apparent_mass_peak_hz": principal_peak(p, "lateral", freqs=freqs).freq,
        "second_lateral_mode_hz": [m for m in um if m.family == "lateral-roll"][1].freq,
        "zamzuri_head_roll_deg": zamzuri_head_roll_deg(p),
        # Outward (-y) displacement in the left turn, as a positive distance.
        "pelvis_sliding_3ms2_m": -turn.pelvis_y_rel,
        "seat_shear_3ms2_m": -turn.seat_shear,
        "head_y_rel_3ms2_m": -turn.head_y_rel,
        "steady_head_roll_3ms2_deg": turn.head_roll_deg,
        "vertical_mode_zeta": [m for m in em if m.family == "vertical"][0].damping,
        "lateral_mode_zeta": [m for m in em if m.family == "lateral-roll"][0].damping,
        "min_mode_zeta": min(zetas),
        "max_mode_zeta": max(zetas),
        "n_modes": float(len(em)),
    }


def residuals(theta: np.ndarray) -> np.ndarray:
    """Weighted target residuals, the limits' excess, every mode's damping ratio
    (:func:`mode_damping_residuals`), and the two priors."""
    n_res = len(TARGETS) + len(LIMITS) + N_MODES + len(VARIABLE_NAMES)
    try:
        p = build(theta)
        a = achieved(p)
        em = modes(p)
    except (ValueError, IndexError):
        return np.full(n_res, 1e3)
    r = [(a[t.name] - t.value) / t.scale for t in TARGETS]
    r += [c.excess(a[c.name]) for c in LIMITS]
    r += mode_damping_residuals(em)
    theta = np.asarray(theta, dtype=float)
    r += list(theta[:len(SCALE_NAMES)] / STIFFNESS_PRIOR_SCALE)
    r += list((theta[len(SCALE_NAMES):] - math.log(ZETA_TARGET)) / PRIOR_SCALE)
    return np.array(r[:n_res])


def mode_damping_residuals(em: list[Mode]) -> list[float]:
    """((zeta - ZETA_TARGET) / ZETA_SCALE) of every mode, by family and frequency
    (:func:`~passenger_fmu.frequency_response.modes`); a mode missing from a family (an
    unpaired real eigenvalue) counts 10."""
    out = []
    for family, dofs in FAMILY_DOFS.items():
        zetas = [m.damping for m in em if m.family == family]
        out += [(z - ZETA_TARGET) / ZETA_SCALE for z in zetas]
        out += [10.0] * (len(dofs) - len(zetas))
    return out


@dataclass
class FitResult:
    """Fitted parameters, the optimiser's variables, and the achieved target values."""

    params: PassengerParams
    theta: np.ndarray
    achieved: dict[str, float]
    cost: float
    nfev: int
    sources: dict[str, str] = field(default_factory=dict)


def fit(start: np.ndarray | None = None) -> FitResult:
    """Run the deterministic least-squares fit and round the result (5 significant digits)."""
    x0 = START if start is None else np.asarray(start, dtype=float)
    res = least_squares(residuals, x0, method="trf", bounds=BOUNDS, diff_step=DIFF_STEP,
                        x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=MAX_NFEV)
    if res.status < 1:
        raise RuntimeError(f"the passenger fit did not converge in {res.nfev} evaluations "
                           f"({res.message}); raise MAX_NFEV in passenger_fmu/fit.py")
    p = build(res.x, round_digits=5).validate()
    _, sources = anthropometry()
    return FitResult(p, res.x, achieved(p), float(res.cost), int(res.nfev), sources)


def provenance(result: FitResult) -> dict[str, Any]:
    """The ``[sources]`` and ``[fit]`` tables of the parameter file (no timestamps)."""
    sources = dict(result.sources)
    group_of = {k: g for g, names in SCALE_GROUPS.items() for k in names}
    for e in ELEMENTS:
        for d in DIRECTIONS:
            k = f"k_{e}_{d}"
            sources[k] = (f"fitted: base {BASE_STIFFNESS[k]:g} x {group_of[k]} "
                          "(passenger_fmu/fit.py)")
            sources[f"c_{e}_{d}"] = (f"fitted: 2 x zeta_{e}_{d} x sqrt(k x m_e), m_e = "
                                     "geometric mean of carried and local "
                                     f"{'inertia' if d == 'roll' else 'mass'} "
                                     "(passenger_fmu/fit.py)")
    em = modes(result.params)
    um = undamped_modes(result.params)
    return {
        "sources": sources,
        "fit": {
            "script": "python -m passenger_fmu.fit --write",
            "method": (f"scipy.optimize.least_squares (trf) on the logs of {len(SCALE_NAMES)} "
                       "stiffness scale factors and 15 element damping ratios, fixed start, "
                       "values rounded to 5 significant digits"),
            "limits": {c.name: c.limit for c in LIMITS},
            "limit_sources": {c.name: c.source for c in LIMITS},
            "mode_zeta_target": ZETA_TARGET,
            "variables": dict(zip(VARIABLE_NAMES, np.exp(result.theta).tolist())),
            "targets": {t.name: t.value for t in TARGETS},
            "target_sources": {t.name: t.source for t in TARGETS},
            "achieved": result.achieved,
            "modes": {
                "freq_hz": [m.freq for m in em],
                "zeta": [m.damping for m in em],
                "family": [m.family for m in em],
                "dominant_dof": [m.dominant for m in em],
                "undamped_freq_hz": [m.freq for m in um],
            },
        },
    }


HEADER = """Passenger 12-DOF model parameters (SI units) - the single source of the defaults.
Written by `python -m passenger_fmu.fit --write`; edit passenger_fmu/fit.py, not this file.
Module order bottom to top: pelvis B3, lower torso B2, upper torso B1, head H; elements: seat
(seat pan-B3), lumbar (B3-B2), thoracic (B2-B1), neck (B1-H), back (seat back-B2).
Stiffness and damping are for reference_body_mass and scale with body_mass/reference_body_mass."""


def write(result: FitResult, path: Path = PARAMETER_FILE) -> Path:
    """Store the fitted parameters with their provenance."""
    result.params.to_toml(path, extra=provenance(result), header=HEADER)
    return path


def report(result: FitResult) -> str:
    """Human-readable summary of a fit."""
    lines = [f"cost {result.cost:.4g} after {result.nfev} evaluations"]
    for name, value in zip(VARIABLE_NAMES, np.exp(result.theta)):
        lines.append(f"  {name:22s} {value:.5g}")
    for t in TARGETS:
        lines.append(f"  {t.name:32s} target {t.value:7.3f}  achieved "
                     f"{result.achieved[t.name]:7.3f}")
    for c in LIMITS:
        lines.append(f"  {c.name:32s} limit  {c.limit:7.3f}  achieved "
                     f"{result.achieved[c.name]:7.3f}")
    for name in ("seat_shear_3ms2_m", "head_y_rel_3ms2_m", "steady_head_roll_3ms2_deg"):
        lines.append(f"  {name:32s}                  {result.achieved[name]:7.3f}")
    lines.append(f"  mode zeta range {result.achieved['min_mode_zeta']:.3f}-"
                 f"{result.achieved['max_mode_zeta']:.3f}")
    for m in modes(result.params):
        lines.append(f"  mode {m.freq:7.3f} Hz zeta {m.damping:.3f} {m.family:12s} {m.dominant}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command line: fit, print, and with ``--write`` store parameters.toml."""
    parser = argparse.ArgumentParser(prog="python -m passenger_fmu.fit", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--write", action="store_true", help="write passenger_fmu/parameters.toml")
    parser.add_argument("--output", type=Path, default=PARAMETER_FILE, help=argparse.SUPPRESS)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    result = fit()
    print(report(result))
    if args.write:
        print(f"wrote {write(result, args.output)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
