"""A road's centre line: arc length s, position, heading and curvature, on a regular grid.

Every reader (orchestrator/roads/readers.py) ends in a :class:`CentreLine`. Piecewise-analytic
sources (scenario segments, OpenDRIVE plan views) give exact heading and curvature at each sample;
point sources (CSV, GPX) go through a cubic spline whose derivatives give them
(kappa = (x' y'' - y' x'') / (x'^2 + y'^2)^1.5, independent of the spline's parameter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline, make_smoothing_spline
from scipy.special import fresnel

Array = NDArray[np.float64]

#: Grid spacing of resampled centre lines (m): 1 m keeps a 40 m radius curve at 0.3 mm
#: chord error (ds^2 / 8R) and a 10 km road at 10 001 rows.
DEFAULT_DS = 1.0


@dataclass(frozen=True)
class CentreLine:
    """Samples of a centre line; s increasing from 0 (m), heading in rad (x-axis = 0, left
    positive), curvature in 1/m (left turn positive), grade in rad (positive uphill in the
    driving direction, atan(dz/ds)) and bank in rad (positive: the road falls to the right
    of the driving direction, ISO 8855 roll sign). Grade and bank default to zeros (a flat
    road: segments, CSV, a GPX track without elevation)."""

    s: Array
    x: Array
    y: Array
    heading: Array
    curvature: Array
    grade: Array | None = None
    bank: Array | None = None

    def __post_init__(self) -> None:
        # Frozen: fill the defaults in place, so every line carries all seven arrays.
        for name in ("grade", "bank"):
            value = getattr(self, name)
            filled = np.zeros_like(self.s, dtype=float) if value is None else np.asarray(
                value, float)
            if filled.shape != np.shape(self.s):
                raise ValueError(f"{name} has {filled.size} samples, s has {np.size(self.s)}")
            object.__setattr__(self, name, filled)

    @property
    def length(self) -> float:
        return float(self.s[-1])

    def resampled(self, ds: float = DEFAULT_DS) -> CentreLine:
        """On a regular grid of about ``ds`` (m); heading is unwrapped before interpolation."""
        n = max(2, int(math.ceil(self.length / ds)) + 1)
        s = np.linspace(0.0, self.length, n)
        heading = np.interp(s, self.s, np.unwrap(self.heading))
        return CentreLine(s, np.interp(s, self.s, self.x), np.interp(s, self.s, self.y),
                          heading, np.interp(s, self.s, self.curvature),
                          np.interp(s, self.s, self.grade), np.interp(s, self.s, self.bank))

    def anchored(self) -> CentreLine:
        """Moved and turned so it starts at the origin heading along x (where the vehicle
        model starts)."""
        c, sn = math.cos(self.heading[0]), math.sin(self.heading[0])
        dx, dy = self.x - self.x[0], self.y - self.y[0]
        return replace(self, x=c * dx + sn * dy, y=-sn * dx + c * dy,
                       heading=np.unwrap(self.heading) - self.heading[0])

    def concatenated(self, other: CentreLine) -> CentreLine:
        """This line followed by ``other`` (whose s restarts at 0 where this one ends); the
        other's heading is shifted by whole turns to continue this one's."""
        tail = slice(1, None) if math.isclose(other.s[0], 0.0) and len(other.s) > 1 else slice(None)
        turns = 2 * math.pi * round((self.heading[-1] - other.heading[0]) / (2 * math.pi))
        return CentreLine(*(np.concatenate([a, b[tail]]) for a, b in (
            (self.s, other.s + self.length), (self.x, other.x), (self.y, other.y),
            (self.heading, other.heading + turns), (self.curvature, other.curvature),
            (self.grade, other.grade), (self.bank, other.bank))))

    def reversed(self) -> CentreLine:
        """The same line driven the other way: s from the far end, heading turned by pi, and
        curvature, grade and bank change sign (left and right, up and down swap)."""
        return CentreLine(self.length - self.s[::-1], self.x[::-1].copy(), self.y[::-1].copy(),
                          self.heading[::-1] + math.pi, -self.curvature[::-1],
                          -self.grade[::-1], -self.bank[::-1])


def clothoid(x0: float, y0: float, heading0: float, kappa0: float, kappa1: float,
             length: float, ds: float = DEFAULT_DS) -> CentreLine:
    """A clothoid (curvature linear in s from kappa0 to kappa1 over ``length``); lines and arcs
    are the cases kappa1 = kappa0. Positions in closed form: the Fresnel integrals for a
    varying curvature, circle and line formulas otherwise."""
    n = max(2, int(math.ceil(length / ds)) + 1)
    s = np.linspace(0.0, length, n)
    rate = (kappa1 - kappa0) / length
    heading = heading0 + kappa0 * s + 0.5 * rate * s * s
    kappa = kappa0 + rate * s
    if abs(rate) * length * length < 1e-9:  # no curvature change worth a Fresnel integral
        if abs(kappa0) * length < 1e-12:
            x = x0 + s * math.cos(heading0)
            y = y0 + s * math.sin(heading0)
        else:
            x = x0 + (np.sin(heading) - math.sin(heading0)) / kappa0
            y = y0 - (np.cos(heading) - math.cos(heading0)) / kappa0
        return CentreLine(s, x, y, heading, kappa)
    # heading(s) = phi + (rate/2) (s + kappa0/rate)^2 ; substitute t = (s + s0) sqrt(|rate|/pi)
    s0 = kappa0 / rate
    phi = heading0 - 0.5 * kappa0 * kappa0 / rate
    scale = math.sqrt(math.pi / abs(rate))
    sign = 1.0 if rate > 0 else -1.0
    fs, fc = fresnel((s + s0) / scale)
    fs0, fc0 = fresnel(s0 / scale)
    dc, ds_ = (fc - fc0) * scale, sign * (fs - fs0) * scale
    x = x0 + math.cos(phi) * dc - math.sin(phi) * ds_
    y = y0 + math.sin(phi) * dc + math.cos(phi) * ds_
    return CentreLine(s, x, y, heading, kappa)


#: Wavelength (m) below which GPS tracks are smoothed: 30 m keeps a 25 m radius town corner
#: within 10 % while 1 m GPS noise at 10 m spacing no longer shows as curvature.
GPS_SMOOTHING = 30.0


def from_points(x: Array, y: Array, smooth: float = 0.0, ds: float = DEFAULT_DS) -> CentreLine:
    """A centre line through points (m): an interpolating cubic spline, or with ``smooth`` > 0
    a smoothing spline (penalty lam = h (smooth / 2 pi)^4, h the mean point spacing, which
    damps wiggles of wavelengths below about ``smooth`` metres; for noisy GPS tracks).
    Consecutive duplicate points are dropped."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = np.concatenate([[True], np.hypot(np.diff(x), np.diff(y)) > 1e-6])
    x, y = x[keep], y[keep]
    if len(x) < 4:
        raise ValueError(f"a centre line needs at least 4 distinct points, got {len(x)}")
    u = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    if smooth > 0:
        lam = u[-1] / (len(u) - 1) * (smooth / (2 * math.pi)) ** 4
        fx, fy = make_smoothing_spline(u, x, lam=lam), make_smoothing_spline(u, y, lam=lam)
    else:
        fx, fy = CubicSpline(u, x), CubicSpline(u, y)
    # True arc length of the spline on a fine grid, then a regular grid in it.
    fine = np.linspace(0.0, u[-1], max(len(u) * 8, int(u[-1] / (0.25 * ds)) + 2))
    dx, dy = fx(fine, 1), fy(fine, 1)
    speed = np.hypot(dx, dy)
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(fine))])
    n = max(2, int(math.ceil(arc[-1] / ds)) + 1)
    s = np.linspace(0.0, arc[-1], n)
    p = np.interp(s, arc, fine)
    dx, dy, ddx, ddy = fx(p, 1), fy(p, 1), fx(p, 2), fy(p, 2)
    kappa = (dx * ddy - dy * ddx) / np.hypot(dx, dy) ** 3
    return CentreLine(s, fx(p), fy(p), np.unwrap(np.arctan2(dy, dx)), kappa)
