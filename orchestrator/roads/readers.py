"""Route readers, one function per source; each returns a
:class:`~orchestrator.roads.geometry.CentreLine` (and, for a timed GPX track, the recorded
speeds).

Sources: segments of a scenario's ``[route]`` table, a CSV of x/y points (m), a GPX track
(gpxpy, projected with pyproj; heights smoothed into grade), an ASAM OpenDRIVE network
(:mod:`orchestrator.roads.opendrive`, re-exported here: roads, junctions, lanes, elevation and
superelevation). A bad source raises :class:`RouteError` naming the segment, row or element
and the fix.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .errors import RouteError
from .geometry import DEFAULT_DS, GPS_SMOOTHING, Array, CentreLine, clothoid, from_points
from .opendrive import read_network, read_xodr

__all__ = ["RouteError", "Track", "read_csv", "read_gpx", "read_segments", "read_xodr",
           "read_network"]


# -- segments ---------------------------------------------------------------------------------

SEGMENT_KEYS = {"straight": {"type", "length"}, "arc": {"type", "length", "radius"},
                "clothoid": {"type", "length", "from_radius", "to_radius"}}


def _curvature(radius: float) -> float:
    # A radius of 0 (or infinity) stands for a straight end of a clothoid.
    return 0.0 if radius == 0.0 or math.isinf(radius) else 1.0 / radius


def read_segments(segments: Sequence[Mapping[str, Any]], ds: float = DEFAULT_DS) -> CentreLine:
    """Segments end to end: ``{type="straight", length}``, ``{type="arc", length, radius}``
    (radius > 0 turns left, < 0 right) and ``{type="clothoid", length, from_radius,
    to_radius}`` (0 for a straight end). Lengths and radii in m."""
    if not segments:
        raise RouteError("the route has no segments; give at least one {type, length}")
    line: CentreLine | None = None
    for i, seg in enumerate(segments, start=1):
        kind = seg.get("type") if isinstance(seg, Mapping) else None
        if kind not in SEGMENT_KEYS:
            raise RouteError(f"segment {i}: type {kind!r} is not one of "
                             f"{', '.join(SEGMENT_KEYS)}")
        extra = set(seg) - SEGMENT_KEYS[kind]
        missing = SEGMENT_KEYS[kind] - set(seg)
        if extra or missing:
            raise RouteError(f"segment {i} ({kind}): needs keys {sorted(SEGMENT_KEYS[kind])}"
                             f"{'; unknown ' + str(sorted(extra)) if extra else ''}"
                             f"{'; missing ' + str(sorted(missing)) if missing else ''}")
        values = {k: v for k, v in seg.items() if k != "type"}
        for key, value in values.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise RouteError(f"segment {i} ({kind}): {key} must be a number (m)")
        length = float(values["length"])
        if not length > 0:
            raise RouteError(f"segment {i} ({kind}): length must be > 0 m, not {length}")
        if kind == "arc" and values["radius"] == 0:
            raise RouteError(f"segment {i} (arc): radius must not be 0 (use a straight)")
        k0 = k1 = 0.0
        if kind == "arc":
            k0 = k1 = 1.0 / float(values["radius"])
        elif kind == "clothoid":
            k0 = _curvature(float(values["from_radius"]))
            k1 = _curvature(float(values["to_radius"]))
        if line is None:
            line = clothoid(0.0, 0.0, 0.0, k0, k1, length, ds)
        else:
            line = line.concatenated(clothoid(float(line.x[-1]), float(line.y[-1]),
                                              float(line.heading[-1]), k0, k1, length, ds))
    assert line is not None
    return line


# -- CSV -------------------------------------------------------------------------------------

def read_csv(path: Path, smooth: float = 0.0, ds: float = DEFAULT_DS) -> CentreLine:
    """A CSV with columns ``x`` and ``y`` (m, header names may carry ``[m]``), one point a row
    along the road; ``smooth`` (m) as in :func:`orchestrator.roads.geometry.from_points`."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise RouteError(f"route file {path} does not exist")
    try:
        df = pd.read_csv(path)
    except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise RouteError(f"{path}: not a CSV table of x and y (m) ({type(exc).__name__}: "
                         f"{str(exc).strip() or 'no data'})") from None
    cols = {str(c).split("[")[0].strip().lower(): c for c in df.columns}
    if "x" not in cols or "y" not in cols:
        raise RouteError(f"{path}: needs columns x and y (m), found "
                         f"{', '.join(map(str, df.columns))}")
    x = pd.to_numeric(df[cols["x"]], errors="coerce").to_numpy(float)
    y = pd.to_numeric(df[cols["y"]], errors="coerce").to_numpy(float)
    bad = ~(np.isfinite(x) & np.isfinite(y))
    if bad.any():
        raise RouteError(f"{path}: row {int(np.argmax(bad)) + 2} has no numeric x and y")
    try:
        return from_points(x, y, smooth=smooth, ds=ds)
    except ValueError as exc:
        raise RouteError(f"{path}: {exc}") from None


# -- GPX -------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Track:
    """A GPX track as a centre line, with the recorded speed against distance when timed."""

    line: CentreLine
    speed_s: Array | None = None
    """Station of each speed sample (m)."""
    speed: Array | None = None
    """Recorded speed (m/s)."""


def project_local(lat: Array, lon: Array) -> tuple[Array, Array]:
    """East/north metres in an azimuthal equidistant projection centred on the first point
    (distances from the centre exact, below 1 mm error over a few km for the others)."""
    from pyproj import Transformer

    crs = (f"+proj=aeqd +lat_0={lat[0]:.9f} +lon_0={lon[0]:.9f} +datum=WGS84 +units=m "
           "+no_defs")
    tr = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    east, north = tr.transform(lon, lat)
    return np.asarray(east, float), np.asarray(north, float)


#: Wavelength (m) below which GPS elevation is smoothed before it is differentiated into
#: grade: phone and GPS heights scatter by 5-10 m from fix to fix, while roads change grade
#: over vertical curves of 100 m and more (design crest/sag curves at 50 km/h and above).
ELEVATION_SMOOTHING = 100.0


def smoothed_grade(station: Array, elevation: Array, s: Array,
                   smooth: float = ELEVATION_SMOOTHING) -> Array:
    """Grade (rad, atan dz/ds) at the stations ``s`` (m) of heights ``elevation`` (m) at
    ``station`` (m): a smoothing spline in distance (penalty lam = h (smooth / 2 pi)^4, h the
    mean point spacing, as :func:`orchestrator.roads.geometry.from_points`) differentiated; the
    spline is zero-phase (no lag along the road), unlike a causal filter."""
    from scipy.interpolate import make_smoothing_spline

    keep = np.concatenate([[True], np.diff(station) > 1e-6])
    u, z = station[keep], elevation[keep]
    if len(u) < 5:
        return np.zeros_like(s)
    lam = u[-1] / (len(u) - 1) * (smooth / (2 * math.pi)) ** 4
    spline = make_smoothing_spline(u, z, lam=lam)
    return np.arctan(spline(np.clip(s, u[0], u[-1]), 1))


def read_gpx(path: Path, smooth: float = GPS_SMOOTHING, ds: float = DEFAULT_DS) -> Track:
    """Every track point of a GPX file in order, projected to metres and smoothed (``smooth``
    in m, see :func:`orchestrator.roads.geometry.from_points`); speeds
    from the time stamps when every point has one (a centred moving mean over 5 s); grade
    from the heights (``<ele>``) when every point has one (:func:`smoothed_grade`), else 0."""
    import gpxpy
    import gpxpy.gpx

    path = Path(path)
    if not path.is_file():
        raise RouteError(f"route file {path} does not exist")
    try:
        gpx = gpxpy.parse(path.read_text(encoding="utf-8"))
    except gpxpy.gpx.GPXException as exc:
        raise RouteError(f"{path}: not a readable GPX file ({exc})") from None
    points = [p for trk in gpx.tracks for seg in trk.segments for p in seg.points]
    if len(points) < 4:
        raise RouteError(f"{path}: needs a track of at least 4 points, has {len(points)}")
    lat = np.array([p.latitude for p in points])
    lon = np.array([p.longitude for p in points])
    east, north = project_local(lat, lon)
    try:
        line = from_points(east, north, smooth=smooth, ds=ds)
    except ValueError as exc:
        raise RouteError(f"{path}: {exc}") from None
    raw = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(east), np.diff(north)))])
    station = raw * (line.length / raw[-1])  # smoothing shortens the raw zig-zag a little
    elevation = [p.elevation for p in points]
    if all(e is not None for e in elevation):
        line = replace(line, grade=smoothed_grade(station, np.array(elevation, float), line.s))
    times = [p.time for p in points]
    if any(t is None for t in times):
        return Track(line)
    t = np.array([(ti - times[0]).total_seconds() for ti in times])
    if (np.diff(t) <= 0).any():
        row = int(np.argmax(np.diff(t) <= 0)) + 2
        raise RouteError(f"{path}: time does not increase at track point {row}; remove "
                         "duplicated points or the time stamps")
    window = max(1, int(round(5.0 / np.median(np.diff(t)))))
    v_raw = np.gradient(station, t)
    kernel = np.ones(window) / window
    v = np.convolve(np.pad(v_raw, window // 2, mode="edge"), kernel, mode="valid")[:len(t)]
    return Track(line, station, v)
