"""Fit the head-roll passenger's transfer function to the 12-DOF passenger (development only).

theta(s) / f_y(s) = K omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2), fitted by complex least
squares, each frequency's residual relative to the 12-DOF magnitude, to the 12-DOF
passenger's head roll relative to the body (``head_roll_rel``) per unit seat lateral specific
force with the body level (passenger_fmu.frequency_response "lateral" excitation, w = (1, 0,
0)), at ``FIT_POINTS`` log-spaced frequencies over ``FIT_BAND_HZ``.

Needs ``passenger_fmu`` (imported when a fit runs; the FMU does not import this module, though
it bundles ``passenger_fmu`` for its port tables). ``python -m alt_passengers.headroll.fit``
prints the fit next to the stored defaults.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

FIT_BAND_HZ = (0.05, 2.0)
FIT_POINTS = 60


def fit_frequencies() -> NDArray[np.float64]:
    return np.geomspace(*FIT_BAND_HZ, FIT_POINTS)


def response_12dof(freqs: NDArray[np.float64]) -> NDArray[np.complex128]:
    """12-DOF head_roll_rel per unit lateral specific force (rad per m/s^2), default body."""
    from passenger_fmu import default_params, model_for
    from passenger_fmu.core import L_THH
    from passenger_fmu.frequency_response import forcing_per_unit, state_response

    p = default_params()
    model = model_for(p)
    w = forcing_per_unit("lateral", freqs, p)
    x = state_response(model, freqs, w)
    return x @ model.Cl[L_THH] + w @ model.Dl[L_THH]


def second_order(freqs: NDArray[np.float64], gain: float, omega_n: float,
                 zeta: float) -> NDArray[np.complex128]:
    s = 2j * math.pi * np.asarray(freqs, dtype=float)
    wn2 = omega_n * omega_n
    return gain * wn2 / (s * s + 2.0 * zeta * omega_n * s + wn2)


def fit() -> dict[str, float]:
    """(K, omega_n, zeta) of the least-squares fit and its worst relative error in the band."""
    f = fit_frequencies()
    target = response_12dof(f)
    scale = np.abs(target)

    def residuals(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        k, wn, z = np.exp(theta)
        r = (second_order(f, k, wn, z) - target) / scale
        return np.concatenate((r.real, r.imag))

    start = np.log([abs(target[0]), 2.0 * math.pi, 0.3])
    sol = least_squares(residuals, start, xtol=1e-14, ftol=1e-14, gtol=1e-14)
    k, wn, z = (float(v) for v in np.exp(sol.x))
    err = np.abs(second_order(f, k, wn, z) - target) / scale
    return {"K": k, "omega_n": wn, "zeta": z, "max_rel_error": float(err.max()),
            "rms_rel_error": float(np.sqrt(np.mean(err**2)))}


def main(argv: list[str] | None = None) -> int:
    from .core import FIT_PROVENANCE, HeadRollParams

    result = fit()
    stored = HeadRollParams()
    for name in ("K", "omega_n", "zeta"):
        print(f"{name:8s} fit {result[name]!r:24s} stored {getattr(stored, name)!r}")
    print(f"max relative error {result['max_rel_error']:.3f}, "
          f"rms {result['rms_rel_error']:.3f} over {FIT_BAND_HZ} Hz")
    print(FIT_PROVENANCE)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
