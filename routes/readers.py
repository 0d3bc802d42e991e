"""Route readers, one function per source; each returns a :class:`~routes.geometry.CentreLine`
(and, for a timed GPX track, the recorded speeds).

Sources: segments of a scenario's ``[route]`` table, a CSV of x/y points (m), a GPX track
(gpxpy, projected with pyproj), an ASAM OpenDRIVE file (plan view, xml.etree). A bad source
raises :class:`RouteError` naming the segment, row or element and the fix.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .geometry import DEFAULT_DS, GPS_SMOOTHING, Array, CentreLine, clothoid, from_points


class RouteError(ValueError):
    """A route source that cannot be read; the message names the place and the fix."""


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
    along the road; ``smooth`` (m) as in :func:`routes.geometry.from_points`."""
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


def read_gpx(path: Path, smooth: float = GPS_SMOOTHING, ds: float = DEFAULT_DS) -> Track:
    """Every track point of a GPX file in order, projected to metres and smoothed (``smooth``
    in m, see :func:`routes.geometry.from_points`); speeds
    from the time stamps when every point has one (a centred moving mean over 5 s)."""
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
    times = [p.time for p in points]
    if any(t is None for t in times):
        return Track(line)
    t = np.array([(ti - times[0]).total_seconds() for ti in times])
    if (np.diff(t) <= 0).any():
        row = int(np.argmax(np.diff(t) <= 0)) + 2
        raise RouteError(f"{path}: time does not increase at track point {row}; remove "
                         "duplicated points or the time stamps")
    raw = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(east), np.diff(north)))])
    station = raw * (line.length / raw[-1])  # smoothing shortens the raw zig-zag a little
    window = max(1, int(round(5.0 / np.median(np.diff(t)))))
    v_raw = np.gradient(station, t)
    kernel = np.ones(window) / window
    v = np.convolve(np.pad(v_raw, window // 2, mode="edge"), kernel, mode="valid")[:len(t)]
    return Track(line, station, v)


# -- OpenDRIVE -------------------------------------------------------------------------------

_XODR_KINDS = ("line", "arc", "spiral", "poly3", "paramPoly3")


def _attr(el: ET.Element, name: str, where: str) -> float:
    value = el.get(name)
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise RouteError(f"{where}: attribute {name}={value!r} is missing or not a "
                         "number") from None


def _parametric(x0: float, y0: float, hdg: float, length: float, p_end: float,
                fu: Callable[[Array, int], Array], fv: Callable[[Array, int], Array],
                ds: float) -> CentreLine:
    """A curve given as local u(p), v(p) (u along ``hdg``) resampled by arc length."""
    fine = np.linspace(0.0, p_end, max(200, int(8 * length / ds)))
    du, dv = fu(fine, 1), fv(fine, 1)
    speed = np.hypot(du, dv)
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(fine))])
    n = max(2, int(math.ceil(length / ds)) + 1)
    s = np.linspace(0.0, min(length, arc[-1]), n)
    p = np.interp(s, arc, fine)
    u, v, du, dv, ddu, ddv = fu(p, 0), fv(p, 0), fu(p, 1), fv(p, 1), fu(p, 2), fv(p, 2)
    c, sn = math.cos(hdg), math.sin(hdg)
    kappa = (du * ddv - dv * ddu) / np.hypot(du, dv) ** 3
    return CentreLine(s, x0 + c * u - sn * v, y0 + sn * u + c * v,
                      hdg + np.unwrap(np.arctan2(dv, du)), kappa)


def _cubic(a: float, b: float, c: float, d: float) -> Callable[[Array, int], Array]:
    def f(p: Array, order: int) -> Array:
        if order == 0:
            return a + p * (b + p * (c + p * d))
        if order == 1:
            return b + p * (2 * c + 3 * d * p)
        return 2 * c + 6 * d * p

    return f


def _geometry(geo: ET.Element, where: str, ds: float) -> CentreLine:
    shapes = list(geo)
    if len(shapes) != 1 or shapes[0].tag not in _XODR_KINDS:
        tags = ", ".join(f"<{el.tag}>" for el in shapes) or "nothing"
        raise RouteError(f"{where}: contains {tags}; supported plan-view elements are "
                         f"{', '.join('<' + k + '>' for k in _XODR_KINDS)}")
    shape = shapes[0]
    where = f"{where} <{shape.tag}>"
    x0, y0, hdg, length = (_attr(geo, k, where) for k in ("x", "y", "hdg", "length"))
    if not length > 0:
        raise RouteError(f"{where}: length must be > 0 m")
    if shape.tag == "line":
        return clothoid(x0, y0, hdg, 0.0, 0.0, length, ds)
    if shape.tag == "arc":
        k = _attr(shape, "curvature", where)
        return clothoid(x0, y0, hdg, k, k, length, ds)
    if shape.tag == "spiral":
        return clothoid(x0, y0, hdg, _attr(shape, "curvStart", where),
                        _attr(shape, "curvEnd", where), length, ds)
    if shape.tag == "poly3":
        a, b, c, d = (_attr(shape, k, where) for k in "abcd")
        return _parametric(x0, y0, hdg, length, length, _cubic(0.0, 1.0, 0.0, 0.0),
                           _cubic(a, b, c, d), ds)
    coeffs = {k: _attr(shape, k, where) for k in
              ("aU", "bU", "cU", "dU", "aV", "bV", "cV", "dV")}
    p_range = shape.get("pRange", "normalized")
    if p_range not in ("normalized", "arcLength"):
        raise RouteError(f"{where}: pRange={p_range!r} must be normalized or arcLength")
    return _parametric(x0, y0, hdg, length, 1.0 if p_range == "normalized" else length,
                       _cubic(*(coeffs[k + "U"] for k in "abcd")),
                       _cubic(*(coeffs[k + "V"] for k in "abcd")), ds)


def _road_line(road: ET.Element, where: str, ds: float) -> CentreLine:
    plan = road.find("planView")
    if plan is None or not list(plan):
        raise RouteError(f"{where}: has no <planView> geometry")
    line: CentreLine | None = None
    for j, geo in enumerate(plan, start=1):
        if geo.tag != "geometry":
            raise RouteError(f"{where} <planView>: element <{geo.tag}> is not supported "
                             "(only <geometry>)")
        part = _geometry(geo, f"{where} <geometry> {j}", ds)
        line = part if line is None else line.concatenated(part)
    assert line is not None
    return line


def _chain(roads: list[ET.Element], path: Path) -> list[ET.Element]:
    """The roads in driving order: from the one nobody links to, along successor links."""
    by_id = {r.get("id"): r for r in roads}
    successor: dict[str, str] = {}
    for r in roads:
        link = r.find("link/successor")
        if link is None:
            continue
        where = f"{path}: road {r.get('id')} <link><successor>"
        if link.get("elementType", "road") != "road":
            raise RouteError(f"{where}: elementType={link.get('elementType')!r} is not "
                             "supported; only road-to-road links (no junctions) can be chained")
        if link.get("contactPoint", "start") != "start":
            raise RouteError(f"{where}: contactPoint={link.get('contactPoint')!r} is not "
                             "supported; the next road must be entered at its start")
        if link.get("elementId") not in by_id:
            raise RouteError(f"{where}: elementId={link.get('elementId')!r} names no road in "
                             "the file")
        successor[r.get("id")] = link.get("elementId")
    if len(roads) == 1:
        return roads
    heads = [r for r in roads if r.get("id") not in successor.values()]
    if len(heads) != 1:
        raise RouteError(f"{path}: {len(roads)} roads that successor links do not join into "
                         "one chain; link each road to the next (<link><successor "
                         "elementType=\"road\" elementId=...>)")
    order, rid = [], heads[0].get("id")
    while rid is not None and len(order) <= len(roads):
        order.append(by_id[rid])
        rid = successor.get(rid)
    if len(order) != len(roads):
        raise RouteError(f"{path}: successor links leave roads out of the chain or loop")
    return order


def read_xodr(path: Path, ds: float = DEFAULT_DS) -> CentreLine:
    """The reference line of an OpenDRIVE road, or of several joined by successor links
    (plan view only: elevation, lanes and lane offsets are not read)."""
    path = Path(path)
    if not path.is_file():
        raise RouteError(f"route file {path} does not exist")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise RouteError(f"{path}: not well-formed XML ({exc})") from None
    if root.tag != "OpenDRIVE":
        raise RouteError(f"{path}: the root element is <{root.tag}>, not <OpenDRIVE>")
    roads = root.findall("road")
    if not roads:
        raise RouteError(f"{path}: no <road> element")
    line: CentreLine | None = None
    for road in _chain(roads, path):
        part = _road_line(road, f"{path}: road {road.get('id')}", ds)
        line = part if line is None else line.concatenated(part)
    assert line is not None
    return line
