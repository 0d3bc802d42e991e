"""ASAM OpenDRIVE road networks read into one driven line (xml.etree).

A route is a list of roads driven in order (``[route] roads``), joined by road links
(``<link><predecessor|successor>``) or junction connections (``<junction><connection>``), each
road driven forwards (entered at its start) or backwards (entered at its end), and one lane
followed through them (``[route] lane``, the OpenDRIVE lane id in the driving direction on the
first road). The line is that lane's centre: the road's reference line (plan view) moved
sideways by the ``<laneOffset>`` and the widths of the lanes in between, with the grade of the
``<elevationProfile>`` and the bank of the ``<lateralProfile>``. A bad file or route raises
:class:`RouteError` naming the element, the road, the station s (m) and the fix.

Sign conventions (rad): heading from the x axis, left positive; curvature left positive;
grade = atan(dz/ds), positive uphill in the driving direction; bank = the OpenDRIVE
superelevation, positive when the road falls to the right of the driving direction (the
vehicle's ISO 8855 roll sign, right side down; it balances right-hand turns). A road driven
backwards has its positions reversed, heading + pi and curvature, grade and bank negated; its
lanes swap sides, so the lane driven there has a positive id.
"""

from __future__ import annotations

import logging
import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import RouteError
from .geometry import DEFAULT_DS, Array, CentreLine, clothoid

LOG = logging.getLogger(__name__)

#: Largest gap (m) and heading step (rad) between the end of one road and the start of the
#: next, as driven (lane centres): OpenDRIVE joins roads exactly; 0.5 m is a tenth of a car
#: width, which the driver takes up without a visible swerve, and 0.1 rad (5.7 deg) is a
#: kink it rounds within its look-ahead. Anything larger is a wrong order or a broken file.
GAP_TOLERANCE = 0.5
HEADING_TOLERANCE = 0.1

_XODR_KINDS = ("line", "arc", "spiral", "poly3", "paramPoly3")
_ENDS = ("start", "end")


def _other(end: str) -> str:
    return "end" if end == "start" else "start"


# -- plan view --------------------------------------------------------------------------------

def _attr(el: ET.Element, name: str, where: str) -> float:
    value = el.get(name)
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise RouteError(f"{where}: attribute {name}={value!r} is missing or not a "
                         "number") from None
    if not math.isfinite(number):
        raise RouteError(f"{where}: attribute {name}={value!r} is not finite")
    return number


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


def _plan_view(road: ET.Element, where: str, ds: float) -> CentreLine:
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


# -- profiles and lanes -----------------------------------------------------------------------

@dataclass(frozen=True)
class Poly:
    """One cubic record, value a + b u + c u^2 + d u^3 with u = s - start (m)."""

    start: float
    a: float
    b: float
    c: float
    d: float


def _records(elements: Sequence[ET.Element], where: str, key: str = "s") -> tuple[Poly, ...]:
    out = []
    for el in elements:
        here = f"{where} <{el.tag} {key}={el.get(key)!r}>"
        out.append(Poly(_attr(el, key, here), *(_attr(el, k, here) for k in "abcd")))
    out.sort(key=lambda p: p.start)
    return tuple(out)


def piecewise(records: Sequence[Poly], s: Array, order: int = 0) -> Array:
    """Value (order 0) or derivative (1, 2) in s of the record in effect at each station: the
    last one starting at or before it (the first one before its start); 0 without records."""
    s = np.asarray(s, float)
    if not records:
        return np.zeros_like(s)
    starts = np.array([p.start for p in records])
    i = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(records) - 1)
    a, b, c, d = (np.array([getattr(p, k) for p in records])[i] for k in "abcd")
    u = s - starts[i]
    if order == 0:
        return a + u * (b + u * (c + u * d))
    if order == 1:
        return b + u * (2 * c + 3 * d * u)
    return 2 * c + 6 * d * u


@dataclass(frozen=True)
class Lane:
    id: int
    type: str
    widths: tuple[Poly, ...]
    """Width records, ``start`` = sOffset from the lane section's start (m)."""
    predecessor: int | None = None
    successor: int | None = None


@dataclass(frozen=True)
class LaneSection:
    start: float
    """m, station of the section on its road."""
    lanes: dict[int, Lane]


def _lane_link(lane: ET.Element, kind: str, where: str) -> int | None:
    el = lane.find(f"link/{kind}")
    if el is None:
        return None
    try:
        return int(el.get("id", ""))
    except ValueError:
        raise RouteError(f"{where} <link><{kind} id={el.get('id')!r}>: the id must be an "
                         "integer lane id") from None


def _lane_sections(road: ET.Element, where: str) -> tuple[LaneSection, ...]:
    sections = []
    for sec in road.findall("lanes/laneSection"):
        here = f"{where} <laneSection s={sec.get('s')!r}>"
        start = _attr(sec, "s", here)
        lanes: dict[int, Lane] = {}
        for side in ("left", "right"):
            for el in sec.findall(f"{side}/lane"):
                try:
                    lane_id = int(el.get("id", ""))
                except ValueError:
                    raise RouteError(f"{here} <{side}> <lane id={el.get('id')!r}>: the id "
                                     "must be an integer") from None
                if (lane_id > 0) != (side == "left"):
                    raise RouteError(f"{here}: lane {lane_id} is under <{side}>; left lanes "
                                     "have positive ids, right lanes negative ones")
                lw = f"{here} <lane id={lane_id}>"
                widths = _records(el.findall("width"), lw, "sOffset")
                if not widths:
                    raise RouteError(f"{lw}: has no <width> (lanes given by <border> are not "
                                     "read); give its width polynomial")
                lanes[lane_id] = Lane(lane_id, el.get("type", "none"), widths,
                                      _lane_link(el, "predecessor", lw),
                                      _lane_link(el, "successor", lw))
        sections.append(LaneSection(start, lanes))
    sections.sort(key=lambda sec: sec.start)
    return tuple(sections)


# -- the network ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Link:
    kind: str
    """road or junction."""
    id: str
    contact: str | None
    """start or end of the linked road (None for a junction or when not given)."""


@dataclass(frozen=True)
class Road:
    id: str
    plan: CentreLine
    """The reference line, forwards."""
    junction: str
    """The junction the road is a connecting road of, "-1" for none."""
    links: dict[str, Link]
    """Link at each end: "start" (predecessor) and "end" (successor)."""
    lane_offset: tuple[Poly, ...] = ()
    sections: tuple[LaneSection, ...] = ()
    elevation: tuple[Poly, ...] = ()
    superelevation: tuple[Poly, ...] = ()

    @property
    def length(self) -> float:
        return self.plan.length

    def section_at(self, end: str) -> LaneSection | None:
        if not self.sections:
            return None
        return self.sections[0] if end == "start" else self.sections[-1]


@dataclass(frozen=True)
class Connection:
    junction: str
    id: str
    incoming: str
    connecting: str
    contact: str
    """The end of the connecting road at which it is entered."""
    lane_links: dict[int, int] = field(default_factory=dict)
    """Lane of the incoming road -> lane of the connecting road."""


@dataclass(frozen=True)
class Network:
    path: Path
    roads: dict[str, Road]
    connections: dict[str, tuple[Connection, ...]]
    """Connections of each junction, by junction id."""

    def road(self, road_id: str) -> Road:
        if road_id not in self.roads:
            raise RouteError(f"{self.path}: [route] roads names road {road_id!r}, which is not "
                             f"in the file; its roads are {_ids(self.roads)}")
        return self.roads[road_id]


def _ids(ids) -> str:
    def key(i: str) -> tuple[int, float | str]:
        try:
            return (0, float(i))
        except ValueError:
            return (1, i)

    return ", ".join(sorted(ids, key=key))


def _link(road: ET.Element, kind: str, where: str) -> Link | None:
    el = road.find(f"link/{kind}")
    if el is None:
        return None
    element_type = el.get("elementType", "road")
    contact = el.get("contactPoint")
    here = f"{where} <link><{kind}>"
    if element_type not in ("road", "junction"):
        raise RouteError(f"{here}: elementType={element_type!r} must be road or junction")
    if contact not in (None, *_ENDS):
        raise RouteError(f"{here}: contactPoint={contact!r} must be start or end")
    if not el.get("elementId"):
        raise RouteError(f"{here}: has no elementId")
    return Link(element_type, el.get("elementId", ""), contact)


def _profile(road: ET.Element, tag: str, where: str) -> tuple[Poly, ...]:
    return _records(road.findall(tag), where)


def _road(el: ET.Element, path: Path, ds: float) -> Road:
    where = f"{path}: road {el.get('id')}"
    links = {end: link for end, kind in (("start", "predecessor"), ("end", "successor"))
             if (link := _link(el, kind, where)) is not None}
    return Road(el.get("id", ""), _plan_view(el, where, ds), el.get("junction", "-1"), links,
                _profile(el, "lanes/laneOffset", where), _lane_sections(el, where),
                _profile(el, "elevationProfile/elevation", where),
                _profile(el, "lateralProfile/superelevation", where))


def _connections(junction: ET.Element, path: Path) -> tuple[Connection, ...]:
    jid = junction.get("id", "")
    out = []
    for con in junction.findall("connection"):
        where = f"{path}: junction {jid} <connection id={con.get('id')!r}>"
        incoming = con.get("incomingRoad")
        connecting = con.get("connectingRoad") or con.get("linkedRoad")
        contact = con.get("contactPoint")
        if not incoming or not connecting or contact not in _ENDS:
            raise RouteError(f"{where}: needs incomingRoad, connectingRoad (or linkedRoad) and "
                             "contactPoint = start or end")
        links = {}
        for ll in con.findall("laneLink"):
            try:
                links[int(ll.get("from", ""))] = int(ll.get("to", ""))
            except ValueError:
                raise RouteError(f"{where} <laneLink from={ll.get('from')!r} "
                                 f"to={ll.get('to')!r}>: lane ids must be integers") from None
        out.append(Connection(jid, con.get("id", ""), incoming, connecting, contact, links))
    return tuple(out)


def parse(path: Path, ds: float = DEFAULT_DS) -> Network:
    """Every road and junction of an OpenDRIVE file."""
    path = Path(path)
    if not path.is_file():
        raise RouteError(f"route file {path} does not exist")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise RouteError(f"{path}: not well-formed XML ({exc})") from None
    if root.tag != "OpenDRIVE":
        raise RouteError(f"{path}: the root element is <{root.tag}>, not <OpenDRIVE>")
    elements = root.findall("road")
    if not elements:
        raise RouteError(f"{path}: no <road> element")
    roads: dict[str, Road] = {}
    for el in elements:
        if el.get("id") in roads:
            raise RouteError(f"{path}: two roads have id {el.get('id')!r}; road ids must be "
                             "unique")
        roads[el.get("id", "")] = _road(el, path, ds)
    connections = {j.get("id", ""): _connections(j, path) for j in root.findall("junction")}
    return Network(path, roads, connections)


# -- one road as driven -----------------------------------------------------------------------

@dataclass(frozen=True)
class Leg:
    """A road as driven: its id, its direction and the lane followed (its own lane id)."""

    road: str
    forward: bool
    lane: int

    def __str__(self) -> str:
        return f"{self.road}{'' if self.forward else ' (backwards)'} lane {self.lane}"


def _lane_ids(section: LaneSection) -> str:
    return ", ".join(str(i) for i in sorted(section.lanes)) or "none"


def _lateral(road: Road, lane: int, s: Array, where: str) -> tuple[Array, Array, Array]:
    """Offset t of the lane's centre from the reference line (m, left positive) and its first
    and second derivatives in s, section by section."""
    t = np.zeros((3, len(s)))
    if lane == 0:  # the reference line itself, as before lanes were read
        return t[0], t[1], t[2]
    for order in range(3):
        t[order] = piecewise(road.lane_offset, s, order)
    if not road.sections:
        raise RouteError(f"{where}: has no <lanes><laneSection>, so lane {lane} cannot be "
                         "followed; set [route] lane = 0 to drive its reference line")
    sign = 1 if lane > 0 else -1
    ends = [sec.start for sec in road.sections[1:]] + [math.inf]
    for sec, end in zip(road.sections, ends):
        inside = (s >= sec.start) & (s < end) if end < math.inf else s >= sec.start
        if sec is road.sections[0]:
            inside |= s < sec.start
        if not inside.any():
            continue
        for k in range(1, abs(lane) + 1):
            if sign * k not in sec.lanes:
                raise RouteError(f"{where} <laneSection s={sec.start:g}>: has no lane "
                                 f"{sign * k} (lanes there: {_lane_ids(sec)}); the route's "
                                 f"lane {lane} must exist along the whole road: choose another "
                                 "[route] lane or other roads")
            share = 0.5 if k == abs(lane) else 1.0
            u = s[inside] - sec.start
            for order in range(3):
                t[order, inside] += sign * share * piecewise(sec.lanes[sign * k].widths, u, order)
    return t[0], t[1], t[2]


def lane_line(road: Road, lane: int, where: str) -> CentreLine:
    """The centre line of ``lane`` (the road's own id) forwards, with grade and bank.

    The offset curve P = R + t N of the reference line R (normal N to the left) has the
    tangent (1 - kappa t) T + t' N, so its heading is h + atan2(t', 1 - kappa t) and its
    curvature (kappa + d/ds atan2(t', 1 - kappa t)) / |P'| (kappa/(1 - kappa t) at a constant
    offset), with t', t'' from the polynomials and kappa' by finite differences; s is the
    lane's own arc length (the integral of |P'|)."""
    ref = road.plan
    s = ref.s
    t, dt, ddt = _lateral(road, lane, s, where)
    kappa = ref.curvature
    m = 1.0 - kappa * t
    if (m <= 0).any():
        i = int(np.argmax(m <= 0))
        raise RouteError(f"{where}: lane {lane} lies {abs(t[i]):.2f} m from the reference line "
                         f"at s={s[i]:.1f} m, beyond the curve's radius {1 / abs(kappa[i]):.2f} "
                         "m; check its widths and <laneOffset>")
    stretch = np.hypot(m, dt)
    dkappa = np.gradient(kappa, s) if len(s) > 2 else np.zeros_like(s)
    dphi = (m * ddt + dt * (dkappa * t + kappa * dt)) / stretch**2
    sl = np.concatenate([[0.0], np.cumsum(0.5 * (stretch[1:] + stretch[:-1]) * np.diff(s))])
    nx, ny = -np.sin(ref.heading), np.cos(ref.heading)
    grade = np.arctan(piecewise(road.elevation, s, 1) / stretch)
    return CentreLine(sl, ref.x + t * nx, ref.y + t * ny, ref.heading + np.arctan2(dt, m),
                      (kappa + dphi) / stretch, grade, piecewise(road.superelevation, s))


def driven(net: Network, leg: Leg) -> CentreLine:
    road = net.road(leg.road)
    line = lane_line(road, leg.lane, f"{net.path}: road {road.id}")
    return line if leg.forward else line.reversed()


# -- routes through the network ---------------------------------------------------------------

@dataclass(frozen=True)
class Step:
    """Leaving one road at ``exit`` and entering ``road`` at ``entry`` (through ``via``)."""

    exit: str
    road: str
    entry: str
    via: Connection | None = None


def _direct(net: Network, a: Road, b: Road) -> list[Step]:
    """Ways from road a straight into road b: a's links, junction connections, b's links."""
    steps: list[Step] = []
    for end, link in a.links.items():
        if link.kind == "road" and link.id == b.id:
            back = [e for e, lk in b.links.items() if lk.kind == "road" and lk.id == a.id]
            entry = link.contact or (back[0] if back else "start")
            steps.append(Step(end, b.id, entry))
        elif link.kind == "junction":
            steps += [Step(end, b.id, con.contact, con)
                      for con in net.connections.get(link.id, ())
                      if con.incoming == a.id and con.connecting == b.id]
    for entry, link in b.links.items():
        if link.kind == "road" and link.id == a.id and link.contact is not None:
            step = Step(link.contact, b.id, entry)
            if all((s.exit, s.entry) != (step.exit, step.entry) for s in steps):
                steps.append(step)
    return steps


def _lane_after(net: Network, prev: Road, lane: int, step: Step) -> int | None:
    """The lane (its own id) of ``step.road`` that ``lane`` of ``prev`` leads into: the
    junction's laneLink, else the lanes' own links, else the same side of the driving
    direction; None when the connection's lane links leave this lane out."""
    nxt = net.roads[step.road]
    if step.via is not None and step.via.lane_links:
        return step.via.lane_links.get(lane)
    section = prev.section_at(step.exit)
    link = prev.links.get(step.exit)
    if section is not None and lane in section.lanes and link is not None and link.kind == "road":
        own = section.lanes[lane]
        linked = own.successor if step.exit == "end" else own.predecessor
        if linked is not None:
            return linked
    entry_section = nxt.section_at(step.entry)
    if entry_section is not None:
        for other in entry_section.lanes.values():
            back = other.predecessor if step.entry == "start" else other.successor
            if back == lane and nxt.links.get(step.entry, Link("", "", None)).id == prev.id:
                return other.id
    same_way = (step.exit == "end") == (step.entry == "start")
    return lane if same_way else -lane


def _through_junction(net: Network, a: Road, b: Road, exits: Sequence[str],
                      lane: int | None) -> list[list[Step]]:
    """Ways from a to b through one connecting road of a junction at one of a's ``exits``."""
    paths = []
    for end in exits:
        link = a.links.get(end)
        if link is None or link.kind != "junction":
            continue
        for con in net.connections.get(link.id, ()):
            if con.incoming != a.id or con.connecting == b.id or con.connecting not in net.roads:
                continue
            if lane and con.lane_links and lane_in(end, lane) not in con.lane_links:
                continue
            first = Step(end, con.connecting, con.contact, con)
            for second in _direct(net, net.roads[con.connecting], b):
                if second.exit == _other(con.contact):
                    paths.append([first, second])
    return paths


def lane_in(exit_end: str, lane: int) -> int:
    """A road's own id of the driving-direction ``lane`` when the road is left at
    ``exit_end`` (its end: forwards, the same id; its start: backwards, the sign swapped)."""
    return lane if exit_end == "end" else -lane


def _end_points(net: Network, a: str, b: str) -> float:
    pa, pb = net.roads[a].plan, net.roads[b].plan
    return min(math.hypot(pa.x[i] - pb.x[j], pa.y[i] - pb.y[j]) for i in (0, -1) for j in (0, -1))


def _describe_links(net: Network, road: Road) -> str:
    parts = []
    for end in _ENDS:
        link = road.links.get(end)
        if link is None:
            parts.append(f"its {end} links to nothing")
        elif link.kind == "road":
            parts.append(f"its {end} to road {link.id}")
        else:
            outs = sorted({c.connecting for c in net.connections.get(link.id, ())
                           if c.incoming == road.id})
            parts.append(f"its {end} to junction {link.id} (connecting roads "
                         f"{', '.join(outs) or 'none from it'})")
    return "; ".join(parts)


def _hop(net: Network, a: Road, b: Road, entry: str | None, lane: int | None) -> list[Step]:
    """The steps from road a (entered at ``entry``, None for the first road) to road b."""
    exits = list(_ENDS) if entry is None else [_other(entry)]
    direct = [s for s in _direct(net, a, b) if s.exit in exits]
    if direct:
        if entry is None:  # the first road: prefer driving it forwards
            direct.sort(key=lambda s: s.exit != "end")
        return [direct[0]]
    paths = _through_junction(net, a, b, exits, lane)
    if len(paths) == 1:
        return paths[0]
    if len(paths) > 1:
        names = ", ".join(sorted({p[0].road for p in paths}))
        raise RouteError(f"{net.path}: roads {a.id} and {b.id} are joined by several "
                         f"connecting roads ({names}); list the one to drive between them in "
                         f"[route] roads, e.g. [..., \"{a.id}\", \"{paths[0][0].road}\", "
                         f"\"{b.id}\", ...]")
    if entry is not None and _direct(net, a, b):
        raise RouteError(f"{net.path}: road {a.id} is entered at its {entry} and would have to "
                         f"be left at its {entry} too to reach road {b.id}; check the order of "
                         "[route] roads")
    raise RouteError(f"{net.path}: roads {a.id} and {b.id} do not touch ({a.id}: "
                     f"{_describe_links(net, a)}), their nearest ends are "
                     f"{_end_points(net, a.id, b.id):.1f} m apart; list roads in driving order, "
                     "each linked to the next directly or through a junction")


def plan(net: Network, ids: Sequence[str], lane: int) -> list[Leg]:
    """The legs of the roads ``ids`` in order, ``lane`` the lane in the driving direction on
    the first road; connecting roads inserted where exactly one joins two listed roads."""
    for rid in ids:
        net.road(rid)
    if len(ids) == 1:
        return [Leg(ids[0], True, lane)]
    legs: list[Leg] = []
    entry: str | None = None
    current, own = net.roads[ids[0]], None
    for nxt in ids[1:]:
        # The lane in the driving direction, which picks among junction connections.
        ahead = lane if own is None else (own if entry == "start" else -own)
        steps = _hop(net, current, net.roads[nxt], entry, ahead)
        for step in steps:
            if own is None:
                own = lane_in(step.exit, lane)
            legs.append(Leg(current.id, step.exit == "end", own))
            after = 0 if own == 0 else _lane_after(net, current, own, step)
            if after is None:
                via = step.via
                assert via is not None
                raise RouteError(f"{net.path}: junction {via.junction} <connection "
                                 f"id={via.id}> from road {current.id} into road {via.connecting}"
                                 f" has no <laneLink from=\"{own}\"> (lanes linked: "
                                 f"{', '.join(map(str, sorted(via.lane_links)))}); choose one "
                                 "of those with [route] lane")
            current, own, entry = net.roads[step.road], after, step.entry
    legs.append(Leg(current.id, entry == "start", own if own is not None else lane))
    return legs


def check_joint(net: Network, a: Leg, b: Leg, first: CentreLine, second: CentreLine) -> None:
    """The end of one road and the start of the next as driven (lane centres) must meet
    within GAP_TOLERANCE and HEADING_TOLERANCE."""
    gap = math.hypot(second.x[0] - first.x[-1], second.y[0] - first.y[-1])
    turn = math.remainder(float(second.heading[0] - first.heading[-1]), 2 * math.pi)
    if gap > GAP_TOLERANCE or abs(turn) > HEADING_TOLERANCE:
        raise RouteError(f"{net.path}: road {a} ends {gap:.2f} m and {turn:+.3f} rad away from "
                         f"where road {b} starts (limits {GAP_TOLERANCE} m, "
                         f"{HEADING_TOLERANCE} rad): the roads are not in driving order, or "
                         "their geometry or lane widths do not meet; check [route] roads and "
                         "lane")


# -- the whole route --------------------------------------------------------------------------

@dataclass(frozen=True)
class XodrRoute:
    line: CentreLine
    legs: tuple[Leg, ...]
    lane: int
    """The lane in the driving direction on the first road (0: the reference line)."""
    lane_default: bool
    """True when ``lane`` was not given and the first driving lane on the right was taken."""

    def describe(self) -> str:
        roads = " > ".join(leg.road + ("" if leg.forward else "(rev)") for leg in self.legs)
        if self.lane_default and self.lane == 0:
            return f"roads {roads}, reference line (the road has no lanes)"
        note = " (default: first driving lane on the right)" if self.lane_default else ""
        return f"roads {roads}, lane {self.lane}{note}"


def _single_chain(net: Network) -> list[str]:
    """Today's default: one road, or roads joined head to tail by successor road links."""
    roads = list(net.roads.values())
    if len(roads) == 1:
        return [roads[0].id]
    why = None
    if net.connections:
        why = f"junctions {_ids(net.connections)}"
    elif any(lk.kind == "junction" for r in roads for lk in r.links.values()):
        why = "links to junctions"
    elif any(r.links["end"].contact == "end" for r in roads if "end" in r.links) or any(
            r.links["start"].contact == "start" for r in roads if "start" in r.links):
        why = "roads entered at their end (a successor with contactPoint=\"end\")"
    successor = {r.id: r.links["end"].id for r in roads if "end" in r.links}
    heads = [r.id for r in roads if r.id not in successor.values()]
    if why is None and len(heads) != 1:
        why = "roads that successor links do not join into one chain"
    order = [heads[0]] if why is None else []
    while why is None and order[-1] in successor and len(order) <= len(roads):
        if successor[order[-1]] not in net.roads:
            why = f"a successor link to road {successor[order[-1]]!r}, which is not in the file"
            break
        order.append(successor[order[-1]])
    if why is None and len(order) != len(roads):
        why = "successor links that leave roads out of the chain or loop"
    if why is not None:
        raise RouteError(f"{net.path}: the network has {why}; choose the roads to drive with "
                         f"[route] roads = [\"...\", ...] in driving order (road ids: "
                         f"{_ids(net.roads)}"
                         f"{'; junctions: ' + _ids(net.connections) if net.connections else ''})")
    return order


def default_lane(net: Network, first: Road, forward: bool) -> int:
    """The first driving lane on the right of the driving direction on the first road
    (in the driving direction's numbering, so negative), 0 when the road has no lanes."""
    section = first.section_at("start" if forward else "end")
    if section is None or not section.lanes:
        return 0
    side = -1 if forward else 1
    for k in range(1, len(section.lanes) + 1):
        lane = section.lanes.get(side * k)
        if lane is None:
            break
        if lane.type == "driving":
            return -k
    raise RouteError(f"{net.path}: road {first.id} has no lane of type \"driving\" on the right "
                     f"of the driving direction (lanes: {_lane_ids(section)}); choose one with "
                     "[route] lane")


def read_network(path: Path, ds: float = DEFAULT_DS, roads: Sequence[str] | None = None,
                 lane: int | None = None) -> XodrRoute:
    """The driven line of the roads ``roads`` (OpenDRIVE ids, in driving order; default: the
    successor chain of the file) on ``lane`` (the OpenDRIVE lane id in the driving direction
    on the first road; default the first driving lane on its right; 0 the reference line)."""
    net = parse(path, ds)
    ids = list(roads) if roads else _single_chain(net)
    if roads is not None and not roads:
        raise RouteError(f"{net.path}: [route] roads is empty; list road ids ({_ids(net.roads)})")
    chosen = lane
    if chosen is None:
        probe = plan(net, ids, -1)
        chosen = default_lane(net, net.roads[ids[0]], probe[0].forward)
        LOG.info("%s: no [route] lane given, driving lane %d (the first driving lane on the "
                 "right of road %s)", net.path, chosen, ids[0])
    legs = plan(net, ids, chosen)
    line: CentreLine | None = None
    previous: Leg | None = None
    for leg in legs:
        part = driven(net, leg)
        if line is not None and previous is not None:
            check_joint(net, previous, leg, line, part)
        line = part if line is None else line.concatenated(part)
        previous = leg
    assert line is not None
    return XodrRoute(line, tuple(legs), chosen, lane is None)


def read_xodr(path: Path, ds: float = DEFAULT_DS, roads: Sequence[str] | None = None,
              lane: int | None = None) -> CentreLine:
    """The driven line of :func:`read_network`."""
    return read_network(path, ds, roads, lane).line
