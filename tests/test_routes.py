"""Route readers against hand-computed geometry, the comfort speed profile against its limits,
and bad route files refused with the place named."""

from __future__ import annotations

import math
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np
import pytest

from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict
from orchestrator.roads.geometry import clothoid
from orchestrator.roads.readers import RouteError, read_csv, read_gpx, read_segments, read_xodr
from orchestrator.roads.speed_policy import comfort_profile, table_profile

R = 100.0  # m, the hand-computed arc of the reader checks


def _arc_core(line, margin: float = 5.0):
    """Curvature away from the ends (a spline's end conditions bend the last few metres)."""
    keep = (line.s > margin) & (line.s < line.length - margin)
    return line.curvature[keep]


def _circle_xy(n: int = 400, turn: float = math.pi):
    th = np.linspace(0.0, turn, n)
    return R * np.sin(th), R * (1 - np.cos(th))


def test_segments_arc_has_curvature_and_end_point_of_the_circle():
    line = read_segments([{"type": "arc", "length": R * math.pi / 2, "radius": R}])
    assert np.allclose(line.curvature, 0.01, rtol=1e-12)
    # A quarter circle left from the origin ends at (R, R) heading 90 deg.
    assert line.x[-1] == pytest.approx(R, abs=1e-9)
    assert line.y[-1] == pytest.approx(R, abs=1e-9)
    assert line.heading[-1] == pytest.approx(math.pi / 2, abs=1e-12)


def test_clothoid_by_fresnel_matches_numerical_integration():
    c = clothoid(3.0, -2.0, 0.4, 0.002, -0.02, 120.0, ds=0.01)
    # Independent: the trapezoidal integral of cos/sin of the analytic heading.
    dx = np.cumsum(np.r_[0, 0.5 * (np.cos(c.heading[1:]) + np.cos(c.heading[:-1])) * 0.01])
    dy = np.cumsum(np.r_[0, 0.5 * (np.sin(c.heading[1:]) + np.sin(c.heading[:-1])) * 0.01])
    assert np.max(np.hypot(c.x - 3.0 - dx, c.y + 2.0 - dy)) < 1e-5
    assert c.curvature[-1] == pytest.approx(-0.02)


def test_csv_circle_gives_its_curvature_within_1_percent(tmp_path):
    x, y = _circle_xy()
    path = tmp_path / "arc.csv"
    np.savetxt(path, np.column_stack([x, y]), delimiter=",", header="x [m],y [m]", comments="")
    line = read_csv(path)
    k = _arc_core(line)
    assert np.max(np.abs(k / 0.01 - 1)) < 0.01
    assert line.length == pytest.approx(R * math.pi, rel=1e-4)


def _xodr(body: str) -> str:
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<OpenDRIVE><header revMajor="1" '
            f'revMinor="6"/>{body}</OpenDRIVE>\n')


def test_xodr_arc_spiral_and_chained_roads(tmp_path):
    # Road 1: a line then a spiral from 0 to 0.01; road 2 (its successor): the 100 m arc.
    sp = clothoid(50.0, 0.0, 0.0, 0.0, 0.01, 30.0, ds=30.0)
    body = f"""
      <road id="2" length="150"><link/><planView>
        <geometry s="0" x="{float(sp.x[-1])!r}" y="{float(sp.y[-1])!r}"
          hdg="{float(sp.heading[-1])!r}"
          length="150"><arc curvature="0.01"/></geometry></planView></road>
      <road id="1" length="80"><link><successor elementType="road" elementId="2"
          contactPoint="start"/></link><planView>
        <geometry s="0" x="0" y="0" hdg="0" length="50"><line/></geometry>
        <geometry s="50" x="50" y="0" hdg="0" length="30">
          <spiral curvStart="0" curvEnd="0.01"/></geometry></planView></road>"""
    path = tmp_path / "r.xodr"
    path.write_text(_xodr(body))
    line = read_xodr(path)
    assert line.length == pytest.approx(230.0, abs=1e-6)
    arc = line.curvature[line.s > 81.0]
    assert np.max(np.abs(arc / 0.01 - 1)) < 0.01
    # Positions continuous across the road link (no jump larger than a grid step).
    assert np.max(np.hypot(np.diff(line.x), np.diff(line.y))) < 1.0 + 1e-6


@pytest.mark.parametrize("shape", [
    f'<poly3 a="0" b="0" c="{1 / (2 * R)}" d="0"/>',
    # The same parabola as paramPoly3 over p in [0, 1]: u = L p, v = (L p)^2 / (2R).
    f'<paramPoly3 aU="0" bU="{R / 10}" cU="0" dU="0" aV="0" bV="0" cV="{(R / 10) ** 2 / (2 * R)}"'
    ' dV="0" pRange="normalized"/>',
])
def test_xodr_poly3_and_param_poly3_parabola(tmp_path, shape):
    # v = u^2 / (2R) osculates the 100 m circle at u = 0; over u = 0..R/10 its curvature
    # (1/R) / (1 + (u/R)^2)^1.5 stays within 1.5 % of 0.01.
    length = R / 10 * (1 + 0.5 * 0.01 / 3)  # arc length of the parabola to u = R/10, to 1e-5
    body = (f'<road id="1" length="{length}"><planView><geometry s="0" x="0" y="0" hdg="0" '
            f'length="{length}">{shape}</geometry></planView></road>')
    path = tmp_path / "p.xodr"
    path.write_text(_xodr(body))
    line = read_xodr(path, ds=0.5)
    assert np.max(np.abs(line.curvature / 0.01 - 1)) < 0.015
    assert line.curvature[0] == pytest.approx(0.01, rel=1e-6)
    assert line.x[-1] == pytest.approx(R / 10, abs=2e-3)
    assert line.y[-1] == pytest.approx((R / 10) ** 2 / (2 * R), abs=2e-3)


@pytest.mark.parametrize(("element", "named"), [
    ('<geometry s="0" x="0" y="0" hdg="0" length="10"><bezier/></geometry>', "<bezier>"),
    ('<geometry s="0" x="0" y="0" hdg="0" length="10"><arc/></geometry>', "curvature"),
])
def test_xodr_unsupported_or_broken_element_is_named(tmp_path, element, named):
    path = tmp_path / "bad.xodr"
    path.write_text(_xodr(f'<road id="7" length="10"><planView>{element}</planView></road>'))
    with pytest.raises(RouteError, match="road 7") as err:
        read_xodr(path)
    assert named in str(err.value)


def test_xodr_junction_link_is_refused(tmp_path):
    road = ('<road id="{i}" length="10"><link><successor elementType="junction" '
            'elementId="9"/></link><planView><geometry s="0" x="0" y="0" hdg="0" '
            'length="10"><line/></geometry></planView></road>')
    path = tmp_path / "j.xodr"
    path.write_text(_xodr(road.format(i=1) + road.format(i=2)))
    with pytest.raises(RouteError, match="junction"):
        read_xodr(path)


def _write_gpx(path: Path, radius: float, speed: float, noise: float, seed: int = 1) -> None:
    import gpxpy.gpx
    from pyproj import Transformer

    t = np.arange(0.0, radius * math.pi / speed, 1.0)
    th = speed * t / radius
    rng = np.random.default_rng(seed)
    east = radius * np.sin(th) + rng.normal(0, noise, len(t))
    north = radius * (1 - np.cos(th)) + rng.normal(0, noise, len(t))
    tr = Transformer.from_crs("+proj=aeqd +lat_0=52.0 +lon_0=5.0 +datum=WGS84 +units=m",
                              "EPSG:4326", always_xy=True)
    lon, lat = tr.transform(east, north)
    gpx = gpxpy.gpx.GPX()
    trk, seg = gpxpy.gpx.GPXTrack(), gpxpy.gpx.GPXTrackSegment()
    t0 = datetime(2026, 1, 1, tzinfo=timezone.utc)
    for la, lo, ti in zip(lat, lon, t):
        seg.points.append(gpxpy.gpx.GPXTrackPoint(float(la), float(lo),
                                                  time=t0 + timedelta(seconds=float(ti))))
    trk.segments.append(seg)
    gpx.tracks.append(trk)
    path.write_text(gpx.to_xml())


def test_gpx_circle_gives_curvature_and_speed(tmp_path):
    path = tmp_path / "c.gpx"
    _write_gpx(path, R, 10.0, noise=0.0)
    track = read_gpx(path, smooth=0.0)
    assert np.max(np.abs(_arc_core(track.line, 10.0) / 0.01 - 1)) < 0.01
    core = (track.speed_s > 20) & (track.speed_s < track.line.length - 20)
    assert np.allclose(track.speed[core], 10.0, rtol=0.01)


def test_gpx_noisy_circle_is_smoothed_to_its_curvature(tmp_path):
    path = tmp_path / "n.gpx"
    _write_gpx(path, R, 10.0, noise=1.0)
    line = read_gpx(path).line
    k = _arc_core(line, 30.0)
    assert abs(np.median(k) / 0.01 - 1) < 0.05   # the radius recovered to 5 %
    assert np.max(np.abs(k - 0.01)) < 0.005     # no wiggle of less than 200 m radius


def test_comfort_profile_keeps_every_limit():
    line = read_segments([
        {"type": "straight", "length": 200.0},
        {"type": "clothoid", "length": 30.0, "from_radius": 0, "to_radius": 40.0},
        {"type": "arc", "length": 40.0, "radius": 40.0},
        {"type": "clothoid", "length": 30.0, "from_radius": 40.0, "to_radius": 0},
        {"type": "straight", "length": 300.0},
        {"type": "arc", "length": 100.0, "radius": -150.0},
        {"type": "straight", "length": 200.0}])
    for lat in (1.5, 3.0):
        p = comfort_profile(line, lat, start_speed=20.0, stops=(500.0,))
        ay = p.speed**2 * np.abs(line.curvature)
        assert ay.max() <= lat * (1 + 1e-6)
        # Longitudinal acceleration and jerk in time, constant acceleration per interval.
        v, s = p.speed, p.s
        a = (v[1:] ** 2 - v[:-1] ** 2) / (2 * np.diff(s))
        t = p.time()
        t_mid = 0.5 * (t[1:] + t[:-1])
        jerk = np.diff(a) / np.diff(t_mid)
        assert a.min() >= -3.5 - 1e-6 and a.max() <= 2.0 + 1e-6
        assert np.abs(jerk).max() <= 2.5 * 1.02  # grid interpolation: within 2 %
        assert v[int(round(500.0 / np.diff(s).mean()))] <= 5 / 3.6 + 1e-6
        assert v[0] == pytest.approx(20.0)
    # The sporty driver is faster everywhere it can be and reaches the end sooner.
    cautious, sporty = comfort_profile(line, 1.5), comfort_profile(line, 3.0)
    assert sporty.travel_time() < cautious.travel_time()
    assert np.all(sporty.speed >= cautious.speed - 1e-6)


def test_speed_table_against_time_becomes_distance():
    line = read_segments([{"type": "straight", "length": 500.0}])
    p = table_profile(line, "time", np.array([0.0, 10.0, 40.0]), np.array([10.0, 20.0, 20.0]))
    # 10 s ramp 10 -> 20 m/s covers 150 m: the speed there is 20 m/s, at 75 m mid-ramp.
    assert np.interp(150.0, p.s, p.speed) == pytest.approx(20.0, rel=1e-3)
    assert np.interp(75.0, p.s, p.speed) == pytest.approx(15.0, rel=1e-3)


@pytest.mark.parametrize(("segments", "named"), [
    ([{"type": "arc", "length": 10.0}], "segment 1 (arc)"),
    ([{"type": "straight", "length": 10.0}, {"type": "spiral", "length": 5}], "segment 2"),
    ([{"type": "straight", "length": -1.0}], "length must be > 0"),
])
def test_bad_segments_are_refused_naming_the_segment(segments, named):
    with pytest.raises(RouteError, match=named.replace("(", r"\(").replace(")", r"\)")):
        read_segments(segments)


def test_bad_csv_row_is_named(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("x,y\n0,0\n1,0\n2,zero\n3,0\n4,0\n")
    with pytest.raises(RouteError, match="row 4"):
        read_csv(path)


def test_scenario_route_errors_are_user_errors(tmp_path):
    base = {"name": "r", "route": {"source": "segments", "speed": "constant", "speed_kmh": 30.0,
                                   "segments": [{"type": "straight", "length": 100.0}]}}
    s = from_dict(base)
    assert s.duration == pytest.approx(12.0)          # travel time of 100 m at 30 km/h
    assert s.vehicle["initial_speed"] == pytest.approx(30 / 3.6)
    with pytest.raises(UserError, match="exclude each other"):
        from_dict({**base, "steering": {"kind": "sine"}})
    with pytest.raises(UserError, match=r"\[route\] source"):
        from_dict({**base, "route": {**base["route"], "source": "kml"}})
    with pytest.raises(UserError, match="does not exist"):
        from_dict({**base, "route": {"source": "xodr", "file": str(tmp_path / "no.xodr")}})
    with pytest.raises(UserError, match="reaction_delay"):
        from_dict({**base, "route": {**base["route"],
                                     "driver": {"parameters": {"reaction_delay": 5.0}}}})


def test_route_plots_are_written_for_a_route_ride(tmp_path):
    import pandas as pd

    from orchestrator.analysis import plots

    t = np.linspace(0.0, 10.0, 101)
    df = pd.DataFrame({"time": t, "x": 10 * t, "y": 0.1 * t**2, "lat_acc": 0.2 + 0 * t,
                       "speed": 10 + 0 * t, "station": 10 * t, "speed_target": 10 + 0 * t})
    paths = plots.plot_route(df, tmp_path, "test")
    assert [p.name for p in paths] == ["route.png", "speed.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
