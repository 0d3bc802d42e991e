"""Scenarios: what to simulate, read from TOML and checked before anything runs.

A scenario file (see ``scenarios/`` and docs/scenarios.md)::

    name = "CASE2-2"
    duration = 7200.0          # s
    step = 0.02                # s, communication step
    output_interval = 0.1      # s, spacing of the recorded rows
    coupling = "one-way"       # or "two-way"

    [vehicle]                  # Vehicle.fmu parameters by name; speed_kmh as a shorthand
    speed_kmh = 50.0

    [passenger]
    fmu = "Passenger12DOF.fmu" # in the FMU folder, or a path
    parameters = {}

    [svc]
    parameter_set = "IN1"      # or "WFD2018"
    parameters = {}

    [steering]
    kind = "sine"              # sine | step | ramp | table | lat_acc_sine
    amplitude_deg = 5.0
    frequency_hz = 0.3

Every key, type and range is checked on load; an error names the key, the file and the fix.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.inputs.speed_profile import SpeedProfile
from orchestrator.inputs.text_files import read_csv, read_text

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

STEERING_KINDS = ("sine", "step", "ramp", "table", "lat_acc_sine", "none")
COUPLINGS = ("one-way", "two-way")

#: Communication step used when a scenario gives none (s); see docs/convergence.md.
DEFAULT_STEP = 0.05


@dataclass(frozen=True)
class Steering:
    """Front road-wheel steering input (angles in degrees here, radians in the FMU)."""

    kind: str = "sine"
    amplitude_deg: float = 0.0
    """Sine or step amplitude (deg); for lat_acc_sine, solved from the target."""
    frequency_hz: float = 0.3
    """Sine frequency (Hz)."""
    start_s: float = 0.0
    """Time the manoeuvre starts (s)."""
    rate_deg_s: float = 0.0
    """Ramp rate (deg/s)."""
    max_deg: float = 0.0
    """Ramp end value (deg); 0 means unbounded."""
    file: str = ""
    """CSV of time (s) and steer (deg, or rad with a [rad] header) for kind = "table"."""
    target_lat_acc: float = 0.0
    """Lateral-acceleration amplitude (m/s^2) that lat_acc_sine solves the steering for."""

    def signal(self, base: Path | None = None) -> Callable[[np.ndarray], np.ndarray]:
        """The steering angle (rad) as a vectorised function of time (s)."""
        k = self.kind
        t0 = self.start_s
        if k == "none":
            return lambda t: np.zeros_like(np.asarray(t, dtype=float))
        if k in ("sine", "lat_acc_sine"):
            amp, w = math.radians(self.amplitude_deg), 2 * math.pi * self.frequency_hz
            return lambda t: np.where(t >= t0, amp * np.sin(w * (t - t0)), 0.0)
        if k == "step":
            amp = math.radians(self.amplitude_deg)
            return lambda t: np.where(t >= t0, amp, 0.0)
        if k == "ramp":
            rate, cap = math.radians(self.rate_deg_s), math.radians(self.max_deg)

            def ramp(t: np.ndarray) -> np.ndarray:
                out = np.clip(t - t0, 0.0, None) * rate
                return np.clip(out, -abs(cap), abs(cap)) if cap else out

            return ramp
        times, values = read_steering_table(Path(self.file) if base is None else base / self.file)
        return lambda t: np.interp(t, times, values)


@dataclass(frozen=True)
class Scenario:
    """Everything one co-simulation needs; picklable, so sweeps can ship it to workers."""

    name: str
    duration: float
    step: float = DEFAULT_STEP
    output_interval: float = 0.1
    coupling: str = "one-way"
    vehicle: Mapping[str, float] = field(default_factory=dict)
    passenger_fmu: str = "Passenger12DOF.fmu"
    passenger: Mapping[str, float] = field(default_factory=dict)
    svc_parameter_set: str = "IN1"
    svc: Mapping[str, float] = field(default_factory=dict)
    steering: Steering = Steering()
    speed: SpeedProfile | None = None
    """Speed profile followed through the vehicle's ax_cmd; None holds the initial speed."""
    route: Any = None
    """orchestrator.inputs.route_scenario.RouteSpec: a road for the driver FMU, or None."""
    controller_fmu: str = ""
    """Controller FMU ([controller] fmu; orchestrator.cosim.controller); empty: no controller."""
    controller: Mapping[str, float] = field(default_factory=dict)
    recording: Any = None
    """orchestrator.recordings.recording.RecordingSpec: a recorded drive replayed, or None."""
    description: str = ""
    source: str = ""
    """File the scenario came from (for messages and relative paths)."""

    @property
    def base_dir(self) -> Path | None:
        return Path(self.source).parent if self.source else None

    def replace(self, **changes: Any) -> Scenario:
        """A checked copy with some fields changed (``duration``, ``step``...)."""
        return check(dataclasses.replace(self, **changes))

    def vehicle_params(self):
        """The vehicle parameters as the core's dataclass (validated)."""
        from vehicle_fmu.params import VehicleParams

        return VehicleParams(**self.vehicle).validate()

    def svc_parameters(self) -> dict[str, float]:
        """SVC FMU parameter values: the named set with the overrides on top."""
        from svc_fmu.params import parameter_set

        values = dataclasses.asdict(parameter_set(self.svc_parameter_set))
        values.update(self.svc)
        return values


# -- loading and checking -------------------------------------------------------------------

_TOP = {"name", "description", "duration", "step", "output_interval", "coupling", "vehicle",
        "passenger", "svc", "steering", "speed", "route",
        "controller", "recording"}
_STEERING_KEYS = {f.name for f in dataclasses.fields(Steering)}


def _where(source: str, key: str) -> str:
    return f"{source or 'scenario'}: {key}"


def _unknown(source: str, section: str, key: str, known: set[str]) -> UserError:
    near = difflib.get_close_matches(key, sorted(known), n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    where = f"[{section}] " if section else ""
    return UserError(f"{source or 'scenario'}: unknown key {where}{key!r}{hint}; known keys: "
                     f"{', '.join(sorted(known))}")


def _number(source: str, key: str, value: Any, lo: float | None = None,
            lo_open: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"{_where(source, key)} must be a number, not {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise UserError(f"{_where(source, key)} must be finite, not {value!r}")
    if lo is not None and (value <= lo if lo_open else value < lo):
        raise UserError(f"{_where(source, key)} = {value!r} must be {'>' if lo_open else '>='} "
                        f"{lo}")
    return value


def _table(source: str, key: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise UserError(f"{_where(source, key)} must be a table ([{key}] or {{...}}), "
                        f"not {value!r}")
    return value


def _numbers(source: str, key: str, value: Any) -> dict[str, float]:
    return {k: _number(source, f"{key}.{k}", v) for k, v in _table(source, key, value).items()}


def from_dict(data: Mapping[str, Any], source: str = "") -> Scenario:
    """Build and check a scenario from a parsed TOML document (or any equivalent dict)."""
    data = dict(data)
    for key in data:
        if key not in _TOP:
            raise _unknown(source, "", key, _TOP)
    if "name" not in data or not isinstance(data["name"], str) or not data["name"]:
        raise UserError(f"{_where(source, 'name')} is required and must be a non-empty string")
    if "duration" not in data and "route" not in data and "recording" not in data:
        raise UserError(f"{_where(source, 'duration')} is required (ride length in s)")
    kwargs: dict[str, Any] = {"name": data["name"], "source": source,
                              "description": str(data.get("description", ""))}
    if "duration" in data:
        kwargs["duration"] = _number(source, "duration", data["duration"], 0.0, lo_open=True)
    for key in ("step", "output_interval"):
        if key in data:
            kwargs[key] = _number(source, key, data[key], 0.0, lo_open=True)
    if "coupling" in data:
        if data["coupling"] not in COUPLINGS:
            raise UserError(f"{_where(source, 'coupling')} = {data['coupling']!r} must be one "
                            f"of {', '.join(COUPLINGS)}")
        kwargs["coupling"] = data["coupling"]

    vehicle = dict(_table(source, "vehicle", data.get("vehicle", {})))
    if "speed_kmh" in vehicle:
        if "initial_speed" in vehicle:
            raise UserError(f"{_where(source, '[vehicle]')} gives both initial_speed and "
                            "speed_kmh; keep one")
        kmh = _number(source, "vehicle.speed_kmh", vehicle.pop("speed_kmh"))
        vehicle["initial_speed"] = kmh / 3.6
    kwargs["vehicle"] = _numbers(source, "vehicle", vehicle)
    if "route" in data:
        from orchestrator.inputs.route_scenario import apply_route

        apply_route(data, kwargs, source)

    passenger = dict(_table(source, "passenger", data.get("passenger", {})))
    for key in passenger:
        if key not in ("fmu", "parameters"):
            raise _unknown(source, "passenger", key, {"fmu", "parameters"})
    if "fmu" in passenger:
        if not isinstance(passenger["fmu"], str) or not passenger["fmu"].endswith(".fmu"):
            raise UserError(f"{_where(source, 'passenger.fmu')} must be the path of an .fmu "
                            f"file, not {passenger['fmu']!r}")
        kwargs["passenger_fmu"] = passenger["fmu"]
    kwargs["passenger"] = _numbers(source, "passenger.parameters",
                                   passenger.get("parameters", {}))

    if "controller" in data:
        from orchestrator.cosim.controller import parse

        kwargs.update(parse(source, _table(source, "controller", data["controller"]), _numbers,
                            _where))
    svc = dict(_table(source, "svc", data.get("svc", {})))
    for key in svc:
        if key not in ("parameter_set", "parameters"):
            raise _unknown(source, "svc", key, {"parameter_set", "parameters"})
    kwargs["svc_parameter_set"] = str(svc.get("parameter_set", "IN1"))
    kwargs["svc"] = _numbers(source, "svc.parameters", svc.get("parameters", {}))

    steering = dict(_table(source, "steering", data.get("steering", {})))
    for key in steering:
        if key not in _STEERING_KEYS:
            raise _unknown(source, "steering", key, _STEERING_KEYS)
    kind = steering.get("kind", "sine")
    if kind not in STEERING_KINDS:
        raise UserError(f"{_where(source, 'steering.kind')} = {kind!r} must be one of "
                        f"{', '.join(STEERING_KINDS)}")
    values: dict[str, Any] = {"kind": kind}
    for key, value in steering.items():
        if key == "file":
            if not isinstance(value, str):
                raise UserError(f"{_where(source, 'steering.file')} must be a path string")
            values[key] = value
        elif key != "kind":
            values[key] = _number(source, f"steering.{key}", value)
    kwargs["steering"] = Steering(**values)
    if "speed" in data:
        from orchestrator.inputs import speed_profile

        kwargs["speed"] = speed_profile.parse(source, _table(source, "speed", data["speed"]))
        if "initial_speed" in kwargs["vehicle"]:
            raise UserError(f"{_where(source, '[vehicle]')}: the [speed] profile sets the "
                            "initial speed; remove speed_kmh/initial_speed from [vehicle]")
        ref = kwargs["speed"].reference(Path(source).parent if source else None)
        kwargs["vehicle"] = {**kwargs["vehicle"], "initial_speed": ref.initial_speed()}
    if "recording" in data:
        from orchestrator.recordings.recording import apply_recording

        apply_recording(data, kwargs, source)
    return check(Scenario(**kwargs))


def _fastest_content(s: Scenario) -> tuple[float, str]:
    """(Hz, what) of the fastest content the ride must follow (orchestrator.inputs.bandwidth)."""
    if s.route is not None:
        return s.route.lateral_band_hz, ("this road at its speed: 95 % of the lateral "
                                         "acceleration it asks for lies below")
    if s.recording is not None:
        band = s.recording.steering_band_hz()
        return band, "the recording's steering: 95 % of its energy lies below"
    st = s.steering
    if st.kind in ("sine", "lat_acc_sine") and st.frequency_hz > 0:
        return st.frequency_hz, "the sine steering at"
    return 0.0, ""


def _check_step_resolves(s: Scenario) -> None:
    from orchestrator.inputs.bandwidth import STEPS_PER_PERIOD, longest_step

    band, what = _fastest_content(s)
    if s.step > longest_step(band):
        raise UserError(
            f"{_where(s.source, 'step')} = {s.step:g} s is too long for {what} {band:.3g} Hz: "
            f"it needs {STEPS_PER_PERIOD} steps a period, step <= {longest_step(band):.3g} s "
            "(at the Nyquist step 1/(2f) the host would sample a sine at its zeros)")


def check(s: Scenario) -> Scenario:
    """Cross-field checks: ranges that depend on each other, parameter names and values."""
    src = s.source
    if s.step > s.duration:
        raise UserError(f"{_where(src, 'step')} = {s.step} s is longer than the duration "
                        f"{s.duration} s; shorten the step or lengthen the ride")
    if s.output_interval < s.step * (1 - 1e-9):
        raise UserError(f"{_where(src, 'output_interval')} = {s.output_interval} s is shorter "
                        f"than the step {s.step} s; it must be a multiple of the step")
    ratio = s.output_interval / s.step
    if abs(ratio - round(ratio)) > 1e-6:
        raise UserError(f"{_where(src, 'output_interval')} = {s.output_interval} s is not a "
                        f"multiple of the step {s.step} s")
    if s.duration / s.step > 5e7:
        raise UserError(f"{_where(src, 'step')}: {s.duration / s.step:.3g} steps is too many; "
                        "use a longer step")
    from vehicle_fmu.params import VehicleParams

    known = {f.name for f in dataclasses.fields(VehicleParams)}
    for key in s.vehicle:
        if key not in known:
            raise _unknown(src, "vehicle", key, known | {"speed_kmh"})
    try:
        s.vehicle_params()
    except ValueError as exc:
        raise UserError(f"{src or 'scenario'}: [vehicle] {exc}") from None
    from svc_fmu.params import PARAMETER_SETS, SVCParams

    if s.svc_parameter_set not in PARAMETER_SETS:
        raise UserError(f"{_where(src, 'svc.parameter_set')} = {s.svc_parameter_set!r} must be "
                        f"one of {', '.join(PARAMETER_SETS)}")
    svc_known = {f.name for f in dataclasses.fields(SVCParams)}
    for key in s.svc:
        if key not in svc_known:
            raise _unknown(src, "svc.parameters", key, svc_known)
    try:
        SVCParams(**s.svc_parameters()).validate()
    except ValueError as exc:
        raise UserError(f"{src or 'scenario'}: [svc] {exc}") from None
    if s.route is not None and s.duration > s.route.travel_time + s.step:
        raise UserError(f"{_where(src, 'duration')} = {s.duration:g} s is longer than the "
                        f"route: its speed policy drives it in {s.route.travel_time:.1f} s, "
                        "and past its end the car would leave the road. Give a duration up "
                        "to that, or leave it out (it defaults to the travel time)")
    st = s.steering
    if st.kind == "sine" and st.frequency_hz <= 0:
        raise UserError(f"{_where(src, 'steering.frequency_hz')} must be > 0 for a sine")
    _check_step_resolves(s)
    if st.kind == "lat_acc_sine" and (st.target_lat_acc <= 0 or st.frequency_hz <= 0):
        raise UserError(f"{_where(src, '[steering]')}: lat_acc_sine needs target_lat_acc > 0 "
                        "(m/s^2) and frequency_hz > 0")
    if st.kind == "table":
        if not st.file:
            raise UserError(f"{_where(src, 'steering.file')} is required for kind = 'table'")
        read_steering_table(s.base_dir / st.file if s.base_dir else Path(st.file))
    if s.speed is not None:
        from orchestrator.inputs.speed_profile import check_feasible

        p = s.vehicle_params()
        check_feasible(s.speed.reference(s.base_dir), p.mu, p.gravity, s.duration,
                       _where(src, "[speed]"))
    if s.recording is not None:
        from orchestrator.recordings.recording import check as check_recording

        check_recording(s)
    if abs(st.amplitude_deg) > 45.0:
        raise UserError(f"{_where(src, 'steering.amplitude_deg')} = {st.amplitude_deg} deg is "
                        "beyond a road wheel's lock (about 40 deg); is it a hand-wheel angle? "
                        "Divide by the steering ratio (about 16).")
    return s


def read_toml(path: Path, what: str) -> dict[str, Any]:
    """The parsed TOML file ``path``; a missing file or bad TOML is a UserError naming it."""
    text = read_text(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path}: not valid TOML ({exc})") from None


def load(path: str | Path) -> Scenario:
    """Read and check a scenario file."""
    path = Path(path)
    return from_dict(read_toml(path, "scenario file"), source=str(path))


def coerce(scenario: Scenario | Mapping[str, Any] | str | Path) -> Scenario:
    """A Scenario from a Scenario, a dict of the TOML layout, or a file path."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        return from_dict(scenario)
    return load(scenario)


def read_steering_table(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time s, steer rad) from a CSV with columns time and steer (deg, or [rad])."""
    import pandas as pd

    df = read_csv(path, "steering table", comment="#")
    cols = {str(c).split("[")[0].strip(): c for c in df.columns}
    if "time" not in cols or "steer" not in cols:
        raise UserError(f"{path}: needs columns time (s) and steer (deg; or 'steer [rad]'), "
                        f"found {', '.join(map(str, df.columns))}")
    t = pd.to_numeric(df[cols["time"]], errors="coerce").to_numpy(float)
    v = pd.to_numeric(df[cols["steer"]], errors="coerce").to_numpy(float)
    bad = ~(np.isfinite(t) & np.isfinite(v))
    if bad.any():
        raise UserError(f"{path}: row {int(np.argmax(bad)) + 2} is not numeric")
    if len(t) < 2 or (np.diff(t) <= 0).any():
        raise UserError(f"{path}: time must increase from row to row")
    unit = str(cols["steer"])
    return t, (v if "rad" in unit.split("[")[-1] else np.radians(v))
