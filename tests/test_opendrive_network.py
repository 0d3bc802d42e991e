"""OpenDRIVE networks: lanes, roads driven backwards, junctions, elevation and superelevation
against hand-computed geometry; every refusal names the road, the station and the fix."""

from __future__ import annotations

import math
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np
import pytest

from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict
from orchestrator.roads.geometry import CentreLine, clothoid
from orchestrator.roads.opendrive import read_network
from orchestrator.roads.readers import RouteError, read_gpx, read_segments, read_xodr

ROUTES = Path(__file__).resolve().parent.parent / "scenarios" / "routes"
R = 100.0  # m, radius of the arc roads


def _xodr(tmp_path: Path, body: str, name: str = "n.xodr") -> Path:
    path = tmp_path / name
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n<OpenDRIVE><header revMajor="1" '
                    f'revMinor="6"/>{body}</OpenDRIVE>\n')
    return path


def _lanes(right: str = "", left: str = "", offset: str = "", s: float = 0.0) -> str:
    return (f"<lanes>{offset}<laneSection s=\"{s}\"><left>{left}</left><center><lane id=\"0\" "
            f"type=\"none\"/></center><right>{right}</right></laneSection></lanes>")


def _lane(lane_id: int, a: float, b: float = 0.0, c: float = 0.0, d: float = 0.0,
          kind: str = "driving") -> str:
    return (f'<lane id="{lane_id}" type="{kind}"><width sOffset="0" a="{a}" b="{b}" c="{c}" '
            f'd="{d}"/></lane>')


def _road(rid: str, plan: str, length: float, links: str = "", extra: str = "",
          junction: str = "-1") -> str:
    return (f'<road id="{rid}" length="{length}" junction="{junction}"><link>{links}</link>'
            f"<planView>{plan}</planView>{extra}</road>")


def _line(x: float, y: float, hdg: float, length: float, s: float = 0.0) -> str:
    return f'<geometry s="{s}" x="{x}" y="{y}" hdg="{hdg}" length="{length}"><line/></geometry>'


def _arc(x: float, y: float, hdg: float, length: float, k: float, s: float = 0.0) -> str:
    return (f'<geometry s="{s}" x="{x}" y="{y}" hdg="{hdg}" length="{length}"><arc '
            f'curvature="{k}"/></geometry>')


# -- lanes ------------------------------------------------------------------------------------

def test_straight_road_lane_is_at_the_exact_lateral_offset(tmp_path):
    lanes = _lanes(_lane(-1, 3.0) + _lane(-2, 3.5),
                   offset='<laneOffset s="0" a="0.4" b="0" c="0" d="0"/>')
    path = _xodr(tmp_path, _road("1", _line(0, 0, 0, 100), 100, extra=lanes))
    line = read_xodr(path, lane=-2)
    # Reference + laneOffset - lane -1's width - half of lane -2's: 0.4 - 3.0 - 1.75.
    assert np.allclose(line.y, -4.35, atol=1e-12)
    assert np.allclose(line.heading, 0.0, atol=1e-12)
    assert np.allclose(line.curvature, 0.0, atol=1e-12)
    assert line.length == pytest.approx(100.0)


def test_lane_offset_polynomial_is_followed_with_heading_and_curvature(tmp_path):
    # t(s) = 0.5 - 1.875 + 1e-4 s^2 for s < 50, a second record from s = 50.
    offset = ('<laneOffset s="0" a="0.5" b="0" c="1e-4" d="0"/>'
              '<laneOffset s="50" a="0.75" b="0.01" c="0" d="0"/>')
    path = _xodr(tmp_path, _road("1", _line(0, 0, 0, 100), 100,
                                 extra=_lanes(_lane(-1, 3.75), offset=offset)))
    line = read_network(path, ds=0.5, lane=-1).line
    x = line.x
    t = np.where(x < 50, 0.5 + 1e-4 * x**2, 0.75 + 0.01 * (x - 50)) - 1.875
    assert np.allclose(line.y, t, atol=1e-9)
    slope = np.where(x < 50, 2e-4 * x, 0.01)
    assert np.allclose(line.heading, np.arctan(slope), atol=1e-9)
    # Curvature of y = t(x): t'' / (1 + t'^2)^1.5 on the parabola, 0 on the line.
    core = x < 49
    assert np.allclose(line.curvature[core], 2e-4 / (1 + slope[core] ** 2) ** 1.5, rtol=1e-6)
    assert np.allclose(line.curvature[x > 51], 0.0, atol=1e-12)


@pytest.mark.parametrize(("lane", "radius"), [(-1, R + 1.75), (1, R - 1.5), (-2, R + 3.5 + 1.5)])
def test_arc_lane_centre_has_curvature_of_its_own_radius(tmp_path, lane, radius):
    lanes = _lanes(_lane(-1, 3.5) + _lane(-2, 3.0), _lane(1, 3.0))
    path = _xodr(tmp_path, _road("1", _arc(0, 0, 0, 100, 1 / R), 100, extra=lanes))
    line = read_xodr(path, lane=lane)
    assert np.allclose(line.curvature, 1 / radius, rtol=1e-9)
    # Every point at that radius from the arc's centre (0, R).
    assert np.allclose(np.hypot(line.x, line.y - R), radius, atol=1e-9)
    assert line.length == pytest.approx(100 * radius / R, rel=1e-6)


def test_lane_missing_in_a_section_is_refused_naming_road_s_and_ids(tmp_path):
    lanes = ('<lanes><laneSection s="0"><right>' + _lane(-1, 3.5) + _lane(-2, 3.5)
             + '</right></laneSection><laneSection s="60"><right>' + _lane(-1, 3.5)
             + "</right></laneSection></lanes>")
    path = _xodr(tmp_path, _road("7", _line(0, 0, 0, 100), 100, extra=lanes))
    with pytest.raises(RouteError, match=r"road 7 <laneSection s=60>: has no lane -2 "
                                         r"\(lanes there: -1\)"):
        read_xodr(path, lane=-2)
    assert read_xodr(path, lane=-1).length == pytest.approx(100.0)


def test_default_lane_is_the_first_driving_lane_on_the_right(tmp_path):
    lanes = _lanes(_lane(-1, 2.0, kind="shoulder") + _lane(-2, 3.5), _lane(1, 3.5))
    path = _xodr(tmp_path, _road("1", _line(0, 0, 0, 50), 50, extra=lanes))
    route = read_network(path)
    assert route.lane == -2 and route.lane_default
    assert "default" in route.describe()
    assert np.allclose(route.line.y, -3.75)
    # lane = 0: the reference line, as before lanes were read.
    assert np.allclose(read_xodr(path, lane=0).y, 0.0)


def test_road_without_lanes_is_driven_on_its_reference_line(tmp_path):
    path = _xodr(tmp_path, _road("1", _line(0, 0, 0, 50), 50))
    route = read_network(path)
    assert route.lane == 0 and np.allclose(route.line.y, 0.0)
    with pytest.raises(RouteError, match="has no <lanes><laneSection>.*lane = 0"):
        read_xodr(path, lane=-1)


def test_lane_beyond_the_curve_centre_is_refused(tmp_path):
    lanes = _lanes(left=_lane(1, 30.0))
    path = _xodr(tmp_path, _road("3", _arc(0, 0, 0, 20, 1 / 10.0), 20, extra=lanes))
    with pytest.raises(RouteError, match=r"road 3: lane 1 lies 15.00 m .* radius 10.00 m"):
        read_xodr(path, lane=1)


# -- elevation and superelevation -------------------------------------------------------------

def test_elevation_gives_grade_and_superelevation_is_bank(tmp_path):
    profiles = ('<elevationProfile><elevation s="0" a="1" b="0.02" c="1e-4" d="0"/>'
                '</elevationProfile><lateralProfile><superelevation s="0" a="0.01" '
                'b="2e-4" c="0" d="0"/><superelevation s="50" a="0.03" b="0" c="0" d="0"/>'
                "</lateralProfile>")
    path = _xodr(tmp_path, _road("1", _line(0, 0, 0, 100), 100, extra=profiles))
    line = read_xodr(path, lane=0)
    assert np.allclose(line.grade, np.arctan(0.02 + 2e-4 * line.s), atol=1e-12)
    assert np.allclose(line.bank, np.where(line.s < 50, 0.01 + 2e-4 * line.s, 0.03),
                       atol=1e-12)


def _profiles_road(rid: str, forward: bool, links: str) -> str:
    """Road B of the reverse test: 60 m arc (left, R) + 40 m line, lane 1.5 + 0.01 s wide,
    elevation and superelevation; drawn in the driving direction or against it."""
    arc = clothoid(100.0, 0.0, 0.0, 1 / R, 1 / R, 60.0, ds=60.0)
    end = clothoid(float(arc.x[-1]), float(arc.y[-1]), float(arc.heading[-1]), 0, 0, 40.0, 40.0)
    if forward:
        plan = (_arc(100, 0, 0, 60, 1 / R) + _line(float(end.x[0]), float(end.y[0]),
                                                   float(end.heading[0]), 40, s=60))
        lanes = _lanes(_lane(-1, 3.0, 0.01))
        z = '<elevation s="0" a="2" b="0.05" c="-2e-4" d="0"/>'
        bank = '<superelevation s="0" a="-0.02" b="3e-4" c="0" d="0"/>'
    else:  # the same road seen from its far end: s' = 100 - s
        plan = (_line(float(end.x[-1]), float(end.y[-1]), float(end.heading[-1]) + math.pi, 40)
                + _arc(float(arc.x[-1]), float(arc.y[-1]), float(arc.heading[-1]) + math.pi,
                       60, -1 / R, s=40))
        lanes = _lanes(left=_lane(1, 4.0, -0.01))  # 3 + 0.01 (100 - s')
        # z(s') = 2 + 0.05 (100 - s') - 2e-4 (100 - s')^2, bank(s') = -(-0.02 + 3e-4 (100-s')).
        z = '<elevation s="0" a="5" b="-0.01" c="-2e-4" d="0"/>'
        bank = '<superelevation s="0" a="-0.01" b="3e-4" c="0" d="0"/>'
    extra = (f"<elevationProfile>{z}</elevationProfile><lateralProfile>{bank}</lateralProfile>"
             + lanes)
    return _road(rid, plan, 100, links=links, extra=extra)


def test_road_driven_backwards_equals_the_same_road_drawn_forwards(tmp_path):
    first = _road("1", _line(0, 0, 0, 100), 100, extra=_lanes(_lane(-1, 3.0)) +
                  '<elevationProfile><elevation s="0" a="-3" b="0.05" c="0" d="0"/>'
                  "</elevationProfile>")
    fwd = _xodr(tmp_path, first.replace("<link></link>", '<link><successor elementType="road" '
                'elementId="2" contactPoint="start"/></link>') + _profiles_road(
                    "2", True, '<predecessor elementType="road" elementId="1" '
                    'contactPoint="end"/>'), "fwd.xodr")
    back = _xodr(tmp_path, first.replace("<link></link>", '<link><successor elementType="road" '
                 'elementId="2" contactPoint="end"/></link>') + _profiles_road(
                     "2", False, '<successor elementType="road" elementId="1" '
                     'contactPoint="end"/>'), "back.xodr")
    a = read_network(fwd, ds=0.5, roads=["1", "2"], lane=-1)
    b = read_network(back, ds=0.5, roads=["1", "2"], lane=-1)
    assert [str(leg) for leg in b.legs] == ["1 lane -1", "2 (backwards) lane 1"]
    # The lane's arc length integrates |P'| by trapezoids: at the arc's end (a curvature step)
    # the sample there takes the curvature of one side or the other, ds kappa t / 2 = 9 mm.
    assert a.line.length == pytest.approx(b.line.length, abs=0.01)
    assert np.allclose(a.line.s, b.line.s, atol=0.01)
    away = np.abs(a.line.s - 160.0) > 2.0  # the samples beside the curvature step
    for name in ("x", "y", "heading", "curvature", "grade", "bank"):
        assert np.allclose(getattr(a.line, name)[away], getattr(b.line, name)[away],
                           atol=1e-6), name
    # Bank on road 2 is the superelevation as driven: -0.02 + 3e-4 s, up to +0.01 rad.
    assert a.line.bank[-1] == pytest.approx(0.01, abs=1e-9)
    assert a.line.grade[-1] == pytest.approx(math.atan(0.05 - 4e-4 * 100), abs=1e-6)


def test_centre_line_reversed_swaps_every_sign():
    line = read_segments([{"type": "arc", "length": 50.0, "radius": 40.0}])
    line = CentreLine(line.s, line.x, line.y, line.heading, line.curvature,
                      np.full_like(line.s, 0.03), np.linspace(0, 0.02, len(line.s)))
    back = line.reversed()
    assert np.allclose(back.x, line.x[::-1]) and np.allclose(back.curvature, -0.025)
    assert np.allclose(back.heading, line.heading[::-1] + math.pi)
    assert np.allclose(back.grade, -0.03) and back.bank[0] == pytest.approx(-0.02)
    assert np.allclose(back.reversed().x, line.x)


def test_centre_line_grade_and_bank_default_to_zero_and_are_carried():
    line = clothoid(0, 0, 0, 0, 0, 10.0)
    assert np.array_equal(line.grade, np.zeros(11)) and np.array_equal(line.bank, np.zeros(11))
    tilted = CentreLine(line.s, line.x, line.y, line.heading, line.curvature,
                        np.full(11, 0.05), np.full(11, -0.01))
    joined = tilted.concatenated(line).anchored().resampled(0.5)
    assert len(joined.grade) == len(joined.s) == 41
    assert joined.grade[0] == pytest.approx(0.05) and joined.grade[-1] == 0.0
    assert joined.bank[5] == pytest.approx(-0.01)
    with pytest.raises(ValueError, match="grade has 3 samples"):
        CentreLine(line.s, line.x, line.y, line.heading, line.curvature, np.zeros(3))


# -- joining roads ----------------------------------------------------------------------------

def _two_roads(tmp_path, x2: float = 100.0, hdg2: float = 0.0) -> Path:
    return _xodr(tmp_path, _road("1", _line(0, 0, 0, 100), 100,
                                 links='<successor elementType="road" elementId="2" '
                                       'contactPoint="start"/>')
                 + _road("2", _line(x2, 0, hdg2, 50), 50))


def test_gap_between_roads_is_refused_naming_both_and_the_distance(tmp_path):
    with pytest.raises(RouteError, match=r"road 1 lane 0 ends 2.00 m and \+0.000 rad away "
                                         r"from where road 2 lane 0 starts"):
        read_xodr(_two_roads(tmp_path, x2=102.0), roads=["1", "2"])
    with pytest.raises(RouteError, match=r"0.30 m and \+0.200 rad .*\(limits 0.5 m, 0.1 rad\)"):
        read_xodr(_two_roads(tmp_path, x2=100.3, hdg2=0.2), roads=["1", "2"])
    assert read_xodr(_two_roads(tmp_path, x2=100.3), roads=["1", "2"]).length == \
        pytest.approx(150.0)


def test_roads_in_the_wrong_order_are_refused_naming_both(tmp_path):
    path = _xodr(tmp_path, _road("1", _line(0, 0, 0, 100), 100,
                                 links='<successor elementType="road" elementId="2" '
                                       'contactPoint="start"/>')
                 + _road("2", _line(100, 0, 0, 50), 50,
                         links='<predecessor elementType="road" elementId="1" '
                               'contactPoint="end"/><successor elementType="road" '
                               'elementId="3" contactPoint="start"/>')
                 + _road("3", _line(150, 0, 0, 50), 50))
    with pytest.raises(RouteError, match=r"roads 1 and 3 do not touch .* 50.0 m apart"):
        read_xodr(path, roads=["1", "3", "2"])
    with pytest.raises(RouteError, match="road 2 is entered at its start and would have to be "
                                         "left at its start too to reach road 1"):
        read_xodr(path, roads=["1", "2", "1"])
    with pytest.raises(RouteError, match=r"names road '9', .* its roads are 1, 2, 3"):
        read_xodr(path, roads=["1", "9"])
    assert read_xodr(path, roads=["1", "2", "3"]).length == pytest.approx(200.0)
    assert read_xodr(path).length == pytest.approx(200.0)  # the successor chain


def _junction_network(tmp_path, second_link: str = "-1") -> Path:
    """Road 1 into junction 5, two connecting roads 10 (straight) and 11 (lane -2 only) into
    road 2."""
    lanes = _lanes(_lane(-1, 3.5) + _lane(-2, 3.5))
    conn = ('<junction id="5"><connection id="0" incomingRoad="1" connectingRoad="10" '
            'contactPoint="start"><laneLink from="-1" to="-1"/><laneLink from="-2" to="-2"/>'
            '</connection><connection id="1" incomingRoad="1" connectingRoad="11" '
            f'contactPoint="start"><laneLink from="{second_link}" to="{second_link}"/>'
            "</connection></junction>")
    inner = ('<predecessor elementType="road" elementId="1" contactPoint="end"/>'
             '<successor elementType="road" elementId="2" contactPoint="start"/>')
    return _xodr(tmp_path, _road("1", _line(0, 0, 0, 100), 100, extra=lanes,
                                 links='<successor elementType="junction" elementId="5"/>')
                 + _road("10", _line(100, 0, 0, 20), 20, inner, lanes, junction="5")
                 + _road("11", _line(100, 0, 0, 20), 20, inner, lanes, junction="5")
                 + _road("2", _line(120, 0, 0, 80), 80, extra=lanes,
                         links='<predecessor elementType="junction" elementId="5"/>')
                 + conn)


def test_connecting_road_is_inserted_when_exactly_one_fits_the_lane(tmp_path):
    path = _junction_network(tmp_path, second_link="-2")
    route = read_network(path, roads=["1", "2"], lane=-1)
    assert [leg.road for leg in route.legs] == ["1", "10", "2"]
    assert route.line.length == pytest.approx(200.0) and np.allclose(route.line.y, -1.75)
    with pytest.raises(RouteError, match=r"several connecting roads \(10, 11\).*\"1\", \"10\", "
                                         r"\"2\""):
        read_xodr(path, roads=["1", "2"], lane=-2)
    assert read_xodr(path, roads=["1", "11", "2"], lane=-2).length == pytest.approx(200.0)
    with pytest.raises(RouteError, match=r"junction 5 <connection id=1> from road 1 into road "
                                         r"11 has no <laneLink from=\"-1\"> \(lanes linked: "
                                         r"-2\)"):
        read_xodr(path, roads=["1", "11", "2"], lane=-1)


def test_network_with_a_junction_needs_roads_naming_ids(tmp_path):
    path = _junction_network(tmp_path)
    with pytest.raises(RouteError, match=r"junctions 5; choose the roads to drive with \[route\] "
                                         r"roads .*road ids: 1, 2, 10, 11; junctions: 5"):
        read_xodr(path)


# -- the shipped networks ---------------------------------------------------------------------

def test_merge_network_through_its_junction_onto_a_road_drawn_backwards():
    route = read_network(ROUTES / "merge.xodr", roads=["1", "2"], lane=-1)
    assert [str(leg) for leg in route.legs] == ["1 lane -1", "10 lane -1",
                                                "2 (backwards) lane 1"]
    line = route.line
    assert line.length == pytest.approx(1078.7, abs=0.1)
    assert line.grade.max() == pytest.approx(math.atan(0.03), abs=1e-6)
    assert line.bank.max() == pytest.approx(0.04, abs=1e-12) and line.bank.min() > -1e-12
    # The right-hand curve of radius 600 m, the lane 1.875 m (+ 0.5 m offset) inside it.
    arc = line.curvature[(line.s > 600) & (line.s < 800)]
    assert np.allclose(arc, -1 / (600 - 1.875), rtol=1e-6)
    assert np.max(np.hypot(np.diff(line.x), np.diff(line.y))) < 1.0 + 1e-6
    # The ramp's lane becomes the acceleration lane 3, which tapers out on road 2.
    with pytest.raises(RouteError, match=r"road 2 <laneSection s=0>: has no lane 3 \(lanes "
                                         r"there: 1, 2\)"):
        read_xodr(ROUTES / "merge.xodr", roads=["3", "2"], lane=-1)
    ramp = read_network(ROUTES / "merge.xodr", roads=["3", "11"])
    assert ramp.line.bank.max() == pytest.approx(0.03) and ramp.line.y[-1] == pytest.approx(
        -9.375, abs=1e-9)


def test_esmini_fabriksgatan_is_read_through_its_junction():
    path = ROUTES / "fabriksgatan.xodr"
    ahead = read_network(path, roads=["2", "0"])
    assert [str(leg) for leg in ahead.legs] == ["2 lane -1", "14 lane -1", "0 lane -1"]
    assert ahead.line.length == pytest.approx(413.1, abs=0.1)
    back = read_network(path, roads=["0", "2"])
    assert [str(leg) for leg in back.legs] == ["0 (backwards) lane 1", "9 lane -1",
                                               "2 (backwards) lane 1"]
    assert back.line.length == pytest.approx(413.5, abs=0.1)
    with pytest.raises(RouteError, match="road ids: 0, 1, 2, 3, 5, 6"):
        read_xodr(path)


# -- GPX elevation ----------------------------------------------------------------------------

def test_gpx_elevation_is_smoothed_into_grade(tmp_path):
    import gpxpy.gpx
    from pyproj import Transformer

    east = np.arange(0.0, 2000.0, 10.0)
    rng = np.random.default_rng(3)
    ele = 100 + 0.04 * east + rng.normal(0, 5.0, len(east))  # 4 %, +-5 m phone heights
    tr = Transformer.from_crs("+proj=aeqd +lat_0=52.0 +lon_0=5.0 +datum=WGS84 +units=m",
                              "EPSG:4326", always_xy=True)
    lon, lat = tr.transform(east, 0 * east)
    gpx = gpxpy.gpx.GPX()
    trk, seg = gpxpy.gpx.GPXTrack(), gpxpy.gpx.GPXTrackSegment()
    t0 = datetime(2026, 1, 1, tzinfo=timezone.utc)
    for i, (la, lo, z) in enumerate(zip(lat, lon, ele)):
        seg.points.append(gpxpy.gpx.GPXTrackPoint(float(la), float(lo), elevation=float(z),
                                                  time=t0 + timedelta(seconds=i)))
    trk.segments.append(seg)
    gpx.tracks.append(trk)
    path = tmp_path / "hill.gpx"
    path.write_text(gpx.to_xml())
    line = read_gpx(path).line
    core = (line.s > 200) & (line.s < line.length - 200)
    err = line.grade[core] - math.atan(0.04)
    assert abs(np.median(err)) < 0.003 and np.sqrt(np.mean(err**2)) < 0.015
    # Without heights: flat.
    for p in seg.points:
        p.elevation = None
    path.write_text(gpx.to_xml())
    assert np.array_equal(read_gpx(path).line.grade, np.zeros_like(read_gpx(path).line.s))


# -- the scenario keys ------------------------------------------------------------------------

def _scenario(route: dict) -> dict:
    return {"name": "net", "route": {"speed": "constant", "speed_kmh": 50.0, **route}}


@pytest.mark.parametrize(("route", "named"), [
    ({"roads": "1"}, r"\[route\] roads = '1' must be a non-empty list of OpenDRIVE road ids"),
    ({"roads": [1, 2]}, "roads = \\[1, 2\\] must be a non-empty list"),
    ({"lane": -1.0}, r"\[route\] lane = -1.0 must be an OpenDRIVE lane id"),
    ({"lane": True}, "lane = True must be"),
    ({"roads": ["1", "9"]}, r"net.toml: \[route\] .*names road '9', .* its roads are 1, 2, 3, "
                            "10, 11"),
    ({"roads": ["3", "2"]}, r"net.toml: \[route\] .*has no lane 3"),
])
def test_bad_roads_and_lane_are_user_errors(route, named):
    with pytest.raises(UserError, match=named):
        from_dict(_scenario({"source": "xodr", "file": str(ROUTES / "merge.xodr"), **route}),
                  "net.toml")


def test_roads_and_lane_are_refused_for_other_sources():
    with pytest.raises(UserError, match=r"\[route\] lane is an OpenDRIVE key .*'segments' route"):
        from_dict(_scenario({"source": "segments", "lane": -1,
                             "segments": [{"type": "straight", "length": 100.0}]}))


def test_merge_scenario_loads_with_its_lane_grade_and_bank():
    from orchestrator.inputs.scenario import load

    s = load(ROUTES.parent / "merge-network.toml")
    assert s.route.length == pytest.approx(1078.7, abs=0.2)
    assert "roads 1 > 10 > 2(rev), lane -1" in s.route.description
    header = s.route.table.splitlines()[0]
    assert "grade" in header and "bank" in header
