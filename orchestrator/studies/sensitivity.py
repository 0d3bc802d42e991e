"""Global sensitivity of a sweep's metric with SALib: Sobol' indices (Saltelli sampling) and
Morris elementary effects, as a table (CSV, Markdown) and a bar plot.

Samples are drawn on the unit hypercube and each axis maps its coordinate to a value (the
inverse of its distribution); Sobol' indices are invariant under such a per-input map, and
Morris' mu* and sigma are then in metric units per unit of normalised input range.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from orchestrator.errors import UserError
from orchestrator.studies.sweep_spec import MORRIS, SOBOL_SA

#: Confidence level of the bootstrap intervals SALib reports.
CONF_LEVEL = 0.95


def _problem(axes: Sequence[str]) -> dict[str, Any]:
    return {"num_vars": len(axes), "names": list(axes), "bounds": [[0.0, 1.0]] * len(axes)}


def analyze(kind: str, axes: Sequence[str], unit: np.ndarray, y: np.ndarray,
            seed: int = 0, levels: int = 4) -> pd.DataFrame:
    """The indices of each axis: S1, S1_conf, ST, ST_conf (Sobol') or mu, mu_star,
    mu_star_conf, sigma (Morris); conf are half-widths of the 95 % bootstrap interval."""
    y = np.asarray(y, float)
    if not np.isfinite(y).all():
        bad = int((~np.isfinite(y)).sum())
        raise UserError(f"sensitivity needs the metric of every ride; {bad} of {len(y)} "
                        "rides failed or are missing. Re-run the sweep to complete them.")
    problem = _problem(axes)
    if kind == SOBOL_SA:
        from SALib.analyze import sobol

        res = sobol.analyze(problem, y, calc_second_order=False, conf_level=CONF_LEVEL,
                            seed=seed)
        cols = ("S1", "S1_conf", "ST", "ST_conf")
    elif kind == MORRIS:
        from SALib.analyze import morris

        res = morris.analyze(problem, np.asarray(unit, float), y, conf_level=CONF_LEVEL,
                             num_levels=levels, seed=seed)
        cols = ("mu", "mu_star", "mu_star_conf", "sigma")
    else:
        raise UserError(f"design {kind!r} has no sensitivity analysis; use {SOBOL_SA} or "
                        f"{MORRIS}")
    table = pd.DataFrame({c: np.asarray(res[c], float) for c in cols})
    table.insert(0, "axis", list(axes))
    return table


def markdown(table: pd.DataFrame, metric: str) -> str:
    cols = [c for c in table.columns if c != "axis"]
    lines = [f"Sensitivity of {metric} (± half-width of the {CONF_LEVEL:.0%} interval)", "",
             "| axis | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for _, r in table.iterrows():
        lines.append(f"| {r['axis']} | " + " | ".join(f"{r[c]:.4g}" for c in cols) + " |")
    return "\n".join(lines)


def plot(table: pd.DataFrame, metric: str, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.arange(len(table))
    fig, ax = plt.subplots(figsize=(1.6 * len(table) + 3, 4))
    if "S1" in table:
        bars = (("S1", "S1_conf", "first order S1"), ("ST", "ST_conf", "total order ST"))
    else:
        bars = (("mu_star", "mu_star_conf", "μ*"), ("sigma", None, "σ"))
    for i, (col, conf, label) in enumerate(bars):
        ax.bar(x + (i - 0.5) * 0.38, table[col], 0.38, label=label,
               yerr=table[conf] if conf else None, capsize=4)
    ax.set_xticks(x, table["axis"], rotation=15)
    ax.set_ylabel("Sobol' index" if "S1" in table else f"{metric} per unit normalised input")
    ax.set_title(f"Sensitivity of {metric}")
    ax.axhline(0, color="k", lw=0.6)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def from_sweep(design: Mapping[str, Any], table: pd.DataFrame, out: Path
               ) -> pd.DataFrame | None:
    """Analyse a finished sensitivity sweep and write sensitivity.csv/.md/.png into out."""
    kind = design["kind"]
    if kind not in (SOBOL_SA, MORRIS):
        return None
    metric = design["metric"]
    if metric not in table:
        raise UserError(f"design.metric {metric!r} is not a summary key of the rides; "
                        f"known: {', '.join(c for c in table.columns if c not in design['axes'])}")
    ordered = table.sort_values("index")
    y = pd.to_numeric(ordered[metric], errors="coerce").where(ordered["status"] == "ok")
    unit = np.array([r["unit"] for r in sorted(design["rides"], key=lambda r: r["index"])])
    result = analyze(kind, design["axes"], unit, y.to_numpy(float), design.get("seed", 0),
                     design.get("levels", 4))
    out = Path(out)
    result.to_csv(out / "sensitivity.csv", index=False, float_format="%.6g")
    (out / "sensitivity.md").write_text(markdown(result, metric) + "\n")
    plot(result, metric, out / "sensitivity.png")
    return result
