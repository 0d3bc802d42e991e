"""Checks of a scenario file's values, shared by every table's parser: each error names the
file, the key and the fix."""

from __future__ import annotations

import difflib
import math
from typing import Any

from orchestrator.errors import UserError


def where(source: str, key: str) -> str:
    """``file: key``, the prefix of every message about a scenario's value."""
    return f"{source or 'scenario'}: {key}"


def unknown(source: str, section: str, key: str, known: set[str]) -> UserError:
    """The error for a key a table does not have, with the nearest known one."""
    near = difflib.get_close_matches(key, sorted(known), n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    place = f"[{section}] " if section else ""
    return UserError(f"{source or 'scenario'}: unknown key {place}{key!r}{hint}; known keys: "
                     f"{', '.join(sorted(known))}")


def check_keys(source: str, section: str, table: dict[str, Any], known: set[str]) -> None:
    """Refuse a key of ``table`` that is not ``known``."""
    for key in table:
        if key not in known:
            raise unknown(source, section, key, known)


def number(source: str, key: str, value: Any, lo: float | None = None,
           lo_open: bool = False) -> float:
    """A finite number (not a bool), at least (or above, ``lo_open``) ``lo`` when given."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"{where(source, key)} must be a number, not {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise UserError(f"{where(source, key)} must be finite, not {value!r}")
    if lo is not None and (value <= lo if lo_open else value < lo):
        raise UserError(f"{where(source, key)} = {value!r} must be {'>' if lo_open else '>='} "
                        f"{lo}")
    return value


def table(source: str, key: str, value: Any) -> dict[str, Any]:
    """A TOML table (a dict)."""
    if not isinstance(value, dict):
        raise UserError(f"{where(source, key)} must be a table ([{key}] or {{...}}), "
                        f"not {value!r}")
    return value


def numbers(source: str, key: str, value: Any) -> dict[str, float]:
    """A table of numbers."""
    return {k: number(source, f"{key}.{k}", v) for k, v in table(source, key, value).items()}


def fmu_path(source: str, key: str, value: Any, example: str) -> str:
    """The path of an .fmu file."""
    if not isinstance(value, str) or not value.endswith(".fmu"):
        raise UserError(f"{where(source, key)} must be the path of an .fmu file (e.g. "
                        f"\"{example}\"), not {value!r}")
    return value
