"""The ``[route]`` table of a scenario: a road and a speed policy for the driver FMU.

::

    [route]
    source = "segments"        # segments | csv | gpx | xodr
    segments = [{type = "straight", length = 100.0},
                {type = "arc", length = 157.1, radius = 100.0}]   # source = "segments"
    file = "roads/country.xodr"  # csv | gpx | xodr, relative to the scenario
    roads = ["1", "2"]         # xodr: OpenDRIVE road ids in driving order (default: the
                               #       successor chain); connecting roads found in junctions
    lane = -1                  # xodr: OpenDRIVE lane id in the driving direction on the first
                               #       road (default: its first driving lane on the right;
                               #       0: the reference line)
    smooth_m = 0.0             # csv/gpx: smoothing wavelength (m); gpx default 30, csv 0
    speed = "comfort"          # comfort | constant | recorded (gpx) | table
    style = "cautious"         # comfort shorthand: cautious (1.5 m/s2) or sporty (3 m/s2)
    lat_acc = 1.5              # m/s2, comfort: largest lateral acceleration
    accel = 2.0                # m/s2  \
    decel = 3.5                # m/s2   > comfort, ISO 15622 defaults
    jerk = 2.5                 # m/s3  /
    max_speed_kmh = 100.0      # comfort: speed limit
    start_speed_kmh = 50.0     # comfort: speed at the start (default: the fastest allowed)
    stops_m = [500.0]          # comfort: stations where the car stops (and waits
                               # [route.driver] parameters.stop_dwell, 2 s by default)
    speed_kmh = 50.0           # constant
    speed_file = "speeds.csv"  # table: columns distance [m] or time [s], and speed [km/h]
                               #        (or speed [m/s])
    [route.driver]
    fmu = "Driver.fmu"
    parameters = {reaction_delay = 0.2}

The route is read, resampled, anchored at the vehicle's start (origin, heading x) and turned
into the driver's route table when the scenario loads, so a bad file is refused before
anything runs. Without a ``duration`` the scenario lasts the speed policy's travel time.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.inputs.bandwidth import energy_band
from orchestrator.inputs.text_files import read_csv, read_text

SOURCES = ("segments", "csv", "gpx", "xodr")
SPEEDS = ("comfort", "constant", "recorded", "table")
STYLES = {"cautious": 1.5, "sporty": 3.0}
_KEYS = {"source", "segments", "file", "smooth_m", "speed", "style", "lat_acc", "accel", "decel",
         "jerk", "max_speed_kmh", "start_speed_kmh", "end_speed_kmh", "stops_m", "speed_kmh",
         "speed_file", "ds", "driver", "roads", "lane"}
#: Keys only an OpenDRIVE network has (roads to drive, a lane to keep).
_XODR_KEYS = ("roads", "lane")


@dataclass(frozen=True)
class RouteSpec:
    """A scenario's route, resolved: the driver's table and what the summary reports."""

    table: str
    """Route table (CSV text, driver_fmu.core.RouteTable) for the driver's ``route``."""
    length: float
    """m."""
    travel_time: float
    """s, along the speed policy, with the driver's dwell at each stop."""
    start_speed: float
    """m/s, the speed policy at the start."""
    lateral_band_hz: float = 0.0
    """Hz, the energy band of the lateral acceleration the road asks for (U^2 kappa along the
    speed policy, :func:`lateral_band`): the fastest the ride's steering must follow."""
    description: str = ""
    driver_fmu: str = "Driver.fmu"
    driver: Mapping[str, float] = field(default_factory=dict)
    """Driver FMU parameters (the car's geometry filled in from [vehicle])."""


def _err(source: str, key: str, text: str) -> UserError:
    return UserError(f"{source or 'scenario'}: [route] {key} {text}")


def _num(source: str, key: str, value: Any, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(source, key, f"must be a finite number, not {value!r}")
    if positive and not value > 0:
        raise _err(source, key, f"= {value} must be > 0")
    return float(value)


def _path(source: str, base: Path | None, value: Any, key: str = "file") -> Path:
    if not isinstance(value, str) or not value:
        raise _err(source, key, "must be a file path (relative to the scenario)")
    path = Path(value)
    return path if path.is_absolute() or base is None else base / path


def xodr_choice(table: Mapping[str, Any], source: str) -> tuple[list[str] | None, int | None]:
    """``roads`` (OpenDRIVE road ids, in driving order) and ``lane`` (an OpenDRIVE lane id in
    the driving direction; 0 the reference line) of an OpenDRIVE route, None when absent."""
    kind = table.get("source")
    given = [k for k in _XODR_KEYS if k in table]
    if given and kind != "xodr":
        raise _err(source, given[0], f"is an OpenDRIVE key (source = \"xodr\"); a {kind!r} "
                   "route has one line and no lanes: remove it")
    roads = table.get("roads")
    if roads is not None and (not isinstance(roads, list) or not roads
                              or not all(isinstance(r, str) and r for r in roads)):
        raise _err(source, "roads", f"= {roads!r} must be a non-empty list of OpenDRIVE road "
                   "ids as strings, in driving order, e.g. [\"1\", \"2\"]")
    lane = table.get("lane")
    if lane is not None and (isinstance(lane, bool) or not isinstance(lane, int)):
        raise _err(source, "lane", f"= {lane!r} must be an OpenDRIVE lane id (an integer: -1 "
                   "the first lane right of the reference line, 0 the reference line)")
    return roads, lane


def read_line(table: Mapping[str, Any], source: str, base: Path | None):
    """(centre line, recorded speeds or None, description) of the route table's source."""
    from orchestrator.roads import readers

    kind = table.get("source")
    if kind not in SOURCES:
        raise _err(source, "source", f"= {kind!r} must be one of {', '.join(SOURCES)}")
    roads, lane = xodr_choice(table, source)
    described = f"{kind} {table.get('file', '')}".strip()
    ds = _num(source, "ds", table.get("ds", 1.0))
    try:
        if kind == "segments":
            if "segments" not in table or not isinstance(table["segments"], list):
                raise _err(source, "segments", "must be a list of {type, length, ...} tables")
            return readers.read_segments(table["segments"], ds), None, described
        path = _path(source, base, table.get("file"))
        read_text(path, "route file", empty_ok=False)  # folder, binary, not UTF-8, empty
        if kind == "csv":
            return readers.read_csv(path, _num(source, "smooth_m", table.get("smooth_m", 0.0),
                                               positive=False), ds), None, described
        if kind == "gpx":
            track = readers.read_gpx(path, _num(source, "smooth_m", table.get(
                "smooth_m", readers.GPS_SMOOTHING), positive=False), ds)
            recorded = None if track.speed is None else (track.speed_s, track.speed)
            return track.line, recorded, described
        network = readers.read_network(path, ds, roads, lane)
        return network.line, None, f"{described}: {network.describe()}"
    except readers.RouteError as exc:
        raise UserError(f"{source or 'scenario'}: [route] {exc}") from None


def read_speed_table(path: Path) -> tuple[str, np.ndarray, np.ndarray]:
    """(distance|time, values, speed m/s) from a CSV with a distance [m] or time [s] column
    and a speed [km/h] or speed [m/s] column."""
    import pandas as pd

    df = read_csv(path, "speed table")
    cols = {str(c).split("[")[0].strip().lower(): str(c) for c in df.columns}
    axis = "distance" if "distance" in cols else "time" if "time" in cols else None
    if axis is None or "speed" not in cols:
        raise UserError(f"{path}: needs a distance [m] or time [s] column and a speed [km/h] "
                        f"column, found {', '.join(map(str, df.columns))}")
    x = pd.to_numeric(df[cols[axis]], errors="coerce").to_numpy(float)
    v = pd.to_numeric(df[cols["speed"]], errors="coerce").to_numpy(float)
    bad = ~(np.isfinite(x) & np.isfinite(v))
    if bad.any():
        raise UserError(f"{path}: row {int(np.argmax(bad)) + 2} is not numeric")
    if len(x) < 2 or (np.diff(x) <= 0).any():
        row = int(np.argmax(np.diff(x) <= 0)) + 3 if len(x) >= 2 else 2
        raise UserError(f"{path}: {axis} must increase from row to row (row {row})")
    unit = cols["speed"].split("[")[-1].strip(" ]").lower() if "[" in cols["speed"] else "km/h"
    if unit not in ("km/h", "m/s"):
        raise UserError(f"{path}: speed unit [{unit}] must be [km/h] or [m/s]")
    return axis, x, v / 3.6 if unit == "km/h" else v


def speed_profile(table: Mapping[str, Any], line, recorded, source: str, base: Path | None):
    """The route's speed policy (orchestrator.roads.speed_policy.SpeedProfile)."""
    from orchestrator.roads import speed_policy as sp

    kind = table.get("speed", "comfort")
    if kind not in SPEEDS:
        raise _err(source, "speed", f"= {kind!r} must be one of {', '.join(SPEEDS)}")
    if kind == "constant":
        return sp.constant_profile(line, _num(source, "speed_kmh",
                                              table.get("speed_kmh")) / 3.6)
    if kind == "recorded":
        if recorded is None:
            raise _err(source, "speed", "= 'recorded' needs a GPX track with time stamps")
        return sp.recorded_profile(line, *recorded)
    if kind == "table":
        axis, x, v = read_speed_table(_path(source, base, table.get("speed_file"), "speed_file"))
        return sp.table_profile(line, axis, x, v)
    style = table.get("style")
    if style is not None and style not in STYLES:
        raise _err(source, "style", f"= {style!r} must be one of {', '.join(STYLES)}")
    lat = _num(source, "lat_acc", table.get("lat_acc", STYLES.get(style or "", 2.0)))
    kwargs: dict[str, Any] = {
        k: _num(source, k, table[k]) for k in ("accel", "decel", "jerk") if k in table}
    for key, arg in (("max_speed_kmh", "max_speed"), ("start_speed_kmh", "start_speed"),
                     ("end_speed_kmh", "end_speed")):
        if key in table:
            kwargs[arg] = _num(source, key, table[key], positive=key != "end_speed_kmh") / 3.6
    top = kwargs.get("max_speed")
    for arg, key in (("start_speed", "start_speed_kmh"), ("end_speed", "end_speed_kmh")):
        if top is not None and kwargs.get(arg, 0.0) > top:
            raise _err(source, key, f"= {kwargs[arg] * 3.6:g} km/h is above max_speed_kmh = "
                       f"{top * 3.6:g} km/h; lower it or raise max_speed_kmh")
    stops = table.get("stops_m", [])
    if not isinstance(stops, list):
        raise _err(source, "stops_m", "must be a list of stations (m)")
    kwargs["stops"] = tuple(_num(source, "stops_m", s, positive=False) for s in stops)
    try:
        return sp.comfort_profile(line, lat, **kwargs)
    except ValueError as exc:
        raise UserError(f"{source or 'scenario'}: [route] comfort speed: {exc}") from None


def lateral_band(s: np.ndarray, speed: np.ndarray, curvature: np.ndarray) -> float:
    """The energy band (Hz) of U^2 kappa along the speed policy over the stations ``s`` (m):
    how fast the lateral acceleration the road asks for changes."""
    u = np.maximum(speed, 0.1)  # stops: the dwell adds no lateral content
    time = np.r_[0.0, np.cumsum(np.diff(s) / (0.5 * (u[1:] + u[:-1])))]
    return energy_band(time, speed**2 * curvature)


#: Driver parameters the scenario fills in from [vehicle] (set only if the FMU has them).
CAR_PARAMETERS = ("wheelbase", "cg_to_rear_axle", "understeer_gradient")


def driver_defaults(vehicle: Mapping[str, float]) -> dict[str, float]:
    """The car's geometry and understeer gradient, which the driver's steering law needs."""
    from vehicle_fmu.bicycle import understeer_gradient
    from vehicle_fmu.params import VehicleParams

    p = VehicleParams(**vehicle)
    return {"wheelbase": p.a + p.b, "cg_to_rear_axle": p.b,
            "understeer_gradient": understeer_gradient(p)}


def parse_route(value: Any, source: str, base: Path | None,
                vehicle: Mapping[str, float]) -> RouteSpec:
    """Read the ``[route]`` table into a :class:`RouteSpec`."""
    from driver_fmu.core import DriverParams, RouteTable

    if not isinstance(value, dict):
        raise _err(source, "", "must be a table")
    for key in value:
        if key not in _KEYS:
            raise UserError(f"{source or 'scenario'}: unknown key [route] {key!r}; known keys: "
                            f"{', '.join(sorted(_KEYS))}")
    line, recorded, described = read_line(value, source, base)
    line = line.anchored().resampled(_num(source, "ds", value.get("ds", 1.0)))
    profile = speed_profile(value, line, recorded, source, base)
    driver = value.get("driver", {})
    if not isinstance(driver, dict) or set(driver) - {"fmu", "parameters"}:
        raise _err(source, "driver", "must be a table with keys fmu and parameters")
    params = driver_defaults(vehicle)
    known = {f.name for f in dataclasses.fields(DriverParams)}
    for key, v in dict(driver.get("parameters", {})).items():
        if key not in known:
            raise _err(source, "driver.parameters", f"{key!r} is unknown; known: "
                       f"{', '.join(sorted(known))}")
        params[key] = _num(source, f"driver.parameters.{key}", v, positive=False)
    try:
        DriverParams(**params).validate()
    except ValueError as exc:
        raise _err(source, "driver.parameters", str(exc)) from None
    fmu = driver.get("fmu", "Driver.fmu")
    if not isinstance(fmu, str) or not fmu.endswith(".fmu"):
        raise _err(source, "driver.fmu", f"must be the path of an .fmu file, not {fmu!r}")
    table = RouteTable(line.s, line.x, line.y, line.heading, line.curvature, profile.speed,
                       profile.accel, grade=line.grade, bank=line.bank)
    # The policy's travel time plus the driver's dwell at each stop (speed 0 in the table).
    dwell = DriverParams(**params).stop_dwell * int(np.sum(profile.speed < 1e-3))
    return RouteSpec(table.to_text(), line.length, profile.travel_time() + dwell,
                     float(profile.speed[0]), lateral_band(line.s, profile.speed, line.curvature),
                     described, fmu, params)


def route_fields(data: Mapping[str, Any], vehicle: Mapping[str, float], source: str
                 ) -> tuple[RouteSpec, dict[str, float]]:
    """A scenario's route and its vehicle parameters with the route's start speed (unless
    the scenario gives one)."""
    for other in ("steering", "speed"):
        if other in data:
            raise UserError(f"{source or 'scenario'}: [route] and [{other}] exclude each other "
                            "(the driver steers and sets the speed on a route); remove one")
    base = Path(source).parent if source else None
    try:
        route = parse_route(data["route"], source, base, dict(vehicle))
    except TypeError as exc:  # a vehicle key the core does not know; check() names it
        raise UserError(f"{source or 'scenario'}: [vehicle] {exc}") from None
    return route, {"initial_speed": route.start_speed, **vehicle}
