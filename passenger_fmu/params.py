"""Parameters of the 12-DOF seated-passenger model.

Single source of truth: ``passenger_fmu/parameters.toml``, written by ``python -m
passenger_fmu.fit --write``. The dataclass defaults below are read from that file when this
module is imported, so ``PassengerParams() == default_params()`` and a refit changes both. The
file also records, per parameter, where the number comes from (``[sources]``) and the fit's
targets and achieved values (``[fit]``).

Mass scaling rule. Module masses are the de Leva (1996) fractions times ``body_mass``; the roll
inertias are mass times a fixed radius of gyration; lengths are kept. The stiffnesses and
dampings are stated for ``reference_body_mass`` and scaled by ``body_mass /
reference_body_mass``. With lengths kept, the mass, elastic, damping and gravity (P-delta)
matrices then all scale by the same factor, so a heavier passenger has the same natural
frequencies, damping ratios and quasi-static lean, and apparent masses scale with body mass.
That is what the normalised apparent-mass data the fit targets describe (resonance frequency
only weakly dependent on body mass); it is a modelling choice, not a fitted effect.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

#: The stored, fitted parameter set (package data).
PARAMETER_FILE = Path(__file__).with_name("parameters.toml")

#: Module names, bottom to top (Wu & Qiu's B3, B2, B1, H).
MODULES: tuple[str, ...] = ("pelvis", "lower_torso", "upper_torso", "head")

#: Compliant elements: four joints up the stack and the backrest (on the lower torso).
ELEMENTS: tuple[str, ...] = ("seat", "lumbar", "thoracic", "neck", "back")

#: Directions of each element: lateral (y), vertical (z) and torsional (roll).
DIRECTIONS: tuple[str, ...] = ("y", "z", "roll")

_UNIT_K = {"y": "N/m", "z": "N/m", "roll": "N*m/rad"}
_UNIT_C = {"y": "N*s/m", "z": "N*s/m", "roll": "N*m*s/rad"}
_ELEMENT_TEXT = {
    "seat": "seat pan - pelvis/buttocks (B3)",
    "lumbar": "pelvis (B3) - lower torso (B2)",
    "thoracic": "lower torso (B2) - upper torso (B1)",
    "neck": "upper torso (B1) - head (H)",
    "back": "seat back - lower torso (B2), at backrest_height",
}


def _read_stored(path: Path) -> dict[str, float]:
    # A missing or broken file must not make the package unimportable: the fit script that
    # regenerates it imports this module. The NaN defaults then fail validate() by name.
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError):
        return {}
    table = data.get("parameters", {})
    return {k: float(v) for k, v in table.items() if isinstance(v, (int, float))}


_STORED = _read_stored(PARAMETER_FILE)


def _stored(name: str) -> float:
    return _STORED.get(name, math.nan)


def _p(name: str, unit: str, doc: str) -> Any:
    return field(default=_stored(name), metadata={"unit": unit, "doc": doc})


def _k(element: str, direction: str) -> Any:
    name = f"k_{element}_{direction}"
    what = {"y": "lateral", "z": "vertical", "roll": "torsional (roll)"}[direction]
    return _p(name, _UNIT_K[direction],
              f"{what} stiffness, {_ELEMENT_TEXT[element]}, at reference_body_mass")


def _c(element: str, direction: str) -> Any:
    name = f"c_{element}_{direction}"
    what = {"y": "lateral", "z": "vertical", "roll": "torsional (roll)"}[direction]
    return _p(name, _UNIT_C[direction],
              f"{what} damping, {_ELEMENT_TEXT[element]}, at reference_body_mass")


@dataclass(frozen=True)
class PassengerParams:
    """Every parameter of the passenger model, SI units (unit and text in field metadata).

    Defaults are the stored set of ``parameters.toml`` (sources in its ``[sources]`` table).
    """

    body_mass: float = _p("body_mass", "kg", "passenger body mass")
    reference_body_mass: float = _p(
        "reference_body_mass", "kg",
        "body mass for which the stiffness and damping values are stated")
    gravity: float = _p("gravity", "m/s2", "magnitude of gravity")

    mass_frac_head: float = _p("mass_frac_head", "1", "head + neck mass / body mass")
    mass_frac_upper_trunk: float = _p(
        "mass_frac_upper_trunk", "1", "upper trunk mass / body mass (module B1)")
    mass_frac_arms: float = _p(
        "mass_frac_arms", "1", "both arms mass / body mass, carried by the upper torso B1")
    mass_frac_middle_trunk: float = _p(
        "mass_frac_middle_trunk", "1", "middle trunk mass / body mass (module B2)")
    mass_frac_lower_trunk: float = _p(
        "mass_frac_lower_trunk", "1", "lower trunk (pelvis) mass / body mass (module B3)")
    mass_frac_thighs_on_seat: float = _p(
        "mass_frac_thighs_on_seat", "1",
        "share of both thighs' mass that the seat pan carries / body mass, in module B3")

    height_pelvis: float = _p("height_pelvis", "m", "height of module B3 (seat pan to omphalion)")
    height_lower_torso: float = _p(
        "height_lower_torso", "m", "height of module B2 (omphalion to xiphion)")
    height_upper_torso: float = _p(
        "height_upper_torso", "m", "height of module B1 (xiphion to cervicale)")
    height_head: float = _p("height_head", "m", "height of module H (cervicale to vertex)")

    gyration_pelvis: float = _p(
        "gyration_pelvis", "m", "roll radius of gyration of B3 about its centre")
    gyration_lower_torso: float = _p(
        "gyration_lower_torso", "m", "roll radius of gyration of B2 about its centre")
    gyration_upper_torso: float = _p(
        "gyration_upper_torso", "m", "roll radius of gyration of B1 (with arms) about its centre")
    gyration_head: float = _p("gyration_head", "m", "roll radius of gyration of H about its centre")

    backrest_height: float = _p(
        "backrest_height", "m", "height of the backrest contact on B2 above the seat pan")

    k_seat_y: float = _k("seat", "y")
    k_seat_z: float = _k("seat", "z")
    k_seat_roll: float = _k("seat", "roll")
    k_lumbar_y: float = _k("lumbar", "y")
    k_lumbar_z: float = _k("lumbar", "z")
    k_lumbar_roll: float = _k("lumbar", "roll")
    k_thoracic_y: float = _k("thoracic", "y")
    k_thoracic_z: float = _k("thoracic", "z")
    k_thoracic_roll: float = _k("thoracic", "roll")
    k_neck_y: float = _k("neck", "y")
    k_neck_z: float = _k("neck", "z")
    k_neck_roll: float = _k("neck", "roll")
    k_back_y: float = _k("back", "y")
    k_back_z: float = _k("back", "z")
    k_back_roll: float = _k("back", "roll")

    c_seat_y: float = _c("seat", "y")
    c_seat_z: float = _c("seat", "z")
    c_seat_roll: float = _c("seat", "roll")
    c_lumbar_y: float = _c("lumbar", "y")
    c_lumbar_z: float = _c("lumbar", "z")
    c_lumbar_roll: float = _c("lumbar", "roll")
    c_thoracic_y: float = _c("thoracic", "y")
    c_thoracic_z: float = _c("thoracic", "z")
    c_thoracic_roll: float = _c("thoracic", "roll")
    c_neck_y: float = _c("neck", "y")
    c_neck_z: float = _c("neck", "z")
    c_neck_roll: float = _c("neck", "roll")
    c_back_y: float = _c("back", "y")
    c_back_z: float = _c("back", "z")
    c_back_roll: float = _c("back", "roll")

    # -- derived quantities -------------------------------------------------------------
    @property
    def mass_scale(self) -> float:
        """Factor applied to the stated stiffnesses and dampings (body / reference mass)."""
        return self.body_mass / self.reference_body_mass

    @property
    def module_masses(self) -> tuple[float, float, float, float]:
        """Masses of (pelvis B3, lower torso B2, upper torso B1, head H), kg."""
        m = self.body_mass
        return (
            m * (self.mass_frac_lower_trunk + self.mass_frac_thighs_on_seat),
            m * self.mass_frac_middle_trunk,
            m * (self.mass_frac_upper_trunk + self.mass_frac_arms),
            m * self.mass_frac_head,
        )

    @property
    def module_heights(self) -> tuple[float, float, float, float]:
        """Heights of (B3, B2, B1, H), m."""
        return (self.height_pelvis, self.height_lower_torso, self.height_upper_torso,
                self.height_head)

    @property
    def roll_inertias(self) -> tuple[float, float, float, float]:
        """Roll moments of inertia of (B3, B2, B1, H) about their centres, kg*m^2."""
        radii = (self.gyration_pelvis, self.gyration_lower_torso, self.gyration_upper_torso,
                 self.gyration_head)
        return tuple(m * r * r for m, r in zip(self.module_masses, radii))  # type: ignore[return-value]

    @property
    def supported_mass(self) -> float:
        """Mass the seat carries (all four modules), kg."""
        return float(sum(self.module_masses))

    def stiffness(self, element: str, direction: str) -> float:
        """Effective stiffness of an element (stated value times ``mass_scale``)."""
        return getattr(self, f"k_{element}_{direction}") * self.mass_scale

    def damping(self, element: str, direction: str) -> float:
        """Effective damping of an element (stated value times ``mass_scale``)."""
        return getattr(self, f"c_{element}_{direction}") * self.mass_scale

    # -- checks -------------------------------------------------------------------------
    def validate(self) -> PassengerParams:
        """Return self if the parameters are physical, else raise ``ValueError`` naming why.

        Checks every field is finite, masses/lengths positive, stiffness/damping
        non-negative, the geometry consistent, and that the mass matrix M and the stiffness
        matrix including the gravity geometric stiffness, K + K_g, are positive definite (the
        stacked inverted pendulum stands up under its own weight).
        """
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(
                    f"PassengerParams.{f.name}={value!r} is not a number; give a real value "
                    f"in {f.metadata.get('unit', 'SI units')}.")
            if not math.isfinite(value):
                hint = (" (the stored file passenger_fmu/parameters.toml is missing or lacks "
                        "it: run `python -m passenger_fmu.fit --write`)"
                        if f.name not in _STORED else "")
                raise ValueError(
                    f"PassengerParams.{f.name}={value!r} is not finite{hint}; give a finite "
                    f"value in {f.metadata.get('unit', 'SI units')}.")
        positive = ("body_mass", "reference_body_mass", "gravity", "height_pelvis",
                    "height_lower_torso", "height_upper_torso", "height_head",
                    "gyration_pelvis", "gyration_lower_torso", "gyration_upper_torso",
                    "gyration_head", "backrest_height")
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ValueError(
                    f"PassengerParams.{name}={getattr(self, name)!r} must be > 0 "
                    f"({self._unit(name)}); use a positive value.")
        for f in dataclasses.fields(self):
            if f.name.startswith("mass_frac_") and getattr(self, f.name) < 0.0:
                raise ValueError(
                    f"PassengerParams.{f.name}={getattr(self, f.name)!r} is a negative mass "
                    "fraction; use a value in [0, 1].")
            if f.name.startswith("k_") and getattr(self, f.name) < 0.0:
                raise ValueError(
                    f"PassengerParams.{f.name}={getattr(self, f.name)!r} is a negative "
                    f"stiffness ({self._unit(f.name)}); use a value >= 0 (0 removes the "
                    "spring).")
            if f.name.startswith("c_") and getattr(self, f.name) < 0.0:
                raise ValueError(
                    f"PassengerParams.{f.name}={getattr(self, f.name)!r} is a negative "
                    f"damping ({self._unit(f.name)}); use a value >= 0.")
        fractions = sum(getattr(self, f.name) for f in dataclasses.fields(self)
                        if f.name.startswith("mass_frac_"))
        if fractions > 1.0:
            raise ValueError(
                f"PassengerParams mass_frac_* sum to {fractions:.4g} > 1: the modules would "
                "outweigh the body; reduce the fractions.")
        lo = self.height_pelvis
        hi = lo + self.height_lower_torso
        if not lo <= self.backrest_height <= hi:
            raise ValueError(
                f"PassengerParams.backrest_height={self.backrest_height!r} m lies outside the "
                f"lower torso B2 ({lo:.4g} m to {hi:.4g} m above the seat pan) that the "
                "backrest supports; use a height within that range.")
        self._check_matrices()
        return self

    def _unit(self, name: str) -> str:
        for f in dataclasses.fields(self):
            if f.name == name:
                return str(f.metadata.get("unit", ""))
        return ""

    def _check_matrices(self) -> None:
        # Imported here: core imports this module for PassengerParams.
        from .core import DOF_NAMES, assemble

        mats = assemble(self)
        masses = np.diag(mats.M)
        for name, value in zip(DOF_NAMES, masses):
            if not value > 0.0:
                raise ValueError(
                    f"mass matrix M is not positive definite: the inertia of DOF {name} is "
                    f"{value!r}; give the module a positive mass fraction and radius of "
                    "gyration.")
        k_total = mats.K + mats.G
        evals, evecs = np.linalg.eigh(0.5 * (k_total + k_total.T))
        if evals[0] <= 0.0:
            dominant = DOF_NAMES[int(np.argmax(np.abs(evecs[:, 0])))]
            k_elastic_min = float(np.linalg.eigvalsh(mats.K)[0])
            cause = ("the gravity geometric (P-delta) stiffness exceeds the torsional "
                     "stiffnesses: the stacked body buckles under its own weight; increase "
                     "the k_*_roll values"
                     if k_elastic_min > 0.0 else
                     "the elastic stiffness is singular (a mechanism: some DOF has no spring "
                     "path to the seat); give the elements in that direction a positive "
                     "stiffness")
            raise ValueError(
                f"stiffness matrix K + K_g (elastic plus gravity geometric stiffness) is not "
                f"positive definite (smallest eigenvalue {evals[0]:.4g}, mode dominated by "
                f"{dominant}): {cause}.")

    # -- files --------------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path: str | Path) -> PassengerParams:
        """Parameters from a TOML file: its ``[parameters]`` table (or top-level keys).

        Keys not given keep the stored defaults; unknown keys raise ``ValueError``.
        """
        with Path(path).open("rb") as fh:
            data = tomllib.load(fh)
        table = data.get("parameters", data)
        return cls.from_mapping(table)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> PassengerParams:
        """Parameters from a name -> value mapping; unknown names raise ``ValueError``."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(k for k, v in values.items()
                         if k not in names and not isinstance(v, Mapping))
        if unknown:
            raise ValueError(
                f"unknown passenger parameter(s) {', '.join(unknown)}; valid names are the "
                "fields of PassengerParams.")
        return cls(**{k: float(v) for k, v in values.items() if k in names})

    def as_dict(self) -> dict[str, float]:
        """Field name -> value, in field order."""
        return {f.name: float(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def to_toml(self, path: str | Path | None = None,
                extra: Mapping[str, Any] | None = None, header: str = "") -> str:
        """TOML text with a ``[parameters]`` table (and ``extra`` tables); written if ``path``."""
        tables: dict[str, Any] = {"parameters": self.as_dict()}
        if extra:
            tables.update(extra)
        text = dump_toml(tables, header=header)
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text


def default_params() -> PassengerParams:
    """The stored, fitted parameter set of ``parameters.toml`` (validated)."""
    return PassengerParams.from_toml(PARAMETER_FILE).validate()


# -- a small TOML writer (tomllib only reads; keeps the project free of tomli_w) ------------
def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # repr round-trips a float exactly
    if isinstance(value, str):
        escaped = value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{escaped}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def _bare_key(key: str) -> str:
    ok = key and all(ch.isalnum() or ch in "_-" for ch in key)
    return key if ok else _toml_value(key)


def dump_toml(tables: Mapping[str, Any], header: str = "") -> str:
    """Serialise nested mappings of scalars/lists to TOML (tables in insertion order)."""
    lines: list[str] = [f"# {line}".rstrip() for line in header.splitlines()]

    def emit(prefix: str, table: Mapping[str, Any]) -> None:
        scalars = {k: v for k, v in table.items() if not isinstance(v, Mapping)}
        subtables = {k: v for k, v in table.items() if isinstance(v, Mapping)}
        if prefix and (scalars or not subtables):
            if lines:
                lines.append("")
            lines.append(f"[{prefix}]")
        for k, v in scalars.items():
            lines.append(f"{_bare_key(k)} = {_toml_value(v)}")
        for k, v in subtables.items():
            emit(f"{prefix}.{_bare_key(k)}" if prefix else _bare_key(k), v)

    emit("", tables)
    return "\n".join(lines) + "\n"
