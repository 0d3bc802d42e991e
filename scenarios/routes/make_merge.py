"""Writes scenarios/routes/merge.xodr: a motorway merge, an OpenDRIVE network of our own.

::

    road 1 (main, 200 m) --\\
                            junction 100: road 10 (80 m, main through)  --> road 2 (800 m)
    road 3 (ramp, 150 m) --/              road 11 (100 m, ramp merge)   -/

Road 2 is drawn against the traffic (its reference line starts at the far end), so a route
enters it at its end and drives it backwards, on its positive (left) lanes. It carries a
right-hand curve (100 m spirals, radius 600 m) with 0.04 rad superelevation, a vertical
curve from 3 % to level, a 0.5 m lane offset and an acceleration lane (lane 3) that tapers
out, so a ramp route on it is refused where the lane ends. Run from the repository root:
``python scenarios/routes/make_merge.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

from orchestrator.roads.geometry import CentreLine, clothoid

LANE = 3.75  # m, motorway lane width
SHOULDER = 2.5  # m
RADIUS = 600.0  # m, the curve of road 2 (1.3 m/s2 at 100 km/h)
OUT = Path(__file__).with_name("merge.xodr")


def poly(tag: str, s: float, a: float = 0.0, b: float = 0.0, c: float = 0.0,
         d: float = 0.0, key: str = "s") -> str:
    return f'<{tag} {key}="{s:.6f}" a="{a:.9g}" b="{b:.9g}" c="{c:.9g}" d="{d:.9g}"/>'


def geometry(s: float, line: CentreLine, shape: str) -> str:
    return (f'<geometry s="{s:.6f}" x="{line.x[0]:.6f}" y="{line.y[0]:.6f}" '
            f'hdg="{line.heading[0]:.9f}" length="{line.length:.6f}">{shape}</geometry>')


def lane(lane_id: int, kind: str, widths: list[str], successor: int | None = None) -> str:
    link = f'<link><successor id="{successor}"/></link>' if successor is not None else "<link/>"
    return f'<lane id="{lane_id}" type="{kind}" level="false">{link}{"".join(widths)}</lane>'


def width(s_offset: float, a: float, b: float = 0.0, c: float = 0.0, d: float = 0.0) -> str:
    return poly("width", s_offset, a, b, c, d, key="sOffset")


def section(s: float, left: list[str], right: list[str]) -> str:
    parts = [f'<laneSection s="{s:.6f}">']
    if left:
        parts.append(f"<left>{''.join(left)}</left>")
    parts.append('<center><lane id="0" type="none" level="false"/></center>')
    if right:
        parts.append(f"<right>{''.join(right)}</right>")
    return "".join(parts) + "</laneSection>"


def road(rid: str, name: str, length: float, junction: str, links: str, plan: list[str],
         elevation: list[str], superelevation: list[str], offsets: list[str],
         sections: list[str]) -> str:
    return (f'  <road name="{name}" length="{length:.6f}" id="{rid}" junction="{junction}">\n'
            f"    <link>{links}</link>\n"
            f"    <planView>{''.join(plan)}</planView>\n"
            f"    <elevationProfile>{''.join(elevation)}</elevationProfile>\n"
            f"    <lateralProfile>{''.join(superelevation)}</lateralProfile>\n"
            f"    <lanes>{''.join(offsets)}{''.join(sections)}</lanes>\n  </road>\n")


def smooth_step(a: float, b: float, length: float) -> tuple[float, float, float, float]:
    """Cubic from a to b over ``length`` with zero slope at both ends."""
    return a, 0.0, 3 * (b - a) / length**2, -2 * (b - a) / length**3


def road_2() -> str:
    """800 m drawn from its far end back to the junction (x = 280 m, heading pi)."""
    k = -1.0 / RADIUS  # the right-hand curve, in the driving direction
    pieces = [(150.0, 0.0, 0.0), (100.0, 0.0, k), (300.0, k, k), (100.0, k, 0.0),
              (150.0, 0.0, 0.0)]
    x, y, h, drive = 280.0, 0.0, 0.0, []
    for length, k0, k1 in pieces:  # in the driving direction
        part = clothoid(x, y, h, k0, k1, length, ds=length)
        drive.append((part, k0, k1))
        x, y, h = float(part.x[-1]), float(part.y[-1]), float(part.heading[-1])
    plan, s = [], 0.0
    for part, k0, k1 in reversed(drive):  # the reference line runs against the traffic
        back = part.reversed()
        shape = ("<line/>" if k0 == k1 == 0 else f'<arc curvature="{-k0:.9g}"/>' if k0 == k1
                 else f'<spiral curvStart="{-k1:.9g}" curvEnd="{-k0:.9g}"/>')
        plan.append(geometry(s, back, shape))
        s += part.length
    # Driving: level until u = 500 m from the far end ... reference s = 800 - u.
    elevation = [poly("elevation", 0.0, 12.9), poly("elevation", 500.0, 12.9, 0.0, -5e-5)]
    # Driving bank +0.04 rad on the curve (u = 250-550 m), ramped on the spirals; in the
    # reference direction the road falls to its left, superelevation negative.
    superelevation = [poly("superelevation", 0.0), poly("superelevation", 150.0, 0.0, -4e-4),
                      poly("superelevation", 250.0, -0.04),
                      poly("superelevation", 550.0, -0.04, 4e-4),
                      poly("superelevation", 650.0)]
    offsets = [poly("laneOffset", 0.0, 0.5), poly("laneOffset", 150.0, *smooth_step(0.5, 0.0,
                                                                                     100.0)),
               poly("laneOffset", 250.0)]
    far = section(0.0, [lane(1, "driving", [width(0, LANE)]),
                        lane(2, "driving", [width(0, LANE)])], [])
    near = section(400.0, [lane(1, "driving", [width(0, LANE)]),
                           lane(2, "driving", [width(0, LANE)]),
                           lane(3, "driving", [width(0, *smooth_step(0.0, LANE, 100.0)),
                                               width(100.0, LANE)])], [])
    return road("2", "main out", 800.0, "-1",
                '<successor elementType="junction" elementId="100"/>', plan, elevation,
                superelevation, offsets, [far, near])


def main_roads() -> str:
    r1 = clothoid(0.0, 0.0, 0.0, 0.0, 0.0, 200.0, ds=200.0)
    r10 = clothoid(200.0, 0.0, 0.0, 0.0, 0.0, 80.0, ds=80.0)
    right = [lane(-1, "driving", [width(0, LANE)]), lane(-2, "driving", [width(0, LANE)]),
             lane(-3, "shoulder", [width(0, SHOULDER)])]
    out = road("1", "main in", 200.0, "-1",
               '<successor elementType="junction" elementId="100"/>',
               [geometry(0.0, r1, "<line/>")], [poly("elevation", 0.0, 0.0, 0.03)],
               [poly("superelevation", 0.0)], [poly("laneOffset", 0.0)],
               [section(0.0, [], right)])
    through = [lane(-1, "driving", [width(0, LANE)], successor=1),
               lane(-2, "driving", [width(0, LANE)], successor=2)]
    out += road("10", "main through", 80.0, "100",
                '<predecessor elementType="road" elementId="1" contactPoint="end"/>'
                '<successor elementType="road" elementId="2" contactPoint="end"/>',
                [geometry(0.0, r10, "<line/>")], [poly("elevation", 0.0, 6.0, 0.03)],
                [poly("superelevation", 0.0)], [poly("laneOffset", 0.0)],
                [section(0.0, [], through)])
    return out


def ramp_roads() -> str:
    """The ramp comes in from the right at 0.2 rad and turns onto the motorway (radius 300 m)
    into the acceleration lane 3 of road 2."""
    k, arc_len, line_len = -1.0 / 300.0, 60.0, 40.0
    h0 = -k * arc_len  # 0.2 rad, turning right to heading 0
    # Arc end at (240, 0) heading 0; its start by the circle formulas.
    x0 = 240.0 - (math.sin(0.0) - math.sin(h0)) / k
    y0 = 0.0 + (math.cos(0.0) - math.cos(h0)) / k
    arc = clothoid(x0, y0, h0, k, k, arc_len, ds=arc_len)
    straight = clothoid(240.0, 0.0, 0.0, 0.0, 0.0, line_len, ds=line_len)
    ramp = clothoid(x0 - 150.0 * math.cos(h0), y0 - 150.0 * math.sin(h0), h0, 0.0, 0.0,
                    150.0, ds=150.0)
    out = road("3", "ramp", 150.0, "-1",
               '<successor elementType="junction" elementId="100"/>',
               [geometry(0.0, ramp, "<line/>")], [poly("elevation", 0.0, -1.6, 0.04)],
               [poly("superelevation", 0.0), poly("superelevation", 120.0, 0.0, 1e-3)],
               [poly("laneOffset", 0.0)],
               [section(0.0, [], [lane(-1, "driving", [width(0, LANE)]),
                                  lane(-2, "shoulder", [width(0, SHOULDER)])])])
    merge = 2 * LANE  # the ramp's lane slides out past the two main lanes
    out += road("11", "ramp merge", arc_len + line_len, "100",
                '<predecessor elementType="road" elementId="3" contactPoint="end"/>'
                '<successor elementType="road" elementId="2" contactPoint="end"/>',
                [geometry(0.0, arc, f'<arc curvature="{k:.9g}"/>'),
                 geometry(arc_len, straight, "<line/>")],
                [poly("elevation", 0.0, 4.4, 0.04)],
                [poly("superelevation", 0.0, 0.03), poly("superelevation", 60.0, 0.03, -1.5e-3),
                 poly("superelevation", 80.0)],
                [poly("laneOffset", 0.0, *smooth_step(0.0, -merge, arc_len + line_len))],
                [section(0.0, [], [lane(-1, "driving", [width(0, LANE)], successor=3)])])
    return out


def junction() -> str:
    return ('  <junction name="merge" id="100">\n'
            '    <connection id="0" incomingRoad="1" connectingRoad="10" contactPoint="start">'
            '<laneLink from="-1" to="-1"/><laneLink from="-2" to="-2"/></connection>\n'
            '    <connection id="1" incomingRoad="3" connectingRoad="11" contactPoint="start">'
            '<laneLink from="-1" to="-1"/></connection>\n'
            "  </junction>\n")


def main() -> None:
    text = ('<?xml version="1.0" encoding="UTF-8"?>\n<OpenDRIVE>\n'
            '  <header revMajor="1" revMinor="6" name="mscosim motorway merge" '
            'date="2026-01-01"/>\n'
            + main_roads() + road_2() + ramp_roads() + junction() + "</OpenDRIVE>\n")
    OUT.write_text(text, encoding="utf-8")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
