"""Motion sickness from recorded head motion: a CSV fed through the SVC FMU with FMPy.

The CSV has a ``time`` column (s) and the six head-motion columns of the SVC FMU's inputs:
``f_x, f_y, f_z`` (specific force, m/s^2, head axes, upright at rest (0, 0, 9.81)) and
``omega_x, omega_y, omega_z`` (angular velocity, rad/s). A header may carry the unit in
brackets, ``f_x [m/s2]``; a unit that is not the SI one is refused with the conversion to make
(docs/head_motion.md explains how to convert a typical IMU log).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from orchestrator.cosim.fmu_instance import FmuInstance, deferred_interrupt
from orchestrator.errors import SimulationError, UserError
from orchestrator.inputs.text_files import read_csv

SVC_INPUTS = ("f_x", "f_y", "f_z", "omega_x", "omega_y", "omega_z")
_SI = {
    "time": "s", **dict.fromkeys(SVC_INPUTS[:3], "m/s2"), **dict.fromkeys(SVC_INPUTS[3:], "rad/s")
}
_SPELLINGS = {"m/s2": {"m/s2", "m/s^2", "m/s²", "m s-2", "m.s-2"}, "rad/s": {"rad/s", "rad s-1"},
              "s": {"s", "sec"}}
_HINTS = {
    "g": "multiply by 9.81 to get m/s2",
    "deg/s": "multiply by pi/180 = 0.0174533 to get rad/s",
    "ms": "divide by 1000 to get s",
}
_HEADER = re.compile(r"^\s*([A-Za-z_]\w*)\s*(?:[\[(]\s*([^\])]*)\s*[\])])?\s*$")


def read_head_motion(path: Path) -> pd.DataFrame:
    """Read and check a head-motion CSV; returns columns ``time`` and :data:`SVC_INPUTS`."""
    path = Path(path)
    raw = read_csv(path, "head-motion file")
    columns = {}
    for header in raw.columns:
        match = _HEADER.match(str(header))
        if not match:
            continue
        name, unit = match.group(1), match.group(2)
        if name == "t":
            name = "time"
        if name not in _SI:
            continue
        if unit is not None and unit.strip() not in _SPELLINGS[_SI[name]]:
            hint = _HINTS.get(unit.strip(), f"convert it to {_SI[name]}")
            raise UserError(
                f"{path}: column {header!r} is in {unit.strip()!r}, not SI ({_SI[name]}); "
                f"{hint}, and label it [{_SI[name]}]."
            )
        columns[name] = header
    missing = [n for n in ("time", *SVC_INPUTS) if n not in columns]
    if missing:
        raise UserError(
            f"{path}: missing column {', '.join(missing)}; expected time, "
            f"{', '.join(SVC_INPUTS)} (found {', '.join(map(str, raw.columns))})"
        )
    df = pd.DataFrame({n: pd.to_numeric(raw[columns[n]], errors="coerce")
                       for n in ("time", *SVC_INPUTS)})
    bad = ~np.isfinite(df.to_numpy())
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise UserError(
            f"{path}: row {row + 2} (line of the file), column {columns[df.columns[col]]!r} is "
            f"not a finite number ({raw[columns[df.columns[col]]].iloc[row]!r}); fill or drop "
            "that row."
        )
    if len(df) < 2:
        raise UserError(f"{path}: needs at least two rows of samples")
    dt = np.diff(df["time"].to_numpy())
    if (dt <= 0).any():
        row = int(np.argmax(dt <= 0)) + 1
        raise UserError(
            f"{path}: time does not increase at row {row + 2} of the file "
            f"({df['time'].iloc[row - 1]} s then {df['time'].iloc[row]} s); sort the samples "
            "and remove duplicates."
        )
    return df


def drive_fmu(
    fmu_path: Path,
    time: np.ndarray,
    inputs: dict[str, np.ndarray],
    outputs: Sequence[str],
    parameters: dict[str, float] | None = None,
) -> pd.DataFrame:
    """Step one FMU through a table of inputs; one row of outputs per sample time.

    The inputs of row k are set before the step that ends at ``time[k]`` (the FMUs hold them
    first-order, docs/architecture.md), and the first row is the initial input.
    If a step fails the error carries the rows computed so far as ``partial``.
    """
    time = np.asarray(time, dtype=float)
    names = list(inputs)
    table = np.column_stack([np.asarray(inputs[n], dtype=float) for n in names])
    # Rows collected as lists and made one array at the end: a numpy row assignment per
    # step would cost about a tenth of an SVC step.
    rows_out: list[list[float]] = []
    with FmuInstance(fmu_path, Path(fmu_path).stem) as fmu:
        vin, vout = fmu.vrs(names), fmu.vrs(outputs)
        fmu.set_parameters(parameters or {})
        set_real, do_step, get_real = fmu.real_setter(vin), fmu.stepper(), fmu.real_getter(vout)
        set_real(table[0].tolist())
        fmu.initialize(float(time[0]), float(time[-1]))
        keep = rows_out.append
        keep(get_real())
        rows = table.tolist()
        times = time.tolist()
        k = 1
        try:
            with deferred_interrupt() as interrupted:
                for k in range(1, len(times)):
                    if interrupted:
                        raise KeyboardInterrupt
                    set_real(rows[k])
                    do_step(times[k - 1], times[k] - times[k - 1])
                    keep(get_real())
        except (Exception, KeyboardInterrupt) as exc:  # noqa: BLE001 - FMPy raises several
            partial = _frame(rows_out[:k], outputs)
            partial.insert(0, "time", time[:k])
            reason = ("interrupted by the user" if isinstance(exc, KeyboardInterrupt)
                      else f"{exc}. {fmu.last_message()}")
            raise SimulationError(
                f"{Path(fmu_path).name} stopped at t={times[k - 1]:.6g} s: {reason}", partial,
            ) from None
    df = _frame(rows_out, outputs)
    df.insert(0, "time", time)
    return df


def _frame(rows: list[list[float]], outputs: Sequence[str]) -> pd.DataFrame:
    return pd.DataFrame(np.array(rows, dtype=float).reshape(-1, len(outputs)),
                        columns=list(outputs))


def msi_from_head_motion(
    df: pd.DataFrame, svc_fmu: Path, parameters: dict[str, float] | None = None
) -> pd.DataFrame:
    """MSI and conflict time series for a checked head-motion table, and the SVC's true
    gravity in head axes ``g_x, g_y, g_z`` (for the ISO 2631-1 dose, :func:`dose_summary`)."""
    return drive_fmu(
        svc_fmu, df["time"].to_numpy(), {n: df[n].to_numpy() for n in SVC_INPUTS},
        ("msi", "conflict", "g_x", "g_y", "g_z"), parameters,
    )


def dose_summary(df: pd.DataFrame, result: pd.DataFrame) -> dict[str, object]:
    """ISO 2631-1 head dose values (orchestrator.analysis.iso2631) of a record and its SVC
    result."""
    from orchestrator.analysis.iso2631 import head_summary

    return head_summary(df["time"].to_numpy(), [df[n].to_numpy() for n in SVC_INPUTS[:3]],
                        [result[n].to_numpy() for n in ("g_x", "g_y", "g_z")])


def msi_milestones(time: np.ndarray, msi: np.ndarray) -> dict[str, float]:
    """MSI (%) at the end and at 30, 60 and 120 min where the record reaches them."""
    out = {"msi_final": float(msi[-1])}
    for minutes in (30, 60, 120):
        t = minutes * 60.0
        if time[-1] >= t - 1e-9:
            out[f"msi_{minutes}min"] = float(np.interp(t, time, msi))
    return out
