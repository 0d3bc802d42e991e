"""The FMUs in a C host: the Reference-FMUs simulator ``fmusim`` (no Python inside; the FMU
binary starts its own interpreter, environment from orchestrator.cosim.c_host), and many
instantiate/step/free cycles in one FMPy process.

``fmusim`` is ``$MSCOSIM_FMUSIM``, else ``fmusim`` on PATH, else the copy CI places beside the
checkout; absent, these tests skip locally and fail on CI (``CI=true``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu

from orchestrator.cosim import c_host

ROOT = Path(__file__).resolve().parent.parent
CI_FMUSIM = ROOT.parent / "shared" / "tools" / "fmusim"  # where CI puts it

#: Every FMU the project builds (the cycle test runs each one).
FMUS = ("Vehicle", "Passenger12DOF", "SVC", "PassengerRigid", "PassengerHeadRoll",
        "PassengerDriver", "Driver", "PassiveController", "ActiveRollController",
        "TiltingSeatController")
#: A parameter value each FMU must refuse (unphysical), as NAME=VALUE. The passive controller
#: has no parameter to refuse.
REFUSED = {"Vehicle": "mu=-1", "Passenger12DOF": "body_mass=-75", "SVC": "tau=-1",
           "PassengerRigid": "mass=-1", "PassengerHeadRoll": "zeta=-1", "PassengerDriver": "gain=5",
           "Driver": "preview_time=-1", "ActiveRollController": "roll_moment_peak=-1",
           "TiltingSeatController": "compensation=5"}
#: The driver needs a route (a String parameter): a straight 100 m road at 10 m/s.
DRIVER_ROUTE = ("s,x,y,heading,curvature,speed,accel\n0,0,0,0,0,10,0\n"
                "100,100,0,0,0,10,0\n")
#: fmusim processes per FMU: each loads, steps and frees it once (0.4-1 s of CPU each on
#: this project's 2-core CI machine; MSCOSIM_C_HOST_CYCLES lowers it while iterating).
CYCLES = int(os.environ.get("MSCOSIM_C_HOST_CYCLES", "100"))
CRASH_SIGNS = ("corrupted", "Segmentation", "double free", "free():", "Aborted", "Fatal")


@pytest.fixture(scope="module")
def fmusim() -> Path:
    path = c_host.fmusim_path(CI_FMUSIM)
    if path is None:
        reason = (f"fmusim not found (${c_host.FMUSIM_ENV}, PATH, {CI_FMUSIM}); set "
                  f"{c_host.FMUSIM_ENV} to the Reference-FMUs fmusim executable")
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    return path


def _run(fmusim: Path, fmu: Path, out: Path, stop: float, *extra: str):
    cmd = [str(fmusim), "--interface-type", "cs", "--stop-time", f"{stop:g}",
           "--output-interval", "0.01", "--output-file", str(out), *extra, str(fmu)]
    return subprocess.run(cmd, env=c_host.c_host_env(), capture_output=True, text=True,
                          timeout=120)


def _refused_args(identifier: str) -> list[str]:
    name, value = REFUSED[identifier].split("=")
    return ["--start-value", name, value]


def _refused(identifier: str, i: int) -> bool:
    return identifier in REFUSED and i % 5 == 4  # every fifth run with a refused parameter


@pytest.mark.slow
def test_load_step_free_cycles_exit_0_every_time(fmusim, fmu_dir, tmp_path):
    def cycle(job: tuple[str, int]) -> tuple[str, int, int, str, float]:
        identifier, i = job
        out = tmp_path / f"{identifier}_{i}.csv"
        route = ["--start-value", "route", DRIVER_ROUTE] if identifier == "Driver" else []
        proc = _run(fmusim, fmu_dir / f"{identifier}.fmu", out, 0.05, *route,
                    *(_refused_args(identifier) if _refused(identifier, i) else []))
        last = pd.read_csv(out)["time"].iloc[-1] if out.is_file() else np.nan
        return identifier, i, proc.returncode, proc.stdout + proc.stderr, last

    jobs = [(identifier, i) for identifier in FMUS for i in range(CYCLES)]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(cycle, jobs))
    assert len(results) == CYCLES * len(FMUS)
    for identifier, i, code, text, last in results:
        assert code == 0, f"{identifier} run {i}: exit {code}: {text[-500:]}"
        assert not any(sign in text for sign in CRASH_SIGNS), f"{identifier} run {i}: {text}"
        if _refused(identifier, i):
            assert f"[Error] {identifier}: invalid parameter" in text, text
            assert last == 0.0  # the first step is discarded: nothing after t = 0
        else:
            assert last == pytest.approx(0.05), text


def test_refused_parameter_is_an_error_the_host_prints_with_logging_off(fmusim, fmu_dir,
                                                                         tmp_path):
    proc = _run(fmusim, fmu_dir / "Vehicle.fmu", tmp_path / "o.csv", 1.0,
                "--start-value", "mu", "-1", "--log-fmi-calls")
    text = proc.stdout + proc.stderr
    assert "[Error] Vehicle: invalid parameter: VehicleParams.mu = -1.0: must be > 0" in text
    # pythonfmu cannot return fmi2Error from exitInitializationMode without crashing; the
    # refusal shows as the error message and a discarded first step (fmusim still exits 0).
    assert "fmi2ExitInitializationMode() -> OK" in text
    assert "fmi2DoStep(currentCommunicationPoint=0, " in text and "-> Discard" in text
    assert proc.returncode == 0


def test_failed_step_is_an_error_naming_the_input(fmusim, fmu_dir, tmp_path):
    t = np.round(np.arange(0.0, 1.0001, 0.01), 10)
    f_y = np.where(t >= 0.5, np.nan, 0.1)
    inputs = tmp_path / "in.csv"
    pd.DataFrame({"time": t, "f_y": f_y}).to_csv(inputs, index=False, na_rep="nan")
    proc = _run(fmusim, fmu_dir / "SVC.fmu", tmp_path / "o.csv", 1.0, "--input-file",
                str(inputs))
    text = proc.stdout + proc.stderr
    # fmusim hands over the input of the step's end point (t + h = 0.5 s) before the step
    # from 0.49 s, which the FMU refuses: Discard, and the error with logging off.
    assert "[Error] SVC at t=0.49 s: input f_y=nan is not finite" in text, text
    assert pd.read_csv(tmp_path / "o.csv")["time"].iloc[-1] == pytest.approx(0.49)
    assert proc.returncode == 0


def _structured(df: pd.DataFrame) -> np.ndarray:
    return np.array(list(df.itertuples(index=False, name=None)),
                    dtype=[(c, np.float64) for c in df.columns])


RIDE_S = 10.0
SEAT_PORTS = ("seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate", "roll_acc",
              "yaw_rate")
HEAD_PORTS = {"head_fx": "f_x", "head_fy": "f_y", "head_fz": "f_z", "head_wx": "omega_x",
              "head_wy": "omega_y", "head_wz": "omega_z"}


def _both_hosts(fmusim: Path, fmu: Path, inputs: pd.DataFrame, tmp_path: Path):
    path = tmp_path / f"{fmu.stem}_in.csv"
    inputs.to_csv(path, index=False, float_format="%.17g")
    proc = _run(fmusim, fmu, tmp_path / f"{fmu.stem}_c.csv", RIDE_S, "--input-file", str(path))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    c = pd.read_csv(tmp_path / f"{fmu.stem}_c.csv")
    py = pd.DataFrame(simulate_fmu(str(fmu), stop_time=RIDE_S, step_size=0.01,
                                   output_interval=0.01, input=_structured(inputs)))
    assert len(c) == len(py) and c["time"].iloc[-1] == pytest.approx(RIDE_S)
    return c, py


def test_full_short_ride_matches_fmpy(fmusim, fmu_dir, tmp_path):
    """Vehicle -> Passenger12DOF -> SVC through files, each FMU in fmusim and in FMPy with
    the same inputs: the same numbers (the hosts differ, the model code does not)."""
    t = np.round(np.arange(0.0, RIDE_S + 1e-9, 0.01), 10)
    steer = pd.DataFrame({"time": t, "steer": np.radians(5.0) / 15.0
                          * np.sin(2 * np.pi * 0.3 * t)})
    vc, vpy = _both_hosts(fmusim, fmu_dir / "Vehicle.fmu", steer, tmp_path)
    pc, ppy = _both_hosts(fmusim, fmu_dir / "Passenger12DOF.fmu",
                          vc[["time", *SEAT_PORTS]], tmp_path)
    sc, spy = _both_hosts(fmusim, fmu_dir / "SVC.fmu",
                          pc[["time", *HEAD_PORTS]].rename(columns=HEAD_PORTS), tmp_path)
    for c, py, columns in ((vc, vpy, SEAT_PORTS), (pc, ppy, tuple(HEAD_PORTS)),
                           (sc, spy, ("msi", "conflict"))):
        for name in columns:
            np.testing.assert_allclose(c[name], py[name], rtol=1e-9,
                                       atol=1e-12 * max(1.0, np.abs(py[name]).max()),
                                       err_msg=name)
    assert np.abs(vc["roll"]).max() > 1e-3  # the ride moved the car
    assert sc["msi"].iloc[-1] > 0.0


# Growth of the resident set from cycle 100 to cycle 1000 that counts as a leak: measured
# 10.4 to 16.6 MB over the six FMUs, 12 to 18 kB per cycle (pythonfmu 0.7.0 leaks the slave
# class's MRO list at every instantiation, upstream #229); 32 MB is twice the worst.
RSS_GROWTH_BOUND_KB = 32_000


@pytest.mark.slow
@pytest.mark.parametrize("identifier", FMUS)
def test_1000_cycles_in_one_fmpy_process(fmu_dir, identifier):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "fmu_cycles.py"), str(fmu_dir / f"{identifier}.fmu"),
         "1000", *([REFUSED[identifier]] if identifier in REFUSED else [])],
        capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    figures = json.loads(proc.stdout.strip().splitlines()[-1])
    assert figures["cycles"] == 1000
    refused = 100 if identifier in REFUSED else 0
    assert figures["refused"] == refused and figures["ok"] == 1000 - refused
    assert figures["rss_kb_end"] - figures["rss_kb_100"] < RSS_GROWTH_BOUND_KB, figures
