"""Sweep files: a base scenario, overrides, axes and a design, resolved into checked rides.

A sweep file (docs/sweeps.md)::

    scenario = "../scenarios/case2-2.toml"      # relative to the sweep file
    [overrides]                                  # applied to every ride
    duration = 600.0
    [axes]                                       # dotted scenario keys
    "vehicle.speed_kmh" = [40.0, 50.0, 60.0]
    "steering.amplitude_deg" = { start = 2.0, stop = 8.0, num = 4 }
    [design]
    kind = "grid"          # grid | random | lhs | sobol | sobol-sensitivity | morris
    samples = 64           # for sampled designs
    seed = 1
    metric = "msi_final"   # for sensitivity and the report plots
    [engine]               # optional
    timeout_s = 3600.0     # per ride
    [results]              # optional
    series = ["time", "msi"]

Every ride is the base scenario's TOML data with the overrides and the axis values written
into it, parsed by :func:`orchestrator.inputs.scenario.from_dict`, so every scenario key (and every
key the scenario loader learns later) can be swept and is checked the same way. All rides are
resolved and checked before any runs.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import hashlib
import itertools
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from orchestrator.errors import UserError
from orchestrator.inputs.scenario import Scenario, from_dict, read_toml

GRID, RANDOM, LHS, SOBOL = "grid", "random", "lhs", "sobol"
SOBOL_SA, MORRIS = "sobol-sensitivity", "morris"
DESIGNS = (GRID, RANDOM, LHS, SOBOL, SOBOL_SA, MORRIS)
SENSITIVITY = (SOBOL_SA, MORRIS)
DISTRIBUTIONS = ("uniform", "normal", "choice")

#: Test-only keys (``test.action``, ``test.function``, ``test.x1``...), honoured only when
#: this environment variable is "1" on the client and on the workers; see docs/sweeps.md.
TEST_HOOKS_ENV = "MSCOSIM_TEST_HOOKS"
TEST_PREFIX = "test."

_TOP_KEYS = {"scenario", "overrides", "axes", "design", "engine", "results"}
_DESIGN_KEYS = {"kind", "samples", "seed", "metric", "levels"}
_ENGINE_KEYS = {"timeout_s", "retries"}
_RESULTS_KEYS = {"series"}
#: A ride that runs longer than this (s) is stopped and recorded as a timeout.
DEFAULT_TIMEOUT_S = 3600.0
#: Dask task retries for a ride that raised or whose worker died (once: a crash caused by
#: the machine gets a second chance, a deterministic one costs one more ride).
DEFAULT_RETRIES = 1


def test_hooks_enabled() -> bool:
    return os.environ.get(TEST_HOOKS_ENV) == "1"


@dataclass(frozen=True)
class Axis:
    """One swept key: explicit values (lists, ranges) or a distribution (sampled designs)."""

    key: str
    values: tuple[Any, ...] = ()
    """The values of a list or a range; for sampled designs, the choices."""
    distribution: str = ""
    """uniform | normal | choice for sampled designs ("" for a list)."""
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    sd: float = math.nan

    def from_unit(self, u: float) -> Any:
        """The axis value at a point u in [0, 1) of the unit interval (inverse CDF)."""
        if self.distribution == "uniform":
            return float(self.low + u * (self.high - self.low))
        if self.distribution == "normal":
            from scipy.stats import norm

            return float(norm.ppf(min(max(u, 1e-12), 1 - 1e-12), self.mean, self.sd))
        # choice (and a list or range in a sampled design): equal weight per value
        return self.values[min(int(u * len(self.values)), len(self.values) - 1)]


@dataclass(frozen=True)
class Design:
    kind: str = GRID
    samples: int = 0
    seed: int = 0
    metric: str = "msi_final"
    levels: int = 4
    """Morris grid levels (SALib's num_levels)."""


@dataclass(frozen=True)
class Ride:
    """One resolved ride: its position in the design, the swept values and the scenario."""

    index: int
    values: Mapping[str, Any]
    scenario: Scenario
    test: Mapping[str, Any] = field(default_factory=dict)
    """Test-only keys (``test.*``) with the ``test.`` prefix removed."""
    unit: tuple[float, ...] = ()
    """The design point in the unit hypercube (sampled designs)."""


@dataclass(frozen=True)
class SweepSpec:
    path: Path
    base: Mapping[str, Any]
    """The base scenario's TOML data."""
    base_source: str
    overrides: Mapping[str, Any]
    """Dotted key -> value."""
    axes: tuple[Axis, ...]
    design: Design
    timeout_s: float = DEFAULT_TIMEOUT_S
    retries: int = DEFAULT_RETRIES
    series: tuple[str, ...] = ("time", "msi")

    @property
    def axis_keys(self) -> list[str]:
        return [a.key for a in self.axes]


# -- reading ---------------------------------------------------------------------------------


def _err(path: Path, what: str) -> UserError:
    return UserError(f"{path}: {what}")


def _unknown(path: Path, section: str, key: str, known: set[str]) -> UserError:
    near = difflib.get_close_matches(key, sorted(known), n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    where = f"[{section}] " if section else ""
    return _err(path, f"unknown key {where}{key!r}{hint}; known keys: {', '.join(sorted(known))}")


def _table(path: Path, data: Mapping[str, Any], key: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise _err(path, f"{key} must be a table ([{key}]), not {value!r}")
    return value


def _flatten(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested tables to dotted keys (``{"vehicle": {"speed_kmh": 50}}`` -> vehicle.speed_kmh)."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict) and value:
            out.update(_flatten(value, dotted + "."))
        else:
            out[dotted] = value
    return out


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _range_values(path: Path, key: str, spec: Mapping[str, Any]) -> tuple[float, ...]:
    where = f"axis {key!r}"
    for name in ("start", "stop"):
        if not _is_number(spec.get(name)):
            raise _err(path, f"{where}: {name} must be a finite number, not "
                       f"{spec.get(name)!r}")
    start, stop = float(spec["start"]), float(spec["stop"])
    if "num" in spec and "step" in spec:
        raise _err(path, f"{where}: give num or step, not both")
    if "num" in spec:
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise _err(path, f"{where}: num must be a whole number >= 1, not {num!r}")
        if num == 1 and start != stop:
            raise _err(path, f"{where}: num = 1 with start != stop; give a list of one value")
        return tuple(float(v) for v in np.linspace(start, stop, num))
    if "step" in spec:
        step = spec["step"]
        if not _is_number(step) or step == 0:
            raise _err(path, f"{where}: step must be a non-zero number, not {step!r}")
        if (stop - start) * step < 0:
            raise _err(path, f"{where}: step {step} goes away from stop {stop}; flip its sign")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        return tuple(float(start + i * step) for i in range(n))
    return ()


def _axis(path: Path, key: str, spec: Any) -> Axis:
    if isinstance(spec, list):
        if not spec:
            raise _err(path, f"axis {key!r} is empty; give at least one value")
        if len(set(map(repr, spec))) != len(spec):
            raise _err(path, f"axis {key!r} repeats a value: {spec!r}")
        return Axis(key, tuple(spec))
    if not isinstance(spec, dict):
        raise _err(path, f"axis {key!r} must be a list, a range {{start, stop, num|step}} or a "
                   f"distribution {{distribution = ...}}, not {spec!r}")
    if "distribution" in spec:
        return _distribution(path, key, spec)
    known = {"start", "stop", "num", "step"}
    for k in spec:
        if k not in known:
            raise _unknown(path, f"axes.{key}", k, known | {"distribution"})
    values = _range_values(path, key, spec)
    if not values and ("num" in spec or "step" in spec):
        raise _err(path, f"axis {key!r} is empty")
    # {start, stop} alone: a uniform distribution between them (sampled designs).
    if not values:
        return Axis(key, (), "uniform", low=float(spec["start"]), high=float(spec["stop"]))
    return Axis(key, values, low=min(values), high=max(values))


def _distribution(path: Path, key: str, spec: Mapping[str, Any]) -> Axis:
    kind = spec["distribution"]
    required = {"uniform": ("low", "high"), "normal": ("mean", "sd"), "choice": ("values",)}
    if kind not in required:
        raise _err(path, f"axis {key!r}: distribution {kind!r} must be one of "
                   f"{', '.join(DISTRIBUTIONS)}")
    for k in spec:
        if k != "distribution" and k not in required[kind]:
            raise _unknown(path, f"axes.{key}", k, set(required[kind]) | {"distribution"})
    for k in required[kind]:
        if k not in spec:
            raise _err(path, f"axis {key!r}: a {kind} distribution needs {k}")
    if kind == "choice":
        values = spec["values"]
        if not isinstance(values, list) or not values:
            raise _err(path, f"axis {key!r}: choice needs a non-empty list of values")
        return Axis(key, tuple(values), "choice")
    for k in required[kind]:
        if not _is_number(spec[k]):
            raise _err(path, f"axis {key!r}: {k} must be a finite number, not {spec[k]!r}")
    if kind == "uniform":
        if not spec["low"] < spec["high"]:
            raise _err(path, f"axis {key!r}: low must be < high")
        return Axis(key, (), "uniform", low=float(spec["low"]), high=float(spec["high"]))
    if spec["sd"] <= 0:
        raise _err(path, f"axis {key!r}: sd must be > 0")
    return Axis(key, (), "normal", mean=float(spec["mean"]), sd=float(spec["sd"]))


def _design(path: Path, data: Mapping[str, Any]) -> Design:
    d = _table(path, data, "design")
    for k in d:
        if k not in _DESIGN_KEYS:
            raise _unknown(path, "design", k, _DESIGN_KEYS)
    kind = d.get("kind", GRID)
    if kind not in DESIGNS:
        raise _err(path, f"design.kind = {kind!r} must be one of {', '.join(DESIGNS)}")
    samples, seed, levels = d.get("samples", 0), d.get("seed", 0), d.get("levels", 4)
    for name, value, lo in (("samples", samples, 0), ("seed", seed, 0), ("levels", levels, 2)):
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            raise _err(path, f"design.{name} must be a whole number >= {lo}, not {value!r}")
    if kind != GRID and samples < 1:
        raise _err(path, f"design.samples is required (>= 1) for a {kind} design")
    metric = d.get("metric", "msi_final")
    if not isinstance(metric, str) or not metric:
        raise _err(path, "design.metric must be the name of a summary key, e.g. msi_final")
    return Design(kind, samples, seed, metric, levels)


def read_sweep(path: str | Path) -> SweepSpec:
    """Read a sweep file and its base scenario (not yet resolved into rides)."""
    path = Path(path)
    data = read_toml(path, "sweep file")
    for key in data:
        if key not in _TOP_KEYS:
            raise _unknown(path, "", key, _TOP_KEYS)
    if not isinstance(data.get("scenario"), str):
        raise _err(path, "scenario = \"...\" (the base scenario file, relative to the sweep "
                   "file) is required")
    base_path = (path.parent / data["scenario"]).resolve()
    if not base_path.is_file():
        raise _err(path, f"base scenario {data['scenario']!r} ({base_path}) does not exist")
    base = read_toml(base_path, "base scenario")
    overrides = _flatten(_table(path, data, "overrides"))
    axes_data = _table(path, data, "axes")
    if not axes_data:
        raise _err(path, "[axes] is empty; name at least one scenario key to sweep")
    axes = tuple(_axis(path, k, v) for k, v in axes_data.items())
    for key in [*overrides, *axes_data]:
        if key.startswith(TEST_PREFIX) and not test_hooks_enabled():
            raise _err(path, f"unknown key {key!r} (test.* keys are test-only: honoured only "
                       f"with {TEST_HOOKS_ENV}=1)")
    design = _design(path, data)
    engine = _table(path, data, "engine")
    for k in engine:
        if k not in _ENGINE_KEYS:
            raise _unknown(path, "engine", k, _ENGINE_KEYS)
    timeout = engine.get("timeout_s", DEFAULT_TIMEOUT_S)
    if not _is_number(timeout) or timeout <= 0:
        raise _err(path, f"engine.timeout_s must be a number of seconds > 0, not {timeout!r}")
    retries = engine.get("retries", DEFAULT_RETRIES)
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise _err(path, f"engine.retries must be a whole number >= 0, not {retries!r}")
    results = _table(path, data, "results")
    for k in results:
        if k not in _RESULTS_KEYS:
            raise _unknown(path, "results", k, _RESULTS_KEYS)
    series = results.get("series", ["time", "msi"])
    if not isinstance(series, list) or not all(isinstance(c, str) for c in series):
        raise _err(path, "results.series must be a list of column names (or [] for none)")
    return SweepSpec(path, base, str(base_path), overrides, axes, design, float(timeout),
                     retries, tuple(series))


# -- designs ---------------------------------------------------------------------------------


def salib_problem(axes: Sequence[Axis]) -> dict[str, Any]:
    """SALib's problem on the unit hypercube; axes map unit points to values themselves
    (Sobol' indices do not change under a monotone map of each input)."""
    return {"num_vars": len(axes), "names": [a.key for a in axes],
            "bounds": [[0.0, 1.0]] * len(axes)}


def unit_points(spec: SweepSpec) -> np.ndarray:
    """The design's points in the unit hypercube, one row per ride (sampled designs)."""
    d, design = len(spec.axes), spec.design
    n, seed = design.samples, design.seed
    if design.kind == RANDOM:
        return np.random.default_rng(seed).random((n, d))
    if design.kind == LHS:
        from scipy.stats import qmc

        return qmc.LatinHypercube(d, rng=seed).random(n)
    if design.kind == SOBOL:
        from scipy.stats import qmc

        return qmc.Sobol(d, rng=seed).random(n)
    if design.kind == SOBOL_SA:
        from SALib.sample import sobol

        return sobol.sample(salib_problem(spec.axes), n, calc_second_order=False, seed=seed)
    from SALib.sample import morris

    return morris.sample(salib_problem(spec.axes), n, num_levels=design.levels, seed=seed)


def planned_rides(spec: SweepSpec) -> int:
    """How many rides the design has, without making them."""
    d, n, kind = len(spec.axes), spec.design.samples, spec.design.kind
    if kind == GRID:
        return math.prod(len(a.values) for a in spec.axes if a.values)
    if kind == SOBOL_SA:
        return n * (d + 2)  # Saltelli's scheme, first and total order
    if kind == MORRIS:
        return n * (d + 1)  # one trajectory of d + 1 points per sample
    return n


def design_values(spec: SweepSpec) -> tuple[list[dict[str, Any]], list[tuple[float, ...]]]:
    """(values of each ride by axis key, unit points) in design order."""
    if spec.design.kind == GRID:
        for a in spec.axes:
            if not a.values:
                raise _err(spec.path, f"axis {a.key!r} is a {a.distribution} distribution; a "
                           "grid needs lists or ranges with num or step")
        combos = itertools.product(*(a.values for a in spec.axes))
        return [dict(zip(spec.axis_keys, c)) for c in combos], []
    if spec.design.kind in SENSITIVITY:
        for a in spec.axes:
            if a.distribution == "choice" or (a.values and not all(map(_is_number, a.values))):
                raise _err(spec.path, f"axis {a.key!r}: sensitivity designs need numeric axes "
                           "(a range or a uniform or normal distribution)")
    points = unit_points(spec)
    rows = []
    for p in points:
        rows.append({a.key: _continuous(a).from_unit(float(u)) for a, u in zip(spec.axes, p)})
    return rows, [tuple(map(float, p)) for p in points]


def _continuous(a: Axis) -> Axis:
    # A numeric range in a sampled design spans [low, high] continuously.
    if a.values and not a.distribution and all(map(_is_number, a.values)) and len(a.values) > 1:
        return dataclasses.replace(a, distribution="uniform")
    return a


# -- resolving -------------------------------------------------------------------------------

#: Keys that are two spellings of one parameter: setting one removes the other.
_ALIASES = {"vehicle.speed_kmh": "vehicle.initial_speed",
            "vehicle.initial_speed": "vehicle.speed_kmh"}


def apply(data: Mapping[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """A deep copy of scenario data with dotted-key values written into it."""
    out = copy.deepcopy(dict(data))
    for key, value in values.items():
        if key.startswith(TEST_PREFIX):
            continue
        alias = _ALIASES.get(key)
        if alias:
            section, name = alias.split(".", 1)
            if isinstance(out.get(section), dict):
                out[section].pop(name, None)
        parts = key.split(".")
        node = out
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise UserError(f"{key!r}: {part!r} is not a table in the scenario")
            node = child
        node[parts[-1]] = value
    return out


def _describe(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in values.items())


def resolve(spec: SweepSpec, fmu_dir: Path | None = None) -> list[Ride]:
    """Every ride of the sweep, each checked as a scenario; the first bad one is named."""
    base = apply(spec.base, spec.overrides)
    try:
        base_scenario = from_dict(base, spec.base_source)
    except UserError as exc:
        raise UserError(f"{spec.path}: the base scenario with the overrides is invalid: "
                        f"{exc}") from None
    rows, points = design_values(spec)
    rides = []
    for i, values in enumerate(rows):
        try:
            scenario = from_dict(apply(base, values), spec.base_source)
        except UserError as exc:
            raise UserError(f"{spec.path}: ride {i} ({_describe(values)}) is invalid: {exc}"
                            ) from None
        test = {k[len(TEST_PREFIX):]: v for k, v in {**spec.overrides, **values}.items()
                if k.startswith(TEST_PREFIX)}
        rides.append(Ride(i, values, scenario, test, points[i] if points else ()))
    if fmu_dir is not None:
        check_fmus(spec, rides, base_scenario, Path(fmu_dir))
    return rides


def check_fmus(spec: SweepSpec, rides: Sequence[Ride], base: Scenario, fmu_dir: Path) -> None:
    """Each ride's passenger FMU exists and knows its passenger parameters."""
    from orchestrator.cosim.fmu_files import resolve_fmu
    from orchestrator.cosim.fmu_instance import load_model_description

    known: dict[str, set[str]] = {}
    for ride in rides:
        s = ride.scenario
        if ride.test.get("function"):
            continue
        try:
            path = resolve_fmu(s.passenger_fmu, fmu_dir, s.base_dir)
        except UserError as exc:
            raise UserError(f"{spec.path}: ride {ride.index} ({_describe(ride.values)}): {exc}"
                            ) from None
        if str(path) not in known:
            md = load_model_description(path)
            known[str(path)] = {v.name for v in md.modelVariables if v.causality == "parameter"}
        for name in s.passenger:
            if name not in known[str(path)]:
                raise UserError(f"{spec.path}: ride {ride.index} ({_describe(ride.values)}): "
                                f"{path.name} has no parameter {name!r}; its parameters: "
                                f"{', '.join(sorted(known[str(path)]))}")


def ride_key(scenario: Scenario, guids: Mapping[str, str], test: Mapping[str, Any]) -> str:
    """A digest of what determines a ride's result: the resolved scenario (not its name or
    file), a steering table's content, the FMU GUIDs and any test-only keys."""
    fields = dataclasses.asdict(scenario)
    for k in ("name", "description", "source"):
        fields.pop(k)
    if scenario.steering.kind == "table":
        table = (scenario.base_dir or Path()) / scenario.steering.file
        fields["steering_table_sha256"] = hashlib.sha256(table.read_bytes()).hexdigest()
    doc = {"scenario": fields, "fmus": dict(sorted(guids.items())), "test": dict(test)}
    text = json.dumps(doc, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:20]
