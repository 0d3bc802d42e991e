"""Frequency responses and modes of the passenger model, from its state-space matrices.

The linear part x' = A x + B w (see :mod:`passenger_fmu.core`) is evaluated at s = j 2 pi f,
vectorised over frequencies, for four seat excitations (``SCENARIOS``), each per unit input:

* ``"vertical"``: seat vertical acceleration a_z (w = (0, 1, 0));
* ``"lateral"``: seat lateral acceleration a_y, body level (w = (1, 0, 0));
* ``"roll"``: seat roll angle phi about the seat point, linearised: f_y = g phi, roll_acc =
  -omega^2 phi (w = (g, 0, -omega^2));
* ``"cornering"``: lateral acceleration a_y with the body roll of a car, phi = kappa a_y in
  phase (kappa = roll gradient in rad per m/s^2): w = (1 + g kappa, 0, -omega^2 kappa).

Apparent mass is the force the passenger exerts on the seat (seat pan plus backrest), with
the sign flipped so that it is +supported mass at 0 Hz: AM = -F / a, kg. Transmissibility is
head acceleration (vehicle axes, inertial) over seat acceleration, and for roll input the head
roll relative to gravity over the seat roll.

Run ``python -m passenger_fmu.frequency_response [out.png]`` to write the figure
(default docs/passenger_frequency_response.png).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from .core import (
    L_FBY,
    L_FBZ,
    L_SFY,
    L_SFZ,
    L_THH,
    N_DOF,
    PassengerModel,
    ith,
    iy,
    iz,
    model_for,
)
from .params import PassengerParams

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

SCENARIOS: tuple[str, ...] = ("vertical", "lateral", "roll", "cornering")

#: Car body roll gradient of the Zamzuri-style input: 5 deg of roll per g of lateral accel.
ROLL_GRADIENT_DEG_PER_G = 5.0
#: Zamzuri et al. (2018): lateral acceleration amplitude (m/s^2) and frequency (Hz).
ZAMZURI_ACC = 3.0
ZAMZURI_FREQ = 0.21

DEFAULT_FREQS = np.geomspace(0.1, 20.0, 800)
DEFAULT_FIGURE = Path(__file__).resolve().parents[1] / "docs" / "passenger_frequency_response.png"


def roll_per_lateral_acc(p: PassengerParams,
                         gradient_deg_per_g: float = ROLL_GRADIENT_DEG_PER_G) -> float:
    """kappa, body roll (rad) per m/s^2 of lateral acceleration for a roll gradient."""
    return math.radians(gradient_deg_per_g) / p.gravity


def forcing_per_unit(scenario: str, freqs: ArrayLike, p: PassengerParams,
                     kappa: float | None = None) -> CArray:
    """w(f) per unit scenario input, shape (n_freq, 3)."""
    f = np.atleast_1d(np.asarray(freqs, dtype=float))
    om2 = (2.0 * math.pi * f) ** 2
    w = np.zeros((f.size, 3), dtype=complex)
    g = p.gravity
    if scenario == "vertical":
        w[:, 1] = 1.0
    elif scenario == "lateral":
        w[:, 0] = 1.0
    elif scenario == "roll":
        w[:, 0] = g
        w[:, 2] = -om2
    elif scenario == "cornering":
        k = roll_per_lateral_acc(p) if kappa is None else kappa
        w[:, 0] = 1.0 + g * k
        w[:, 2] = -om2 * k
    else:
        raise ValueError(f"unknown scenario {scenario!r}; use one of {SCENARIOS}")
    return w


def state_response(model: PassengerModel, freqs: ArrayLike, w: CArray) -> CArray:
    """X(f) = (j 2 pi f I - A)^-1 B w(f), shape (n_freq, 24)."""
    f = np.atleast_1d(np.asarray(freqs, dtype=float))
    s = 2j * math.pi * f
    n = model.A.shape[0]
    lhs = s[:, None, None] * np.eye(n)[None] - model.A[None]
    rhs = (w @ model.B.T)[:, :, None]
    return np.linalg.solve(lhs, rhs)[:, :, 0]


def _lin(model: PassengerModel, row: int, x: CArray, w: CArray) -> CArray:
    return x @ model.Cl[row] + w @ model.Dl[row]


#: (sign, output row, offset) of each response: H = sign (Cl X + Dl w) + offset.
#: Apparent mass is minus the seat force per unit acceleration; head transmissibility is
#: f_bz - g = a_z + z_H'' (vertical), f_by = a_y + y_H'' (lateral), both for a level seat, and
#: (phi + theta_H) / phi for roll.
_OUTPUTS: dict[str, dict[str, tuple[float, int, float]]] = {
    "apparent_mass": {"vertical": (-1.0, L_SFZ, 0.0), "lateral": (-1.0, L_SFY, 0.0)},
    "transmissibility": {"vertical": (1.0, L_FBZ, 0.0), "lateral": (1.0, L_FBY, 0.0),
                         "roll": (1.0, L_THH, 1.0)},
}


def _response(p: PassengerParams, kind: str, freqs: ArrayLike, direction: str) -> CArray:
    if direction not in _OUTPUTS[kind]:
        raise ValueError(f"unknown direction {direction!r}; use "
                         f"{' or '.join(_OUTPUTS[kind])}")
    sign, row, offset = _OUTPUTS[kind][direction]
    model = model_for(p)
    w = forcing_per_unit(direction, freqs, p)
    return sign * _lin(model, row, state_response(model, freqs, w), w) + offset


def apparent_mass(p: PassengerParams, freqs: ArrayLike, direction: str) -> CArray:
    """Complex apparent mass (kg) for ``direction`` "vertical" or "lateral"."""
    return _response(p, "apparent_mass", freqs, direction)


def head_transmissibility(p: PassengerParams, freqs: ArrayLike, direction: str) -> CArray:
    """Complex head/seat transmissibility for "vertical", "lateral" or "roll" seat input."""
    return _response(p, "transmissibility", freqs, direction)


def head_roll_per_lateral_acc(p: PassengerParams, freqs: ArrayLike,
                              kappa: float | None = None) -> CArray:
    """Head roll relative to gravity (rad) per m/s^2 of lateral acceleration, car roll on."""
    model = model_for(p)
    k = roll_per_lateral_acc(p) if kappa is None else kappa
    w = forcing_per_unit("cornering", freqs, p, kappa=k)
    x = state_response(model, freqs, w)
    return k + _lin(model, L_THH, x, w)


def zamzuri_head_roll_deg(p: PassengerParams, acc: float = ZAMZURI_ACC,
                          freq: float = ZAMZURI_FREQ) -> float:
    """Steady head-roll amplitude (deg, relative to gravity) of the Zamzuri input.

    Linear in the deflections and in phi (sin phi ~ phi: phi is 1.5 deg here).
    """
    return math.degrees(acc * abs(complex(head_roll_per_lateral_acc(p, [freq])[0])))


@dataclass(frozen=True)
class SteadyTurn:
    """The settled body in a steady turn (seat lateral acceleration constant, car rolled)."""

    pelvis_y_rel: float
    """Pelvis centre lateral displacement relative to the seat, m (negative: outward)."""
    seat_shear: float
    """Lateral deflection of the seat-pan element (pelvis bottom relative to the seat), m."""
    head_y_rel: float
    """Head lateral displacement relative to the seat, m."""
    head_roll_deg: float
    """Head roll relative to gravity, deg (positive: outward, right side down in a left turn)."""
    module_roll_rel_deg: tuple[float, ...]
    """Roll of pelvis, lower torso, upper torso and head relative to the car body, deg."""


def steady_turn(p: PassengerParams, acc: float = ZAMZURI_ACC,
                kappa: float | None = None) -> SteadyTurn:
    """Static solution of a left turn at seat lateral acceleration ``acc`` (m/s^2) with the
    car's roll kappa acc (default roll gradient 5 deg/g), linear as the model."""
    model = model_for(p)
    k = roll_per_lateral_acc(p) if kappa is None else kappa
    mats = model.matrices
    w = forcing_per_unit("cornering", [0.0], p, kappa=k)[0].real * acc
    q = np.linalg.solve(mats.K + mats.G, mats.Bw @ w)
    shear = next(el.b for el in mats.elements if el.name == "seat" and el.direction == "y")
    rolls = tuple(math.degrees(float(q[ith(i)])) for i in range(4))
    return SteadyTurn(pelvis_y_rel=float(q[iy(0)]), seat_shear=float(shear @ q),
                      head_y_rel=float(q[iy(3)]), head_roll_deg=math.degrees(k * acc) + rolls[3],
                      module_roll_rel_deg=rolls)


# -- peaks --------------------------------------------------------------------------------
def local_peaks(freqs: ArrayLike, mag: ArrayLike) -> NDArray[np.intp]:
    """Indices of interior local maxima of ``mag``, highest first."""
    m = np.asarray(mag, dtype=float)
    idx = np.flatnonzero((m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:])) + 1
    return idx[np.argsort(-m[idx])]


def _response_and_slope(p: PassengerParams, kind: str, direction: str,
                        f: float) -> tuple[complex, complex]:
    """(H(f), dH/df) of the response ``kind`` in ``direction``, exact to rounding.

    H = sign (Cl X + Dl w) + offset with X = Z^-1 B w, Z = j 2 pi f I - A, so
    dX/df = Z^-1 (B dw/df - j 2 pi X). Every scenario's forcing is w0 + f^2 w2, hence
    dw/df = 2 f (w(1) - w(0)).
    """
    model = model_for(p)
    sign, row, offset = _OUTPUTS[kind][direction]
    w = forcing_per_unit(direction, [f], p)[0]
    ends = forcing_per_unit(direction, [0.0, 1.0], p)
    dw = 2.0 * f * (ends[1] - ends[0])
    z = 2j * math.pi * f * np.eye(model.A.shape[0]) - model.A
    x = np.linalg.solve(z, model.B @ w)
    dx = np.linalg.solve(z, model.B @ dw - 2j * math.pi * x)
    h = sign * (model.Cl[row] @ x + model.Dl[row] @ w) + offset
    return complex(h), complex(sign * (model.Cl[row] @ dx + model.Dl[row] @ dw))


def refine_peak(p: PassengerParams, kind: str, direction: str, f_lo: float, f_mid: float,
                f_hi: float) -> tuple[float, float]:
    """(f, |H(f)|) of the top of |H| near the grid's local maximum ``f_mid`` (between its
    neighbours ``f_lo`` and ``f_hi``): the root of d|H|^2/df.

    A search on |H| itself finds a peak's frequency only to about sqrt(machine epsilon)
    (the top is flat to second order), so its last digits follow the rounding of the
    machine; the slope crosses zero linearly and pins the frequency to ~1e-15.
    """
    def slope(freq: float) -> float:
        h, dh = _response_and_slope(p, kind, direction, freq)
        return (h.conjugate() * dh).real

    s_mid = slope(f_mid)
    a, b = (f_mid, f_hi) if s_mid > 0.0 else (f_lo, f_mid)
    f = f_mid
    if s_mid != 0.0 and slope(a) > 0.0 > slope(b):
        f = brentq(slope, a, b, xtol=1e-15 * a, rtol=4.0 * np.finfo(float).eps)
    return f, abs(_response_and_slope(p, kind, direction, f)[0])


@dataclass(frozen=True)
class Peak:
    """A resonance peak: frequency (Hz), magnitude, and magnitude / static value."""

    freq: float
    value: float
    normalised: float


def response_peaks(p: PassengerParams, kind: str, direction: str,
                   freqs: ArrayLike = DEFAULT_FREQS) -> list[Peak]:
    """Refined peaks of |apparent mass| (kind "apparent_mass") or |transmissibility|."""
    f = np.asarray(freqs, dtype=float)
    mag = np.abs(_response(p, kind, f, direction))
    static = abs(complex(_response(p, kind, [1e-4], direction)[0]))
    peaks = []
    for i in local_peaks(f, mag):
        fp, vp = refine_peak(p, kind, direction, f[i - 1], f[i], f[i + 1])
        peaks.append(Peak(fp, vp, vp / static if static > 0 else math.inf))
    return peaks


def principal_peak(p: PassengerParams, direction: str, kind: str = "apparent_mass",
                   freqs: ArrayLike = DEFAULT_FREQS) -> Peak:
    """The highest peak of the apparent mass (or transmissibility) in ``direction``."""
    peaks = response_peaks(p, kind, direction, freqs)
    if not peaks:
        raise ValueError(f"no {kind} peak for {direction} input in the frequency range")
    return peaks[0]


# -- modes --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Mode:
    """One mode: natural frequency (Hz), damping ratio, family, and dominant DOF."""

    freq: float
    damping: float
    family: str
    """"vertical" or "lateral-roll" (the two subsystems are decoupled)."""
    dominant: str


#: The DOFs of the two decoupled subsystems (a level seat couples nothing across them).
FAMILY_DOFS: dict[str, list[int]] = {
    "vertical": [iz(i) for i in range(4)],
    "lateral-roll": sorted([iy(i) for i in range(4)] + [ith(i) for i in range(4)]),
}


def _blocks(matrix: Array, dofs: list[int], width: int) -> Array:
    """The rows and columns of ``dofs`` in each of the ``width`` x ``width`` DOF blocks."""
    idx = [b * N_DOF + d for b in range(width) for d in dofs]
    rest = [k for k in range(matrix.shape[0]) if k not in idx]
    if np.any(matrix[np.ix_(idx, rest)]) or np.any(matrix[np.ix_(rest, idx)]):
        raise ValueError("the vertical and lateral-roll subsystems are coupled")
    return matrix[np.ix_(idx, idx)]


def modes(p: PassengerParams) -> list[Mode]:
    """All modes of the model (complex eigenvalues of A), sorted by family (vertical, then
    lateral-roll) and natural frequency within it.

    Each family is the eigenproblem of its own subsystem: the two are exactly decoupled, and
    solved together a vertical and a lateral mode of nearly equal frequency would swap places
    (and mix eigenvectors) from one parameter set to the next, a kink the fit cannot step over.

    An underdamped mode is a complex pair lambda: f = |lambda| / 2 pi, zeta = -Re / |lambda|.
    An overdamped mode is a pair of real eigenvalues l1, l2 whose eigenvectors have the same
    shape (paired by the largest |cosine| between their position parts): f = sqrt(l1 l2) /
    2 pi, zeta = -(l1 + l2) / (2 sqrt(l1 l2)) >= 1, continuous with the underdamped formula.
    """
    model = model_for(p)
    weight = np.sqrt(np.diag(model.matrices.M))
    out: list[Mode] = []
    for family, dofs in FAMILY_DOFS.items():
        lam, vec = np.linalg.eig(_blocks(model.A, dofs, 2))
        out += sorted(_family_modes(lam, vec[:len(dofs)], family, dofs, weight[dofs]),
                      key=lambda m: m.freq)
    return out


def _family_modes(lam: CArray, shapes: CArray, family: str, dofs: list[int],
                  weight: Array) -> list[Mode]:
    from .core import DOF_NAMES

    def dominant(v: CArray) -> str:
        return DOF_NAMES[dofs[int(np.argmax(np.abs(v) * weight))]]

    out: list[Mode] = []
    reals: list[int] = []
    for k in range(lam.size):
        if abs(lam[k].imag) <= 1e-9 * abs(lam[k]):
            reals.append(k)
        elif lam[k].imag > 0:
            wn = abs(lam[k])
            out.append(Mode(wn / (2 * math.pi), -lam[k].real / wn, family,
                            dominant(shapes[:, k])))
    unit = {k: np.real(shapes[:, k]) * weight for k in reals}
    unit = {k: v / np.linalg.norm(v) for k, v in unit.items()}
    while len(reals) >= 2:
        a = reals.pop(0)
        b = max(reals, key=lambda j: abs(float(unit[a] @ unit[j])))
        reals.remove(b)
        l1, l2 = float(lam[a].real), float(lam[b].real)
        wn = math.sqrt(l1 * l2) if l1 * l2 > 0 else 0.0
        zeta = -(l1 + l2) / (2 * wn) if wn > 0 else math.inf
        out.append(Mode(wn / (2 * math.pi), zeta, family, dominant(np.real(shapes[:, a]))))
    return out


def undamped_modes(p: PassengerParams) -> list[Mode]:
    """Undamped modes of (M, K + K_g) with the modal damping ratios phi^T C phi / (2 omega),
    by family and frequency as :func:`modes`.

    The damping ratio ignores the off-diagonal modal damping (the element dampers are not
    proportional); it is smooth in the parameters, which the fit needs, and close to the
    complex-eigenvalue ratios of :func:`modes` when damping is moderate.
    """
    from scipy.linalg import eigh

    from .core import DOF_NAMES

    mats = model_for(p).matrices
    out = []
    for family, dofs in FAMILY_DOFS.items():
        k = _blocks(mats.K + mats.G, dofs, 1)
        m = _blocks(mats.M, dofs, 1)
        c = _blocks(mats.C, dofs, 1)
        om2, phi = eigh(0.5 * (k + k.T), m)
        for n in range(om2.size):
            v = phi[:, n]
            wn = math.sqrt(max(om2[n], 0.0))
            zeta = float(v @ c @ v) / (2.0 * wn) if wn > 0 else math.inf
            dominant = DOF_NAMES[dofs[int(np.argmax(np.abs(v) * np.sqrt(np.diag(m))))]]
            out.append(Mode(wn / (2 * math.pi), zeta, family, dominant))
    return out


# -- figure -------------------------------------------------------------------------------
def plot_frequency_response(p: PassengerParams, path: str | Path = DEFAULT_FIGURE,
                            freqs: ArrayLike = DEFAULT_FREQS) -> Path:
    """Write a PNG of apparent masses, head transmissibilities and the head-roll response."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = np.asarray(freqs, dtype=float)
    m0 = p.supported_mass
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True)

    ax = axes[0, 0]
    for direction, style in (("vertical", "-"), ("lateral", "--")):
        am = np.abs(apparent_mass(p, f, direction)) / m0
        pk = principal_peak(p, direction)
        ax.semilogx(f, am, style, label=f"{direction} (peak {pk.freq:.2f} Hz, "
                                         f"{pk.normalised:.2f})")
    ax.axvspan(4.0, 6.0, color="C0", alpha=0.08, label="vertical target 4-6 Hz")
    ax.axvline(0.7, color="C1", lw=0.8, ls=":", label="lateral target 0.7 Hz")
    ax.set(title=f"Apparent mass / supported mass ({m0:.1f} kg)", xlabel="frequency (Hz)",
           ylabel="|AM| / m0 (-)")
    ax.legend(fontsize=8)

    ax = axes[0, 1]
    for direction, style in (("vertical", "-"), ("lateral", "--"), ("roll", "-.")):
        ax.semilogx(f, np.abs(head_transmissibility(p, f, direction)), style,
                    label=f"{direction} seat input")
    ax.set(title="Head / seat transmissibility", xlabel="frequency (Hz)",
           ylabel="|head| / |seat| (-)")
    ax.legend(fontsize=8)

    ax = axes[1, 0]
    hr = head_roll_per_lateral_acc(p, f)
    ax.loglog(f, np.degrees(np.abs(hr)) * ZAMZURI_ACC, label="car roll 5 deg/g")
    hr0 = head_roll_per_lateral_acc(p, f, kappa=0.0)
    ax.loglog(f, np.degrees(np.abs(hr0)) * ZAMZURI_ACC, "--", label="level body")
    amp = zamzuri_head_roll_deg(p)
    ax.plot([ZAMZURI_FREQ], [amp], "o", label=f"Zamzuri input: {amp:.1f} deg")
    ax.axhline(15.0, color="gray", lw=0.8, ls=":", label="Zamzuri et al. 2018: ~15 deg")
    ax.set(title=f"Head roll (to gravity) for {ZAMZURI_ACC:g} m/s^2 lateral acceleration",
           xlabel="frequency (Hz)", ylabel="amplitude (deg)")
    ax.legend(fontsize=8)

    ax = axes[1, 1]
    for direction, style in (("vertical", "-"), ("lateral", "--")):
        ax.semilogx(f, np.degrees(np.unwrap(np.angle(apparent_mass(p, f, direction)))),
                    style, label=f"{direction} apparent mass")
    ax.semilogx(f, np.degrees(np.unwrap(np.angle(hr))), "-.", label="head roll / lateral acc")
    ax.set(title="Phase", xlabel="frequency (Hz)", ylabel="phase (deg)")
    ax.legend(fontsize=8)

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the resonances and modes of the stored parameters and write the figure."""
    from .params import default_params

    args = sys.argv[1:] if argv is None else argv
    p = default_params()
    for direction in ("vertical", "lateral"):
        for pk in response_peaks(p, "apparent_mass", direction):
            print(f"{direction} apparent-mass peak: {pk.freq:.3f} Hz, "
                  f"{pk.value:.1f} kg ({pk.normalised:.2f} x static)")
    for md in modes(p):
        print(f"mode {md.freq:7.3f} Hz  zeta {md.damping:.3f}  {md.family:12s} {md.dominant}")
    print(f"Zamzuri head roll amplitude: {zamzuri_head_roll_deg(p):.2f} deg")
    out = plot_frequency_response(p, args[0] if args else DEFAULT_FIGURE)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
