"""PNG plots of co-simulation results (matplotlib, no display needed)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from orchestrator.analysis.decimation import envelope, time_axis  # noqa: E402


def _save(fig: plt.Figure, path: Path) -> Path:
    """Lay out, write (110 dpi) and close a figure; returns its path."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_panels(
    df: pd.DataFrame,
    panels: Sequence[tuple[str, str, float]],
    path: Path,
    title: str = "",
    overlays: Mapping[str, tuple[str, Sequence[tuple[str, np.ndarray]]]] | None = None,
) -> Path:
    """One panel per (column, y label, scale) against time; columns missing are skipped.

    ``overlays[column] = (label of the column's line, [(label, values), ...])`` adds dashed
    lines (already scaled, one value per row) and a legend to that column's panel.
    """
    overlays = overlays or {}
    panels = [p for p in panels if p[0] in df.columns]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 1.9 * len(panels) + 0.6), sharex=True)
    axes = np.atleast_1d(axes)
    t, xlabel = time_axis(df["time"].to_numpy())
    for ax, (column, label, scale) in zip(axes, panels):
        ax.plot(*envelope(t, df[column].to_numpy() * scale), lw=0.6,
                label=overlays[column][0] if column in overlays else None)
        for line_label, values in overlays.get(column, ("", ()))[1]:
            ax.plot(*envelope(t, np.asarray(values, dtype=float)), "--", lw=0.9,
                    label=line_label)
        if column in overlays:
            ax.legend(fontsize="small", loc="best")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(xlabel)
    if title:
        axes[0].set_title(title)
    return _save(fig, path)


def plot_msi_curves(curves: Mapping[str, pd.DataFrame], path: Path, title: str = "") -> Path:
    """MSI against time, one line per labelled result (Fig. 15 style)."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for label, df in curves.items():
        t = df["time"].to_numpy() / 60.0
        ax.plot(t, df["msi"].to_numpy(), label=label)
    ax.set_xlabel("time (min)")
    ax.set_ylabel("MSI (%)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    if title:
        ax.set_title(title)
    return _save(fig, path)


def plot_xy(
    x: Sequence[float], ys: Mapping[str, Sequence[float]], xlabel: str, ylabel: str, path: Path,
    title: str = "", loglog: bool = False,
) -> Path:
    """Marked lines of y against x (MSI against amplitude or speed, convergence curves)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for label, y in ys.items():
        ax.plot(x, y, "o-", label=label)
    if loglog:
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    if len(ys) > 1:
        ax.legend()
    if title:
        ax.set_title(title)
    return _save(fig, path)


MSI_PANELS = (("msi", "MSI (%)", 1.0), ("conflict", "conflict (m/s²)", 1.0))


def plot_route(df: pd.DataFrame, out: Path, title: str = "") -> list[Path]:
    """A ride on a route: ``route.png``, the car's path from above coloured by its lateral
    acceleration, and ``speed.png``, speed (and the policy's target) against distance."""
    x, y = df["x"].to_numpy(), df["y"].to_numpy()
    fig, ax = plt.subplots(figsize=(7, 6))
    lat = df["lat_acc"].to_numpy() if "lat_acc" in df else np.zeros_like(x)
    limit = max(float(np.max(np.abs(lat))), 1e-3)
    dots = ax.scatter(x, y, c=lat, s=3, cmap="coolwarm", vmin=-limit, vmax=limit)
    fig.colorbar(dots, ax=ax, label="lateral acceleration (m/s²)")
    ax.plot(x[:1], y[:1], "k>", ms=8, label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    route = _save(fig, Path(out) / "route.png")

    fig, ax = plt.subplots(figsize=(8, 3.5))
    station = df["station"].to_numpy()
    ax.plot(station, df["speed"].to_numpy() * 3.6, lw=0.8, label="speed")
    if "speed_target" in df:
        ax.plot(station, df["speed_target"].to_numpy() * 3.6, "--", lw=0.8,
                label="speed policy")
    ax.set_xlabel("distance along the route (m)")
    ax.set_ylabel("speed (km/h)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    speed = _save(fig, Path(out) / "speed.png")
    return [route, speed]
