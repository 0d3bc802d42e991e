"""Generate the shipped roads of scenarios/roads/ (synthetic, so no private data ships).

    python docs/scripts/make_roads.py

* country.xodr: a 10 km winding country road (OpenDRIVE 1.6 plan view: lines, arcs and
  spirals, radii 40-300 m) as four roads joined by successor links;
* dlc.csv: the ISO 3888-1 double lane change centre line (15 m entry, 30 m change over
  3.5 m, 25 m side lane, 25 m change back, 15 m exit), x/y points every 0.5 m;
* town.gpx: a 2.4 km drive around blocks near 48.137 N 11.575 E, 1 Hz points with 1 m GPS
  noise and time stamps at a cautious comfort speed.

A fixed seed makes the same files every time.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np

from orchestrator.roads.geometry import clothoid
from orchestrator.roads.readers import read_segments
from orchestrator.roads.speed_policy import comfort_profile

OUT = Path(__file__).resolve().parents[2] / "scenarios" / "roads"


def country_segments(rng: np.random.Generator, length: float = 10_000.0) -> list[tuple]:
    """(kind, length, k0, k1) pieces: straight, spiral in, arc, spiral out, repeated."""
    pieces: list[tuple] = [("line", 100.0, 0.0, 0.0)]
    total = 100.0
    while total < length - 400.0:
        radius = float(rng.uniform(40.0, 300.0)) * (1 if rng.random() < 0.5 else -1)
        k = 1.0 / radius
        spiral = float(np.clip(abs(radius) * 0.5, 25.0, 80.0))
        turn = math.radians(float(rng.uniform(20.0, 80.0)))
        arc = max(10.0, abs(radius) * turn - spiral)  # the spirals turn spiral/R together
        straight = float(rng.uniform(50.0, 250.0))
        pieces += [("spiral", spiral, 0.0, k), ("arc", arc, k, k), ("spiral", spiral, k, 0.0),
                   ("line", straight, 0.0, 0.0)]
        total += 2 * spiral + arc + straight
    pieces.append(("line", length - total, 0.0, 0.0))
    return pieces


def write_xodr(pieces: list[tuple], path: Path, n_roads: int = 4) -> None:
    root = ET.Element("OpenDRIVE")
    ET.SubElement(root, "header", revMajor="1", revMinor="6", name="mscosim country road",
                  date="2026-01-01")
    x = y = hdg = 0.0
    chunks = np.array_split(np.arange(len(pieces)), n_roads)
    for r, idx in enumerate(chunks, start=1):
        length = sum(pieces[i][1] for i in idx)
        road = ET.SubElement(root, "road", name=f"country {r}", length=f"{length:.6f}",
                             id=str(r), junction="-1")
        link = ET.SubElement(road, "link")
        if r < n_roads:
            ET.SubElement(link, "successor", elementType="road", elementId=str(r + 1),
                          contactPoint="start")
        plan = ET.SubElement(road, "planView")
        s_road = 0.0
        for i in idx:
            kind, seg, k0, k1 = pieces[i]
            geo = ET.SubElement(plan, "geometry", s=f"{s_road:.6f}", x=f"{x:.6f}", y=f"{y:.6f}",
                                hdg=f"{hdg:.9f}", length=f"{seg:.6f}")
            if kind == "line":
                ET.SubElement(geo, "line")
            elif kind == "arc":
                ET.SubElement(geo, "arc", curvature=f"{k0:.9f}")
            else:
                ET.SubElement(geo, "spiral", curvStart=f"{k0:.9f}", curvEnd=f"{k1:.9f}")
            end = clothoid(x, y, hdg, k0, k1, seg, ds=seg)  # exact end point
            x, y, hdg = float(end.x[-1]), float(end.y[-1]), float(end.heading[-1])
            s_road += seg
    ET.indent(root)
    path.write_bytes(ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n")


def write_dlc(path: Path) -> None:
    """ISO 3888-1 centre line; each lane change a cosine (continuous curvature ends apart)."""
    x = np.arange(0.0, 110.0 + 1e-9, 0.5)
    y = np.zeros_like(x)
    up = (x > 15) & (x < 45)
    y[up] = 1.75 * (1 - np.cos(math.pi * (x[up] - 15) / 30))
    y[(x >= 45) & (x <= 70)] = 3.5
    down = (x > 70) & (x < 95)
    y[down] = 1.75 * (1 + np.cos(math.pi * (x[down] - 70) / 25))
    np.savetxt(path, np.column_stack([x, y]), fmt="%.4f", delimiter=",",
               header="x [m],y [m]", comments="")


def write_gpx(path: Path, rng: np.random.Generator) -> None:
    import gpxpy.gpx
    from pyproj import Transformer

    turn = [{"type": "clothoid", "length": 10.0, "from_radius": 0, "to_radius": 25.0},
            {"type": "arc", "length": 25.0 * math.pi / 2 - 10.0, "radius": 25.0},
            {"type": "clothoid", "length": 10.0, "from_radius": 25.0, "to_radius": 0}]
    segs: list[dict] = []
    for straight in (300.0, 200.0, 300.0, 150.0, 250.0):
        segs += [{"type": "straight", "length": straight}, *turn]
    segs.append({"type": "straight", "length": 200.0})
    line = read_segments(segs)
    profile = comfort_profile(line, 1.5, max_speed=50 / 3.6, start_speed=30 / 3.6)
    t_s = profile.time()
    times = np.arange(0.0, t_s[-1], 1.0)
    st = np.interp(times, t_s, line.s)
    east = np.interp(st, line.s, line.x) + rng.normal(0.0, 1.0, len(st))
    north = np.interp(st, line.s, line.y) + rng.normal(0.0, 1.0, len(st))
    lat0, lon0 = 48.137, 11.575
    tr = Transformer.from_crs(f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +datum=WGS84 +units=m",
                              "EPSG:4326", always_xy=True)
    lon, lat = tr.transform(east, north)
    gpx = gpxpy.gpx.GPX()
    track = gpxpy.gpx.GPXTrack(name="mscosim town drive (synthetic)")
    seg = gpxpy.gpx.GPXTrackSegment()
    t0 = datetime(2026, 1, 1, 9, 0, 0, tzinfo=timezone.utc)
    for la, lo, t in zip(lat, lon, times):
        seg.points.append(gpxpy.gpx.GPXTrackPoint(round(float(la), 7), round(float(lo), 7),
                                                  time=t0 + timedelta(seconds=float(t))))
    track.segments.append(seg)
    gpx.tracks.append(track)
    path.write_text(gpx.to_xml(), encoding="utf-8")


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(2026)
    write_xodr(country_segments(rng), OUT / "country.xodr")
    write_dlc(OUT / "dlc.csv")
    write_gpx(OUT / "town.gpx", rng)
    print(f"wrote {OUT}/country.xodr, dlc.csv, town.gpx")


if __name__ == "__main__":
    main()
