"""Which fit variables of the passenger do its targets determine?

At the fitted point the residuals split into the data part (targets, the sliding limit, the
12 mode damping ratios) and the priors (stiffness scales toward 1, element damping ratios
toward 0.3). With J the data part's Jacobian in the fit variables (logs) and P = diag(1 /
sigma^2) the priors' information, the posterior standard deviation of variable i is
sqrt(((J^T J + P)^-1)_ii); divided by its prior sigma it says how much the data narrowed it:
near 0, the targets pin it; near 1, only its prior does (the data cannot see it). The singular
values of J count the directions the data see at all.

Run ``python -m passenger_fmu.identifiability`` for the table in docs/passenger.md.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from . import fit
from .params import PARAMETER_FILE

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

#: Central-difference step (in log units) of the Jacobian here: the residuals are smooth to
#: ~1e-14, so 1e-5 keeps rounding (1e-9) and truncation (1e-10) far below the figures shown.
STEP = 1e-5
#: Posterior / prior ratio above which a variable is called "set by its prior".
PRIOR_ONLY = 0.8


@dataclass(frozen=True)
class Identifiability:
    names: tuple[str, ...]
    singular_values: np.ndarray
    """Of the data Jacobian, largest first."""
    ratio: np.ndarray
    """Posterior / prior standard deviation of each variable."""
    full_condition: float
    """Condition number of the whole (data and prior) Jacobian the optimiser sees."""

    @property
    def data_rank(self) -> int:
        s = self.singular_values
        return int(np.sum(s > s[0] * 1e-8))


def stored_theta() -> np.ndarray:
    """The fit variables (logs) of the shipped parameter file."""
    with PARAMETER_FILE.open("rb") as fh:
        variables = tomllib.load(fh)["fit"]["variables"]
    return np.log([variables[n] for n in fit.VARIABLE_NAMES])


def analyse(theta: np.ndarray | None = None) -> Identifiability:
    theta = stored_theta() if theta is None else np.asarray(theta, dtype=float)
    n_data = len(fit.TARGETS) + len(fit.LIMITS) + fit.N_MODES
    cols = [(fit.residuals(theta + STEP * e) - fit.residuals(theta - STEP * e)) / (2 * STEP)
            for e in np.eye(theta.size)]
    full = np.array(cols).T
    data = full[:n_data]
    sigma = np.r_[np.full(len(fit.SCALE_NAMES), fit.STIFFNESS_PRIOR_SCALE),
                  np.full(len(fit.ZETA_NAMES), fit.PRIOR_SCALE)]
    posterior = np.linalg.inv(data.T @ data + np.diag(1.0 / sigma**2))
    ratio = np.sqrt(np.diag(posterior)) / sigma
    s_full = np.linalg.svd(full, compute_uv=False)
    return Identifiability(fit.VARIABLE_NAMES, np.linalg.svd(data, compute_uv=False), ratio,
                           float(s_full[0] / s_full[-1]))


def markdown(result: Identifiability) -> str:
    values = np.exp(stored_theta())
    lines = ["| variable | fitted value | posterior / prior sd | set by |", "|---|---|---|---|"]
    for name, value, r in zip(result.names, values, result.ratio):
        who = "its prior" if r > PRIOR_ONLY else "the targets" if r < 0.3 else "both"
        lines.append(f"| `{name}` | {value:.4g} | {r:.2f} | {who} |")
    s = result.singular_values
    lines += ["", f"Data Jacobian: rank {result.data_rank} of {len(result.names)} variables; "
              f"singular values {', '.join(f'{v:.3g}' for v in s)}. Whole problem (data and "
              f"priors): condition number {result.full_condition:.3g}."]
    return "\n".join(lines)


def main() -> int:
    print(markdown(analyse()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
