"""ISO 2631-1 motion sickness dose value (MSDV) with the frequency weighting Wf.

ISO 2631-1:1997, clause 6.4 and Annexes A and D: the inertial acceleration (gravity removed,
m/s^2) is weighted with Wf, a_w(t); the dose is MSDV = sqrt(integral of a_w^2 dt) (m/s^1.5);
the percentage of adults (mixed sexes) who may vomit is about MSI_ISO = K_m MSDV_z with
K_m = 1/3 (Annex D, from Lawther & Griffin 1987, exposures of about 20 min to 6 h).

Wf is the product of the standard's second-order sections (s = j omega, omega_i = 2 pi f_i),
gain K = 1. The upward step is written with unit gain at high frequency, which reproduces the
tabulated values of ISO 8041-1:2017 Table B.5 (|Wf| = 0.9928 at 0.1995 Hz, 0.02352 at 1 Hz);
scaling it to unit gain at DC (a factor (omega6/omega5)^2 = 2.56) is a common slip.

Discretisation: the exact zero-order-hold equivalent of the whole eighth-order filter, as
second-order sections. Its magnitude differs from the analog filter by the hold's
sinc(pi f / fs): below 1 Hz the error is at most 1 - sinc(pi 1 Hz / fs), 1.64 % at 10 Hz and
0.0164 % at 100 Hz (tests/test_iso2631.py measures it). Bilinear sections pre-warped at their
own frequencies were measured at 9.5 % at 10 Hz (the frequency warp on Wf's steep skirt), the
first-order hold at twice the ZOH error (its triangle's sinc^2).

Wf is defined for vertical motion only. Applied to fore-aft (x) and lateral (y) motion it is an
extension of the standard (horizontal oscillation sickens at similar magnitudes near 0.2 Hz:
Griffin & Mills 2002; Donohew & Griffin 2004 propose a lateral weighting without published
coefficients); the results say so wherever they appear.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import pandas as pd
from scipy import linalg, signal

from orchestrator.errors import UserError


@dataclass(frozen=True)
class Section:
    """One second-order section N(s)/D(s), coefficients of s^2, s, 1 (ISO 2631-1 Annex A)."""

    name: str
    num: tuple[float, float, float]
    den: tuple[float, float, float]


def _w(f_hz: float) -> float:
    return 2.0 * math.pi * f_hz


#: Corner frequencies (Hz) and quality factors of Wf, ISO 2631-1:1997 Annex A.
F1, Q1 = 0.08, 1.0 / math.sqrt(2.0)  # band-limit high-pass
F2, Q2 = 0.63, 1.0 / math.sqrt(2.0)  # band-limit low-pass
F4, Q4 = 0.25, 0.86  # acceleration-velocity transition (f3 infinite)
F5, Q5 = 0.0625, 0.80  # upward step, numerator
F6, Q6 = 0.10, 0.80  # upward step, denominator
K = 1.0  # gain of Wf

SECTIONS: tuple[Section, ...] = (
    Section("band-limit high-pass", (1.0, 0.0, 0.0), (1.0, _w(F1) / Q1, _w(F1) ** 2)),
    Section("band-limit low-pass", (0.0, 0.0, _w(F2) ** 2), (1.0, _w(F2) / Q2, _w(F2) ** 2)),
    Section("a-v transition", (0.0, 0.0, _w(F4) ** 2), (1.0, _w(F4) / Q4, _w(F4) ** 2)),
    Section("upward step", (1.0, _w(F5) / Q5, _w(F5) ** 2), (1.0, _w(F6) / Q6, _w(F6) ** 2)),
)

#: %/(m/s^1.5): MSI_ISO = K_M * MSDV_z, adults of both sexes (ISO 2631-1 Annex D).
K_M = 1.0 / 3.0
#: Lowest sampling rate accepted (Hz): the discretisation error up to 1 Hz is then <= 1.64 %.
MIN_RATE_HZ = 10.0
#: Largest spread of the sample intervals around their mean, relative (timestamp jitter).
UNIFORM_TOLERANCE = 0.01
#: The label that goes with every horizontal dose value.
HORIZONTAL_NOTE = ("msdv_x, msdv_y (and seat_): Wf applied to fore-aft and lateral motion, an "
                   "extension of ISO 2631-1, which defines Wf for vertical motion only")

HEAD_FORCE = ("head_fx", "head_fy", "head_fz")
HEAD_GRAVITY = ("g_x", "g_y", "g_z")
SEAT_ACC = ("seat_ax", "seat_ay", "seat_az")
#: Standard gravity (m/s^2), the value the project's passengers and the SVC use.
GRAVITY = 9.81


def wf_response(f_hz: float | np.ndarray) -> np.ndarray:
    """Complex frequency response of the analog Wf at ``f_hz`` (Hz)."""
    s = 1j * _w(1.0) * np.asarray(f_hz, dtype=float)
    h = np.full(s.shape, K, dtype=complex)
    for sec in SECTIONS:
        h = h * np.polyval(sec.num, s) / np.polyval(sec.den, s)
    return h


def wf_state_space() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of Wf: the sections in series, each in controllable canonical form."""
    a, b = np.zeros((0, 0)), np.zeros((0, 1))
    c, d = np.zeros((1, 0)), np.array([[K]])
    for sec in SECTIONS:
        (n2_, n1_, n0_), (_, d1_, d0_) = sec.num, sec.den
        # Written out: signal.tf2ss warns on the leading zero coefficients of the low-passes.
        a2 = np.array(((-d1_, -d0_), (1.0, 0.0)))
        b2 = np.array(((1.0,), (0.0,)))
        c2 = np.array(((n1_ - n2_ * d1_, n0_ - n2_ * d0_),))
        d2 = np.array(((n2_,),))
        n1, n2 = a.shape[0], a2.shape[0]
        a_new = np.zeros((n1 + n2, n1 + n2))
        a_new[:n1, :n1], a_new[n1:, n1:], a_new[n1:, :n1] = a, a2, b2 @ c
        a, b, c, d = a_new, np.vstack((b, b2 @ d)), np.hstack((d2 @ c, c2)), d2 @ d
    return a, b, c, d


@lru_cache(maxsize=16)
def wf_sos(fs_hz: float) -> np.ndarray:
    """Exact zero-order-hold equivalent of Wf at ``fs_hz`` as second-order sections.

    The transfer-function route loses the zeros at 100 Hz (they cluster at z = 1 within
    omega T), so poles come from the analog sections (z = exp(p T)) and zeros from the
    Rosenbrock pencil of the discrete system in delta form ((Phi - I)/T), which is well
    conditioned; the gain matches the discrete state-space response at 0.2 Hz. The sections
    omit the hold's one-sample delay (phase only).
    """
    t = 1.0 / fs_hz
    a, b, c, d = wf_state_space()
    n = a.shape[0]
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, c, d), t, method="zoh")
    a_delta, b_delta = (ad - np.eye(n)) / t, bd / t
    pencil = np.block([[a_delta, b_delta], [cd, dd]])
    ev = linalg.eigvals(pencil, linalg.block_diag(np.eye(n), np.zeros((1, 1))))
    zeros = 1.0 + t * ev[np.isfinite(ev) & (np.abs(ev) < 1e6 / t)]
    poles = np.exp(t * np.concatenate([np.roots(sec.den) for sec in SECTIONS]))
    sos = signal.zpk2sos(zeros, poles, 1.0)
    f0 = 0.2
    z0 = np.exp(2j * math.pi * f0 * t)
    delta0 = (z0 - 1.0) / t
    h_ss = (cd @ np.linalg.solve(delta0 * np.eye(n) - a_delta, b_delta) + dd)[0, 0]
    _, h_sos = signal.sosfreqz(sos, worN=[f0], fs=fs_hz)
    # zpk2sos pads a zero at z = 0, which takes out the ZOH's one-sample delay: the ratio is
    # exp(-j omega T), a phase that MSDV does not see, and the gain is its modulus.
    sos[0, :3] *= abs(h_ss / h_sos[0])
    return sos


def sampling_interval(time: Sequence[float] | np.ndarray) -> float:
    """The sample interval (s) of ``time``; UserError unless uniform and at least 10 Hz."""
    t = np.asarray(time, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise UserError("the ISO 2631-1 dose needs a time series of at least two samples")
    if not np.all(np.isfinite(t)):
        raise UserError(f"time sample {int(np.argmax(~np.isfinite(t)))} is not finite; "
                        "fill or drop it")
    dt = np.diff(t)
    mean = (t[-1] - t[0]) / (len(t) - 1)
    worst = int(np.argmax(np.abs(dt - mean)))
    if not mean > 0.0 or abs(dt[worst] - mean) > UNIFORM_TOLERANCE * mean:
        raise UserError(
            f"samples are not evenly spaced (interval {dt[worst]:.6g} s at t = {t[worst]:.6g} "
            f"s, {mean:.6g} s on average); the Wf filter needs a uniform rate: resample the "
            "record onto a uniform time grid (e.g. linear interpolation)")
    if mean > (1.0 + 1e-9) / MIN_RATE_HZ:
        raise UserError(
            f"sampled at {1.0 / mean:.3g} Hz; the ISO 2631-1 dose needs at least "
            f"{MIN_RATE_HZ:g} Hz (Wf reaches 1 Hz; the discretisation error there is then "
            "<= 1.64 %): record or resample at 10 Hz or more (in a scenario, "
            "output_interval <= 0.1 s)")
    return float(mean)


def weighted(time: Sequence[float] | np.ndarray, acc: Sequence[float] | np.ndarray
             ) -> np.ndarray:
    """a_w(t) (m/s^2): ``acc`` (inertial, gravity removed, m/s^2) weighted with Wf.

    The filter starts at rest (zero state), which is right for an acceleration that is 0 at
    rest; a signal with gravity left in would ring through the high-pass for minutes.
    """
    dt = sampling_interval(time)
    a = np.asarray(acc, dtype=float)
    if a.shape != np.shape(time):
        raise UserError(f"acceleration has {a.shape} samples, time {np.shape(time)}; give one "
                        "acceleration per time sample")
    if not np.all(np.isfinite(a)):
        k = int(np.argmax(~np.isfinite(a)))
        raise UserError(f"acceleration sample {k} (t = {np.asarray(time)[k]:.6g} s) is not "
                        "finite; fill or drop it")
    return signal.sosfilt(wf_sos(round(1.0 / dt, 9)), a)


def running_msdv(time: Sequence[float] | np.ndarray, acc: Sequence[float] | np.ndarray
                 ) -> np.ndarray:
    """MSDV (m/s^1.5) from the start to each sample: sqrt of the trapezoidal integral of a_w^2."""
    aw2 = weighted(time, acc) ** 2
    dt = sampling_interval(time)
    return np.sqrt(np.concatenate(([0.0], np.cumsum(0.5 * dt * (aw2[1:] + aw2[:-1])))))


def msdv(time: Sequence[float] | np.ndarray, acc: Sequence[float] | np.ndarray) -> float:
    """MSDV = sqrt(integral a_w^2 dt) over the whole record (m/s^1.5)."""
    return float(running_msdv(time, acc)[-1])


def msi_iso(msdv_z: float | np.ndarray) -> float | np.ndarray:
    """Percentage who may vomit, K_m MSDV_z with K_m = 1/3 (ISO 2631-1 Annex D) (%)."""
    return K_M * msdv_z


def dose_values(time: np.ndarray, acc: Mapping[str, np.ndarray], prefix: str = ""
                ) -> dict[str, float]:
    """``{prefix}msdv_<axis>`` for each axis given, and ``{prefix}msi_iso`` from z."""
    out = {f"{prefix}msdv_{axis}": msdv(time, a) for axis, a in acc.items()}
    if f"{prefix}msdv_z" in out:
        out[f"{prefix}msi_iso"] = float(msi_iso(out[f"{prefix}msdv_z"]))
    return out


def head_acceleration(f: Sequence[np.ndarray], g: Sequence[np.ndarray]
                      ) -> dict[str, np.ndarray]:
    """Head inertial acceleration a = f - g (m/s^2, head axes) by axis: specific force minus
    the gravity reaction in head axes (:func:`head_gravity`, or the SVC state g)."""
    return {axis: np.asarray(f[i], float) - np.asarray(g[i], float)
            for i, axis in enumerate("xyz")}


def head_summary(time: np.ndarray, f: Sequence[np.ndarray], g: Sequence[np.ndarray]
                 ) -> dict[str, Any]:
    """Head dose values (``msdv_x/y/z``, ``msi_iso``); never raises: a record the dose
    cannot be computed for gives ``msdv_note`` saying why."""
    try:
        out: dict[str, Any] = dose_values(np.asarray(time, float), head_acceleration(f, g))
    except UserError as exc:
        return {"msdv_note": f"ISO 2631-1 dose not computed: {exc}"}
    out["msdv_xy_note"] = HORIZONTAL_NOTE
    return out


ATTITUDE = ("passenger head attitude: g (-sin theta, cos theta sin phi, cos theta cos phi) "
            "of head_pitch theta and head_roll phi")
INTEGRATED = "SVC g_x, g_y, g_z (integrated from the head angular velocity)"


def head_gravity(df: pd.DataFrame) -> tuple[list[np.ndarray] | None, str]:
    """Gravity reaction in head axes (m/s^2) for a co-simulation result, and its source.

    The project's passengers tilt gravity by the head's absolute pitch theta, then roll phi,
    so g (-sin theta, cos theta sin phi, cos theta cos phi) is exactly the gravity in their
    head specific force (head_pitch taken as 0 for a passenger without it). The
    SVC's g, integrated from the sampled head angular velocity, drifts over a long ride: on
    CASE2-2 it turns about the pitch axis by a full turn in 2 h (docs/iso2631.md), so it is
    used only for a passenger without ``head_roll``.
    """
    if "head_roll" in df:
        roll = df["head_roll"].to_numpy()
        pitch = df["head_pitch"].to_numpy() if "head_pitch" in df else np.zeros_like(roll)
        gc = GRAVITY * np.cos(pitch)
        return [-GRAVITY * np.sin(pitch), gc * np.sin(roll), gc * np.cos(roll)], ATTITUDE
    if all(c in df for c in HEAD_GRAVITY):
        return [df[c].to_numpy() for c in HEAD_GRAVITY], INTEGRATED
    return None, ""


def _largest_angle_deg(u: Sequence[np.ndarray], v: Sequence[np.ndarray]) -> float:
    dot = sum(a * b for a, b in zip(u, v))
    norm = np.sqrt(sum(a * a for a in u) * sum(b * b for b in v))
    return float(np.degrees(np.max(np.arccos(np.clip(dot / norm, -1.0, 1.0)))))


def msdv_summary(df: pd.DataFrame) -> dict[str, Any]:
    """Dose values of a co-simulation result at the head and the seat (summary.json keys).

    Head: a = head_f - g, head axes (``head_f*`` of the passenger; g from
    :func:`head_gravity`; ``svc_g_drift_deg`` is the largest angle between it and the SVC's).
    Seat: ``seat_a*`` of the vehicle (inertial, vehicle axes). Never raises (the ride is
    already computed): what cannot be computed is explained in ``msdv_note``.
    """
    if len(df) < 2:
        return {}
    t = df["time"].to_numpy()
    notes = []
    out: dict[str, Any] = {}
    gravity, source = head_gravity(df)
    if all(c in df for c in HEAD_FORCE) and gravity is not None:
        head = head_summary(t, [df[c].to_numpy() for c in HEAD_FORCE], gravity)
        notes += [head.pop("msdv_note")] if "msdv_note" in head else []
        out.update(head, msdv_head_gravity=source)
        if all(c in df for c in HEAD_GRAVITY) and source == ATTITUDE:
            out["svc_g_drift_deg"] = _largest_angle_deg(
                gravity, [df[c].to_numpy() for c in HEAD_GRAVITY])
    else:
        notes.append("head dose not computed: no head_roll (passenger) nor g_x, g_y, g_z (SVC) "
                     "to remove gravity from the head specific force")
    seat = {axis: df[c].to_numpy() for axis, c in zip("xyz", SEAT_ACC) if c in df}
    try:
        out.update(dose_values(t, seat, "seat_"))
    except UserError as exc:
        notes.append(f"seat dose not computed: {exc}")
    if any(k.endswith(("msdv_x", "msdv_y")) for k in out):
        out["msdv_xy_note"] = HORIZONTAL_NOTE
    if notes:
        out["msdv_note"] = "; ".join(dict.fromkeys(notes))
    return out


def summary_lines(s: Mapping[str, Any]) -> list[str]:
    """Printable lines of the dose values in a summary (empty if there are none)."""
    lines = []
    for where, p in (("head", ""), ("seat", "seat_")):
        if f"{p}msdv_z" in s:
            line = (f"  ISO 2631-1 at the {where}: MSDV_z = {s[f'{p}msdv_z']:.3f} m/s^1.5, "
                    f"MSI_ISO = MSDV_z/3 = {s[f'{p}msi_iso']:.2f} %")
            if f"{p}msdv_x" in s and f"{p}msdv_y" in s:
                line += (f"; MSDV_x = {s[f'{p}msdv_x']:.3f}, MSDV_y = {s[f'{p}msdv_y']:.3f} "
                         "m/s^1.5 (Wf on horizontal axes: an extension of the standard)")
            lines.append(line)
    if "msdv_note" in s:
        lines.append(f"  {s['msdv_note']}")
    return lines


def msi_overlay(time: np.ndarray, acc_z: np.ndarray, where: str
                ) -> dict[str, tuple[str, list[tuple[str, np.ndarray]]]]:
    """Running MSI_ISO (%) as a line for the MSI panel of a plot (orchestrator.analysis.plots), or
    nothing when the record does not allow the dose."""
    try:
        running = msi_iso(running_msdv(time, acc_z))
    except UserError:
        return {}
    label = (f"ISO 2631-1 MSDV_z/3 at the {where} (MSDV_z = {3.0 * running[-1]:.2f} m/s^1.5; "
             "Annex D: 20 min to 6 h)")
    return {"msi": ("SVC model", [(label, running)])}


def ride_overlay(df: pd.DataFrame) -> dict[str, tuple[str, list[tuple[str, np.ndarray]]]]:
    """:func:`msi_overlay` for a co-simulation result (head, else seat)."""
    if len(df) < 2:
        return {}
    t = df["time"].to_numpy()
    gravity, _ = head_gravity(df)
    if "head_fz" in df and gravity is not None:
        return msi_overlay(t, df["head_fz"].to_numpy() - gravity[2], "head")
    if "seat_az" in df:
        return msi_overlay(t, df["seat_az"].to_numpy(), "seat")
    return {}
