"""The ``[recording]`` table of a scenario: a recorded drive replayed (docs/recorded.md).

::

    [recording]
    file = "recorded/drive.csv"    # relative to the scenario file
    mode = "vehicle"               # vehicle: speed + steering drive Vehicle.fmu
                                   # motion:  the IMU drives the passenger (RecordedVehicle.fmu)
    time = "t"                     # time column; time_unit = "s" | "ms"
    axes = "forward-right-down"    # IMU axes: forward-right-down | forward-left-up
    accel_unit = "g"               # g | m/s2   (specific force, gravity included)
    gyro_unit = "deg/s"            # deg/s | rad/s
    angle_unit = "deg"             # steering-wheel angle: deg | rad
    speed_unit = "km/h"            # km/h | m/s
    steering_ratio = 15.0          # hand-wheel angle / road-wheel angle, or "auto"
    steering_offset = "auto"       # hand-wheel angle (angle_unit) of straight driving
    steering_positive = "left"     # the hand wheel's positive sense: left | right
    sensor_position = [0.2, 0.0, 0.1]   # m, IMU from the CG, vehicle axes (x fwd, y left, z up)
    tilt = "rest"                  # "rest" | "auto" (the drive's mean) | [roll_deg, pitch_deg]
    gyro_bias = "rest"             # "rest" | "auto" | [x, y, z] in gyro_unit and the file's axes
    rest_s = 2.0                   # s at rest at the start: tilt and gyro bias from the means
    can_lag_s = "auto"             # s the CAN channels lag the IMU, or "auto"
    speed_cutoff_hz = 0.7          # Hz, the CAN speed's zero-phase smoothing (0: off)
    compare_cutoff_hz = 2.0        # Hz, the comparison band of a vehicle-level replay
    max_gap_s = 0.5                # s, longest gap bridged by interpolation
    accel_range = 2.0              # full scale in accel_unit (saturation), 0: unknown
    gyro_range = 250.0             # full scale in gyro_unit, 0: unknown
    derivative_window_s = 0.1      # s, Savitzky-Golay window of the angular acceleration
    attitude_time_constant_s = 10.0 # s, complementary filter of roll and pitch
    [recording.columns]
    speed = "v_kmh"
    steering_wheel = "swa_deg"
    acc_x = "ax"                   # acc_y, acc_z, gyro_x, gyro_y, gyro_z likewise

The log is read, checked and repaired when the scenario loads
(orchestrator.recordings.recorded_log), so a bad log is refused before any FMU runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.inputs.fields import unknown
from orchestrator.inputs.speed_profile import DEFAULT_GAIN, SpeedReference
from orchestrator.inputs.steering import Steering
from orchestrator.recordings import recorded_log as rl
from orchestrator.recordings.calibration import MAX_LAG_S

MODES = ("vehicle", "motion")
_UNIT_KEYS = {"time_unit": rl.TIME_UNITS, "axes": rl.AXES, "accel_unit": rl.ACCEL_UNITS,
              "gyro_unit": rl.GYRO_UNITS, "angle_unit": rl.ANGLE_UNITS,
              "speed_unit": rl.SPEED_UNITS, "steering_positive": {"left": 1, "right": -1}}
_NUMBER_KEYS = {"rest_s", "max_gap_s", "accel_range", "gyro_range", "derivative_window_s",
                "attitude_time_constant_s", "speed_gain", "speed_cutoff_hz",
                "compare_cutoff_hz"}
_AUTO_KEYS = {"steering_ratio", "steering_offset", "can_lag_s"}
"""Keys that are "auto" (estimated from the log, orchestrator.recordings.calibration) or a
number."""
_KEYS = {"file", "mode", "time", "columns", "sensor_position", "tilt", "gyro_bias",
         *_UNIT_KEYS, *_NUMBER_KEYS, *_AUTO_KEYS}
NEEDS = {"vehicle": ("speed", "steering_wheel"), "motion": (*rl.ACCEL, *rl.GYRO)}
"""Channels each mode cannot do without."""
#: Keys of the scenario that a recording replaces (refused beside it).
EXCLUDES = {"vehicle": ("steering", "speed", "route"),
            "motion": ("steering", "speed", "route", "controller")}


@dataclass(frozen=True)
class RecordingSpec:
    """A scenario's recorded drive: the file, how to read it and how to replay it."""

    file: str
    mode: str
    format: rl.LogFormat
    base: str = ""
    """Folder the file is relative to (the scenario's)."""
    source: str = ""
    """The scenario file (for messages)."""
    steering_ratio: float | None = None
    """Hand-wheel angle / road-wheel angle; None: fitted to the gyro's yaw rate (a log with
    an IMU), else required in vehicle mode (the car's)."""
    steering_offset: float | None = 0.0
    """rad of hand wheel (positive left) where the car drives straight; None: estimated."""
    can_lag_s: float | None = 0.0
    """s the CAN channels (speed, steering) lag the IMU; None: estimated."""
    sensor_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """m, the IMU from the CG in vehicle axes."""
    tilt: tuple[float, float] | None = None
    """deg, the IMU's mounting roll and pitch; None: estimated (tilt_method)."""
    tilt_method: str = "rest"
    """How the tilt is estimated when not given: "rest" (the rest window's mean) or "auto"
    (the drive's mean less its kinematic acceleration)."""
    gyro_bias: tuple[float, float, float] | None = None
    """rad/s in sensor axes (vehicle-axis signs); None: estimated (bias_method)."""
    bias_method: str = "rest"
    """How the gyro bias is estimated when not given: "rest" or "auto" (the drive)."""
    speed_cutoff_hz: float = 0.7
    """Hz, the CAN speed's smoothing (gain 1/2 there, zero phase; 0: off): on the comma2k19
    log dU/dt then correlates best with the fore-aft specific force (docs/recorded.md); a
    driver's speed changes take seconds and the car's longitudinal actuators (tau_ax = 0.2 s)
    pass little above 0.8 Hz."""
    compare_cutoff_hz: float = 2.0
    """Hz, both signals of the comparison low-passed (zero phase) here: the vehicle model's
    band (yaw and roll modes below ~1.5 Hz; above, a real log is sensor noise, engine and road
    vibration the model does not have)."""
    vehicle: tuple[tuple[str, Any], ...] = ()
    """The scenario's [vehicle] overrides (the single-track model of the steering fit)."""
    rest_s: float = 2.0
    """s the car stands at the start. 2 s at 100 Hz average 0.05 m/s^2 of noise to 0.004
    m/s^2, a tilt of 0.02 deg; 0 when the log does not start at rest (tilt and gyro bias
    then come from the drive, orchestrator.recordings.calibration)."""
    derivative_window_s: float = 0.1
    """s, Savitzky-Golay window for the angular acceleration (quadratic fit): 0.1 s keeps a
    2 Hz body roll within 1 % and halves white gyro noise against central differences."""
    attitude_time_constant_s: float = 10.0
    """s, crossover of the roll/pitch complementary filter: gyro above, gravity below
    (orchestrator.recordings.imu_replay: the trade between gyro drift and unknown sideslip)."""
    speed_gain: float = DEFAULT_GAIN

    @property
    def path(self) -> Path:
        return Path(self.base) / self.file if self.base else Path(self.file)

    def log(self) -> rl.RecordedLog:
        return rl.read_log(self.path, self.format)

    def calibration(self) -> Any:
        """The CAN lag, smoothed speed, steering, gyro bias and tilt
        (orchestrator.recordings.calibration, cached)."""
        from orchestrator.recordings.calibration import calibrate

        return calibrate(self)

    def steering_band_hz(self) -> float:
        """How fast the recorded hand-wheel angle changes (the energy band, Hz) in vehicle
        mode, which the vehicle model must follow; 0 in motion mode, whose IMU channels carry
        noise up to their Nyquist frequency and are not a measure of the ride's content."""
        if self.mode != "vehicle":
            return 0.0
        from orchestrator.inputs.bandwidth import energy_band

        wheel = self.log().channels["steering_wheel"]
        return energy_band(wheel.time, wheel.value)

    @property
    def has_imu(self) -> bool:
        return all(ch in dict(self.format.columns) for ch in (*rl.ACCEL, *rl.GYRO))


@dataclass(frozen=True)
class RecordedSteering(Steering):
    """The road-wheel angle from the recorded hand-wheel angle / steering_ratio."""

    recording: RecordingSpec | None = None

    def signal(self, base: Path | None = None) -> Callable[[np.ndarray], np.ndarray]:
        spec = self.recording
        channel = spec.log().channels["steering_wheel"]
        cal = spec.calibration()
        lag, offset, ratio = cal.lag.value, cal.offset.value, cal.ratio.value
        return lambda t: (channel.at(np.asarray(t, dtype=float) + lag) - offset) / ratio


@dataclass(frozen=True)
class RecordedSpeed:
    """The recorded speed as a speed profile for the master's speed controller
    (orchestrator.inputs.speed_profile): PCHIP through the log's speed, smoothed
    (speed_cutoff_hz) and shifted by the CAN lag (orchestrator.recordings.calibration)."""

    recording: RecordingSpec
    gain: float = DEFAULT_GAIN
    kind: str = "recorded"

    def reference(self, base: Path | None = None) -> SpeedReference:
        cal = self.recording.calibration()
        return SpeedReference.from_table(cal.speed_t, cal.speed_v, str(self.recording.path))


def _err(source: str, key: str, text: str) -> UserError:
    return UserError(f"{source or 'scenario'}: [recording] {key} {text}")


def _number(source: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(source, key, f"must be a finite number, not {value!r}")
    if value < 0:
        raise _err(source, key, f"= {value} must be >= 0")
    return float(value)


def _triple(source: str, key: str, value: Any, n: int) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value):
        raise _err(source, key, f"must be a list of {n} numbers, not {value!r}")
    return tuple(float(v) for v in value)


def _choice(source: str, key: str, value: Any, known: Mapping[str, Any]) -> str:
    if value not in known:
        raise _err(source, key, f"= {value!r} is not a known unit or convention; use one of "
                   f"{', '.join(map(repr, known))}")
    return value


def parse(source: str, data: Mapping[str, Any]) -> RecordingSpec:
    """A RecordingSpec from a scenario's ``[recording]`` table (keys and values checked)."""

    for key in data:
        if key not in _KEYS:
            raise unknown(source, "recording", key, _KEYS)
    if not isinstance(data.get("file"), str) or not data["file"]:
        raise _err(source, "file", "is required: the CSV log, relative to the scenario")
    mode = data.get("mode")
    if mode not in MODES:
        raise _err(source, "mode", f"= {mode!r} must be 'vehicle' (speed and steering drive "
                   "the vehicle model) or 'motion' (the IMU drives the passenger)")
    columns = data.get("columns", {})
    if not isinstance(columns, dict):
        raise _err(source, "columns", "must be a table: channel = \"column name\"")
    for ch, name in columns.items():
        if ch not in rl.CHANNELS:
            raise unknown(source, "recording.columns", ch, set(rl.CHANNELS))
        if not isinstance(name, str):
            raise _err(source, f"columns.{ch}", f"must be a column name, not {name!r}")
    lacking = [ch for ch in NEEDS[mode] if ch not in columns]
    imu = [ch for ch in (*rl.ACCEL, *rl.GYRO) if ch in columns]
    if mode == "vehicle" and imu and len(imu) < 6:
        lacking += [ch for ch in (*rl.ACCEL, *rl.GYRO) if ch not in columns]
    if lacking:
        raise _err(source, "columns", f"needs {', '.join(lacking)} for mode = {mode!r} (the "
                   "IMU as all six of acc_x..gyro_z or none); name the log's column of each")
    fmt_args: dict[str, Any] = {"columns": tuple(sorted(columns.items()))}
    if "time" in data:
        if not isinstance(data["time"], str):
            raise _err(source, "time", "must be the name of the time column")
        fmt_args["time"] = data["time"]
    for key, known in _UNIT_KEYS.items():
        if key in data:
            fmt_args[key] = _choice(source, key, data[key], known)
    values = {k: _number(source, k, data[k]) for k in _NUMBER_KEYS if k in data}
    for key in ("max_gap_s", "accel_range", "gyro_range"):
        if key in values:
            fmt_args[key] = values.pop(key)
    fmt = rl.LogFormat(**fmt_args)
    spec_args: dict[str, Any] = {"file": data["file"], "mode": mode, "format": fmt,
                                 # Absolute: sweep workers read the log from other folders.
                                 "base": str(Path(source).resolve().parent) if source else "",
                                 "source": source, **values}
    if "sensor_position" in data:
        spec_args["sensor_position"] = _triple(source, "sensor_position",
                                               data["sensor_position"], 3)
    imu = all(ch in columns for ch in (*rl.ACCEL, *rl.GYRO))
    spec_args.update(_calibration_keys(source, data, fmt, imu,
                                       values.get("rest_s", RecordingSpec.rest_s)))
    spec = RecordingSpec(**spec_args)
    _check_spec(source, spec, data)
    return spec


def _auto(source: str, key: str, value: Any, lo: float = -math.inf) -> float | None:
    """None for "auto", else a finite number >= lo."""
    if value == "auto":
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(source, key, f"must be \"auto\" or a finite number, not {value!r}")
    if value < lo:
        raise _err(source, key, f"= {value} must be >= {lo:g} or \"auto\"")
    return float(value)


def _calibration_keys(source: str, data: Mapping[str, Any], fmt: rl.LogFormat, imu: bool,
                      rest_s: float) -> dict[str, Any]:
    """The keys a log from a production car may leave to the estimates
    (orchestrator.recordings.calibration): "auto" is the default with an IMU (steering
    ratio and offset, CAN lag), and tilt and gyro bias default to "rest" with rest_s > 0,
    else "auto"."""
    out: dict[str, Any] = {}
    default = "auto" if imu else None
    ratio = data.get("steering_ratio", default)
    out["steering_ratio"] = None if ratio is None else _auto(source, "steering_ratio", ratio, 0)
    offset = _auto(source, "steering_offset", data.get("steering_offset", default or 0.0))
    sign = 1.0 if fmt.steering_positive == "left" else -1.0
    out["steering_offset"] = (None if offset is None
                              else offset * rl.ANGLE_UNITS[fmt.angle_unit] * sign)
    out["can_lag_s"] = _auto(source, "can_lag_s", data.get("can_lag_s", default or 0.0))
    tilt = data.get("tilt", "rest" if rest_s > 0 else "auto")
    if tilt in ("rest", "auto"):
        out["tilt_method"] = tilt
    else:
        out["tilt"] = _triple(source, "tilt", tilt, 2)
    bias = data.get("gyro_bias", "rest" if rest_s > 0 else "auto")
    if bias not in ("rest", "auto"):
        signs = rl.AXES[fmt.axes]
        out["gyro_bias"] = tuple(b * rl.GYRO_UNITS[fmt.gyro_unit] * s for b, s in
                                 zip(_triple(source, "gyro_bias", bias, 3), signs))
    elif bias == "rest" and not rest_s > 0:
        raise _err(source, "gyro_bias", "= \"rest\" needs rest_s > 0; use \"auto\" (from the "
                   "drive) or give [x, y, z] in gyro_unit")
    else:
        out["bias_method"] = bias
    return out


def _check_spec(source: str, spec: RecordingSpec, data: Mapping[str, Any]) -> None:
    if spec.mode == "vehicle" and spec.steering_ratio is None and not spec.has_imu:
        raise _err(source, "steering_ratio", "is required for mode = 'vehicle' without an IMU "
                   "(> 0): the car's hand-wheel to road-wheel ratio, about 14-18 for cars "
                   "(\"auto\" fits it to the gyro's yaw rate)")
    if spec.steering_ratio is not None and not spec.steering_ratio > 0:
        raise _err(source, "steering_ratio", "must be > 0 (about 14-18 for cars) or \"auto\"")
    if spec.tilt is None and spec.tilt_method == "rest" and spec.has_imu and not spec.rest_s > 0:
        raise _err(source, "tilt", "= \"rest\" cannot be estimated with rest_s = 0; use "
                   "\"auto\" (the drive's mean), give tilt = [roll_deg, pitch_deg] or the "
                   "seconds the log starts at rest")
    if spec.can_lag_s is not None and abs(spec.can_lag_s) > MAX_LAG_S:
        raise _err(source, "can_lag_s", f"= {spec.can_lag_s:g} s is beyond +-{MAX_LAG_S:g} s: "
                   "CAN frames reach a logger within tens of milliseconds, so the two streams "
                   "are stamped by different clocks; align the time columns in the file")
    if "compare_cutoff_hz" in data and not spec.compare_cutoff_hz > 0:
        raise _err(source, "compare_cutoff_hz", "must be > 0 (Hz; 2 is the vehicle model's "
                   "band)")
    for key in ("derivative_window_s", "attitude_time_constant_s", "speed_gain"):
        if key in data and not getattr(spec, key) > 0:
            raise _err(source, key, "must be > 0")
    if not spec.format.max_gap_s > 0:
        raise _err(source, "max_gap_s", "must be > 0")


@dataclass(frozen=True)
class RecordingFields:
    """What a ``[recording]`` sets in a scenario."""

    spec: RecordingSpec
    duration: float
    """The log's length unless the scenario gives one (s)."""
    vehicle: Mapping[str, float]
    steering: Steering
    speed: Any = None
    """The recorded speed (vehicle mode) or None."""


def recording_fields(data: Mapping[str, Any], vehicle: Mapping[str, float],
                     duration: float | None, source: str) -> RecordingFields:
    """The scenario fields a recording sets: the steering and speed (vehicle mode), the
    duration, the recording itself; estimates are made (and refused) now."""
    spec = parse(source, data["recording"] if isinstance(data["recording"], dict) else {})
    for key in EXCLUDES[spec.mode]:
        if key in data:
            raise UserError(f"{source or 'scenario'}: [recording] with mode = {spec.mode!r} "
                            f"replaces [{key}]; remove one of them")
    if data.get("coupling", "one-way") != "one-way" and spec.mode == "motion":
        raise UserError(f"{source or 'scenario'}: coupling = 'two-way' cannot act on a "
                        "recorded motion; use one-way with mode = 'motion'")
    spec = replace(spec, vehicle=tuple(sorted(
        (k, v) for k, v in vehicle.items() if k != "initial_speed")))
    log = spec.log()
    _check_cutoff(spec, log)
    from orchestrator.recordings.imu_replay import check_imu

    if spec.mode == "vehicle":
        if "initial_speed" in vehicle:
            raise UserError(f"{source or 'scenario'}: [vehicle] the recording sets the initial "
                            "speed; remove speed_kmh/initial_speed from [vehicle]")
        speed = RecordedSpeed(spec, spec.speed_gain)
        fields = RecordingFields(spec, log.end if duration is None else duration,
                                 {**vehicle, "initial_speed": speed.reference().initial_speed()},
                                 RecordedSteering(kind="recorded", recording=spec), speed)
    else:
        other = sorted(set(vehicle) - {"seat_x", "seat_y", "seat_z"})
        if other:
            raise UserError(f"{source or 'scenario'}: [vehicle] {', '.join(other)}: a motion "
                            "replay has no vehicle model; only seat_x, seat_y, seat_z apply")
        fields = RecordingFields(spec, log.end if duration is None else duration, dict(vehicle),
                                 Steering(kind="none"))
    check_imu(spec, log, source)
    spec.calibration()  # estimates refused now, before any FMU is built
    return fields


def _check_cutoff(spec: RecordingSpec, log: rl.RecordedLog) -> None:
    """A speed cut-off at or above the speed channel's Nyquist frequency filters nothing."""
    if spec.speed_cutoff_hz > 0 and "speed" in log.channels:
        nyquist = 0.5 / float(np.median(np.diff(log.channels["speed"].time)))
        if spec.speed_cutoff_hz >= nyquist:
            raise _err(spec.source, "speed_cutoff_hz", f"= {spec.speed_cutoff_hz:g} Hz is at or "
                       f"above the speed channel's Nyquist frequency ({nyquist:.3g} Hz) and "
                       "would filter nothing; lower it (default 0.7) or set 0 (off)")


def check(scenario: Any) -> None:
    """Cross-field checks of a scenario with a recording (also after ``replace``)."""
    spec, log = scenario.recording, scenario.recording.log()
    if scenario.duration > log.end + 1e-9:
        raise UserError(f"{scenario.source or 'scenario'}: duration = {scenario.duration:g} s "
                        f"is longer than the recording ({log.end:g} s); shorten it or leave "
                        "it out (the recording's length)")
    if spec.mode == "vehicle":
        speed = log.channels["speed"].value
        if (speed < 0).any():
            i = int(np.argmax(speed < 0))
            raise UserError(f"{log.path}: line {log.channels['speed'].lines[i]}: negative "
                            "speed; the vehicle model drives forwards only")
        wheel = log.channels["steering_wheel"]
        cal = spec.calibration()
        road = (wheel.value - cal.offset.value) / cal.ratio.value
        i = int(np.argmax(np.abs(road)))
        if abs(road[i]) > math.radians(45.0):
            raise UserError(f"{log.path}: line {wheel.lines[i]}: the hand-wheel angle "
                            f"{math.degrees(wheel.value[i]):.1f} deg / steering_ratio = "
                            f"{cal.ratio.value:g} is beyond a road wheel's lock (45 deg); "
                            "is steering_ratio (about 14-18) or angle_unit right?")
    nyquist = 0.5 / scenario.output_interval
    if spec.mode == "vehicle" and spec.has_imu and spec.compare_cutoff_hz >= nyquist:
        raise UserError(f"{scenario.source or 'scenario'}: [recording] compare_cutoff_hz = "
                        f"{spec.compare_cutoff_hz:g} Hz is at or above the output rows' "
                        f"Nyquist frequency ({nyquist:g} Hz, output_interval = "
                        f"{scenario.output_interval:g} s); lower it or shorten output_interval")

