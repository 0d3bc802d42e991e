"""The co-simulation master: three FMUs stepped together with FMPy.

Wiring is the connection table of :mod:`orchestrator.cosim.connections`. Each communication step
runs in Gauss-Seidel order, vehicle -> passenger -> SVC, each FMU fed its upstream outputs at
the new time (no lag per link); a Jacobi step (every FMU fed the outputs of the previous step)
is there for comparison. Values move in one ``setReal`` and one ``getReal`` call per FMU and
step. In two-way coupling the passenger's seat reactions reach the vehicle one step late (the
loop is closed explicitly across a step: pythonfmu FMUs cannot roll back, and the passenger
is 5 % of the car's mass, so an iteration would buy nothing; docs/convergence.md, "Two-way
coupling", measures it).

On an FMU error or Ctrl-C the rows computed so far are kept in the result, which says so.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

from orchestrator.cosim import connections as conn
from orchestrator.cosim.fmu_files import resolve_fmu
from orchestrator.cosim.fmu_instance import FmuInstance, deferred_interrupt
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import Scenario, coerce
from orchestrator.inputs.speed_profile import SpeedController
from orchestrator.recordings.recording_link import (
    finish,
    prepare_vehicle,
    vehicle_fmu_name,
    vehicle_parameters,
)

GAUSS_SEIDEL = "gauss-seidel"
JACOBI = "jacobi"


@dataclass
class Result:
    """A co-simulation's recorded outputs, its summary, and whether it ran to the end."""

    scenario: Scenario
    df: pd.DataFrame
    summary: dict[str, Any] = field(default_factory=dict)
    complete: bool = True
    message: str = ""


def role_fmus(scenario: Scenario, fmu_dir: Path) -> dict[str, Path]:
    """The FMU file of each role (orchestrator.cosim.connections.ROLES) for a scenario."""
    return {
        "vehicle": resolve_fmu(vehicle_fmu_name(scenario), fmu_dir),
        "passenger": resolve_fmu(scenario.passenger_fmu, fmu_dir, scenario.base_dir),
        "svc": resolve_fmu("SVC.fmu", fmu_dir),
        **({"controller": resolve_fmu(scenario.controller_fmu, fmu_dir, scenario.base_dir)}
           if scenario.controller_fmu else {}),
    }


def role_parameters(scenario: Scenario) -> dict[str, dict[str, float]]:
    """The scenario's FMU parameter values by role (the SVC set resolved to numbers)."""
    return {"vehicle": vehicle_parameters(scenario), "passenger": dict(scenario.passenger),
            "svc": scenario.svc_parameters(),
            **({"controller": dict(scenario.controller)} if scenario.controller_fmu else {})}


def output_columns(out_names: Mapping[str, list[str]],
                   recorded: Sequence[str] = ()) -> dict[str, dict[str, str]]:
    """Result column of each role's outputs: the output name, or ``role.name`` where two
    roles share it (or it is ``time``, ``steer``, ``ax_cmd`` or another of the vehicle's
    commands ``recorded``, which the master records itself)."""
    count = dict.fromkeys(("time", "steer", "ax_cmd", *recorded), 1)
    for names in out_names.values():
        for n in names:
            count[n] = count.get(n, 0) + 1
    return {role: {n: n if count[n] == 1 else f"{role}.{n}" for n in names}
            for role, names in out_names.items()}


def _speed_controller(scenario: Scenario, times: np.ndarray) -> SpeedController | None:
    """The speed controller of a scenario with a [speed] profile (None without one)."""
    if scenario.speed is None:
        return None
    ref = scenario.speed.reference(scenario.base_dir)
    return SpeedController(ref, scenario.vehicle_params().tau_ax, times, scenario.speed.gain)


def prepare_steering(scenario: Scenario) -> Scenario:
    """Resolve a lat_acc_sine steering into a plain sine by calibrating the vehicle core."""
    st = scenario.steering
    if st.kind != "lat_acc_sine" or st.amplitude_deg:
        return scenario
    from vehicle_fmu.calibration import steer_amplitude_for_lat_acc

    amp = steer_amplitude_for_lat_acc(scenario.vehicle_params(), st.target_lat_acc,
                                      st.frequency_hz)
    import dataclasses

    return dataclasses.replace(scenario, steering=dataclasses.replace(
        st, amplitude_deg=math.degrees(amp)))


def summarize(df: pd.DataFrame, scenario: Scenario) -> dict[str, Any]:
    """MSI milestones and the amplitudes of the periodic part (second half of the ride)."""
    from orchestrator.analysis.head_motion import msi_milestones

    t = df["time"].to_numpy()
    out: dict[str, Any] = msi_milestones(t, df["msi"].to_numpy()) if len(df) else {}
    late = t >= 0.5 * t[-1] if len(t) else t

    def amplitude(column: str, scale: float = 1.0) -> float | None:
        if column not in df or not late.any():
            return None
        y = df[column].to_numpy()[late]
        return float(0.5 * (y.max() - y.min()) * scale)

    for key, column, scale in (
        ("lat_acc_amplitude", "lat_acc", 1.0),
        ("head_roll_amplitude_deg", "head_roll", 180.0 / math.pi),
        ("head_roll_rel_amplitude_deg", "head_roll_rel", 180.0 / math.pi),
        ("roll_amplitude_deg", "roll", 180.0 / math.pi),
        ("steer_amplitude_deg", "steer", 180.0 / math.pi),
        ("seat_ay_amplitude", "seat_ay", 1.0),
        ("long_acc_amplitude", "long_acc", 1.0),
        ("pitch_amplitude_deg", "pitch", 180.0 / math.pi),
        ("seat_ax_amplitude", "seat_ax", 1.0),
    ):
        value = amplitude(column, scale)
        if value is not None:
            out[key] = value
    if "speed" in df and len(df):
        speed = df["speed"].to_numpy()
        out["speed_mean_kmh"] = float(speed.mean() * 3.6)
        out["distance_m"] = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)))
    from orchestrator.analysis.iso2631 import msdv_summary

    out.update(msdv_summary(df))
    if "tracking_error" in df and len(df):
        e = df["tracking_error"].to_numpy()
        out["tracking_error_max_m"] = float(np.max(np.abs(e)))
        out["tracking_error_rms_m"] = float(np.sqrt(np.mean(e * e)))
    out["simulated_s"] = float(t[-1]) if len(t) else 0.0
    out["step_s"] = scenario.step
    out["coupling"] = scenario.coupling
    return out


class _Progress:
    """A tqdm bar for rides that take more than a few seconds; silent otherwise."""

    def __init__(self, total_s: float, enabled: bool) -> None:
        self._bar = None
        if enabled:
            from tqdm import tqdm

            # disable=None: no bar when stderr is not a terminal (logs, CI).
            self._bar = tqdm(total=round(total_s), unit="s sim", delay=2.0, leave=False,
                             dynamic_ncols=True, disable=None)
        self._total = total_s
        self._last = 0

    def update(self, t: float) -> None:
        if self._bar is not None and self._bar.disable and self._last == 0 and t >= 1.0:
            # No bar on a log; it still says that the ride is under way.
            print(f"co-simulating: 1 of {self._total:g} s of ride done", file=sys.stderr,
                  flush=True)
        if self._bar is not None and int(t) > self._last:
            self._bar.update(int(t) - self._last)
            self._last = int(t)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def run_scenario(
    scenario: Scenario | Mapping[str, Any] | str | Path,
    fmu_dir: Path | None = None,
    *,
    method: str = GAUSS_SEIDEL,
    progress: bool = False,
    build: bool = True,
    record_inputs: bool = False,
    fmus: Mapping[str, Path] | None = None,
) -> Result:
    """Co-simulate one scenario through the three FMUs and return its result.

    Pure in the sense sweeps need: scenario in, result out, picklable; the FMUs are built
    into ``fmu_dir`` first when missing or stale (``build=False`` skips that check).
    The summary includes the wall time spent in each FMU (``time_in_<role>_s``); with
    ``record_inputs`` the passenger's inputs are read back and recorded as ``passenger.in.*``
    columns (to show what the master fed it). ``fmus`` gives each role's FMU file
    explicitly (sweep workers use their cached copies) instead of looking in ``fmu_dir``.
    """
    from orchestrator.build import fmu_build

    scenario = prepare_steering(coerce(scenario))
    fmu_dir = Path(fmu_dir) if fmu_dir is not None else fmu_build.default_fmu_dir()
    if build:
        fmu_build.ensure_fmus(fmu_dir)
    if method not in (GAUSS_SEIDEL, JACOBI):
        raise UserError(f"unknown master method {method!r}; use {GAUSS_SEIDEL} or {JACOBI}")
    paths = dict(fmus) if fmus is not None else role_fmus(scenario, fmu_dir)
    from orchestrator.cosim.port_check import check_role

    for role, path in paths.items():
        check_role(path, role)
    if scenario.route is not None:  # the driver last: its columns come after the others'
        from orchestrator.cosim.driver_link import driver_path

        paths["driver"] = driver_path(scenario, fmu_dir)
    wall0 = time.perf_counter()
    fmus: dict[str, FmuInstance] = {}
    try:
        for role, path in paths.items():
            fmus[role] = FmuInstance(path, role)
        # One BLAS thread, as Dask's workers have (its nanny sets OPENBLAS_NUM_THREADS=1):
        # the FMUs' small matrix products then round alike in a worker and in this process.
        with threadpool_limits(limits=1, user_api="blas"):
            result = _cosimulate(scenario, fmus, method, progress, wall0, record_inputs)
        if scenario.recording is not None:  # docs/recorded.md
            finish(result)
        return result
    finally:
        for fmu in fmus.values():
            fmu.close()


def _cosimulate(scenario: Scenario, fmus: dict[str, FmuInstance], method: str,
                progress: bool, wall0: float, record_inputs: bool) -> Result:
    veh, pas, svc = fmus["vehicle"], fmus["passenger"], fmus["svc"]
    for role, values in role_parameters(scenario).items():
        if role in fmus:
            fmus[role].set_parameters(values)
    prepare_vehicle(veh, scenario)

    h = scenario.step
    n_steps = int(round(scenario.duration / h))
    every = int(round(scenario.output_interval / h))
    times = np.arange(n_steps + 1) * h
    steer = scenario.steering.signal(scenario.base_dir)(times).tolist()
    two_way = scenario.coupling == "two-way"
    speed_ctrl = _speed_controller(scenario, times)

    out_names = {role: f.names("output") for role, f in fmus.items()}
    drv = None
    if "driver" in fmus:
        from orchestrator.cosim.driver_link import DriverLink

        drv = DriverLink(fmus["driver"], veh, scenario, out_names["vehicle"])
    v_idx = {n: i for i, n in enumerate(out_names["vehicle"])}
    p_idx = {n: i for i, n in enumerate(out_names["passenger"])}
    vp_src = [v_idx[s] for s in conn.seat_port_sources(v_idx)]
    ps_src = [p_idx[s] for s, _ in conn.PASSENGER_TO_SVC]
    pv_src = [p_idx[s] for s, _ in conn.PASSENGER_TO_VEHICLE]
    ctl = None
    if "controller" in fmus:  # sampled: fed the vehicle's outputs of the step before
        from orchestrator.cosim.controller import ControllerLoop

        ctl = ControllerLoop(fmus["controller"], scenario.controller_fmu, out_names["vehicle"],
                             set(veh.names("input")),
                             h)
        out_names.pop("controller")
    v_cmds = drv.vehicle_inputs if drv else ["steer"] + (["ax_cmd"] if speed_ctrl else [])
    v_in = veh.vrs(v_cmds
                   + ([d for _, d in conn.PASSENGER_TO_VEHICLE] if two_way else [])
                   + (ctl.vehicle_inputs if ctl else []))
    ccmd: list[float] = [0.0] * len(ctl.vehicle_inputs) if ctl else []
    p_in = pas.vrs([d for _, d in conn.VEHICLE_TO_PASSENGER])
    s_in = svc.vrs([d for _, d in conn.PASSENGER_TO_SVC])
    v_out, p_out, s_out = (fmus[r].vrs(out_names[r]) for r in ("vehicle", "passenger", "svc"))

    # Initialisation in dependency order, so every FMU starts from consistent inputs.
    v_set, v_step, v_get = veh.real_setter(v_in), veh.stepper(), veh.real_getter(v_out)
    p_set, p_step, p_get = pas.real_setter(p_in), pas.stepper(), pas.real_getter(p_out)
    s_set, s_step, s_get = svc.real_setter(s_in), svc.stepper(), svc.real_getter(s_out)
    i_speed = out_names["vehicle"].index("speed") if speed_ctrl else 0
    cmd = steer[:1]
    if speed_ctrl:
        cmd.append(speed_ctrl.command(0, scenario.vehicle_params().initial_speed))
    # A driver sees the vehicle's first outputs: the vehicle starts straight, then the driver.
    veh.set_real(v_in[:len(cmd)], cmd)
    veh.initialize(0.0, scenario.duration)
    yv = v_get()
    if drv:
        cmd = drv.initialize(yv, scenario.duration)
    yd = drv.y if drv else []
    if ctl:
        ctl.start(yv, scenario.duration)
    p_set([yv[i] for i in vp_src])
    pas.initialize(0.0, scenario.duration)
    yp = p_get()
    s_set([yp[i] for i in ps_src])
    svc.initialize(0.0, scenario.duration)
    ys = s_get()
    # The sedan's mass already carries its occupants; only the passenger's dynamic reaction
    # is fed back, so the car starts at its own static equilibrium.
    rest = [yp[i] for i in pv_src]

    columns = ["time", *v_cmds] + [c for cols in output_columns(out_names, v_cmds).values()
                                   for c in cols.values()] + (ctl.columns if ctl else [])
    yc = ctl.row() if ctl else []
    extra: list[float] = []
    if record_inputs:
        columns += [f"passenger.in.{d}" for _, d in conn.VEHICLE_TO_PASSENGER]
        p_inputs = pas.real_getter(p_in)
        extra = p_inputs()
    n_rows = n_steps // every + 1
    record = np.full((n_rows, len(columns)), np.nan)
    record[0] = [0.0, *cmd, *yv, *yp, *ys, *yd, *yc, *extra]
    row = 1
    spent = [0.0, 0.0, 0.0, 0.0]
    clock = time.perf_counter
    jacobi = method == JACOBI
    bar = _Progress(scenario.duration, progress and n_steps > 50_000)
    complete, message, k = True, "", 0
    with deferred_interrupt() as interrupted:
        try:
            for k in range(n_steps):
                if interrupted:
                    raise KeyboardInterrupt
                t = k * h
                if drv:  # stepped first, seeing the vehicle at t (docs/routes.md)
                    cmd = drv.step(t, h, yv)
                    yd = drv.y
                elif speed_ctrl:  # fed the vehicle's speed of the step before
                    cmd = [steer[k + 1], speed_ctrl.command(k + 1, yv[i_speed])]
                else:
                    cmd = [steer[k + 1]]
                if ctl:
                    c_0 = clock()
                    ccmd = ctl.step(t, yv)
                    yc = ctl.row()
                    spent[3] += clock() - c_0
                if two_way:
                    v_set([*cmd, *[yp[i] - r for i, r in zip(pv_src, rest)], *ccmd])
                else:
                    v_set([*cmd, *ccmd])
                if jacobi:  # every FMU fed the outputs of the previous step
                    p_set([yv[i] for i in vp_src])
                    s_set([yp[i] for i in ps_src])
                c0 = clock()
                v_step(t, h)
                yv = v_get()
                c1 = clock()
                if not jacobi:  # Gauss-Seidel: fed the upstream outputs at the new time
                    p_set([yv[i] for i in vp_src])
                p_step(t, h)
                yp = p_get()
                c2 = clock()
                if not jacobi:
                    s_set([yp[i] for i in ps_src])
                s_step(t, h)
                ys = s_get()
                spent[0] += c1 - c0
                spent[1] += c2 - c1
                spent[2] += clock() - c2
                if (k + 1) % every == 0:
                    if record_inputs:
                        extra = p_inputs()
                    record[row] = [(k + 1) * h, *cmd, *yv, *yp, *ys, *yd, *yc, *extra]
                    row += 1
                    if row % 64 == 0:
                        bar.update((k + 1) * h)
        except KeyboardInterrupt:
            complete = False
            message = (f"interrupted by the user at t = {k * h:.6g} s; results up to then "
                       "are kept")
        except Exception as exc:  # noqa: BLE001 - FMPy raises FMICallException/OSError
            complete = False
            who = [f"{role}: {f.last_message()}" for role, f in fmus.items() if f.messages]
            message = (f"co-simulation stopped at t = {k * h:.6g} s: {exc}. "
                       f"{' '.join(who) or 'No FMU logged a reason.'} Results up to then are "
                       "kept.")
        finally:
            bar.close()
    df = pd.DataFrame(record[:row], columns=columns)
    summary = summarize(df, scenario)
    summary["wall_time_s"] = time.perf_counter() - wall0
    summary["complete"] = complete
    for role, seconds in zip(("vehicle", "passenger", "svc"), spent):
        summary[f"time_in_{role}_s"] = seconds
    if ctl:
        from orchestrator.cosim.controller import effort_summary

        summary["time_in_controller_s"] = spent[3]
        summary.update(effort_summary(df, ctl.clipped_steps, h))
    return Result(scenario, df, summary, complete, message)
