"""Sweeps on a separately started Dask cluster, and sweeps killed midway then resumed."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from orchestrator.cli import main
from orchestrator.studies.sweep import run_sweep
from orchestrator.studies.sweep_engine import Engine
from orchestrator.studies.sweep_results import RUN_COLUMNS, read_rows

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
BIN = Path(sys.executable).parent
SWEEP = f"""scenario = "{SCENARIOS / 'case2-2.toml'}"
[overrides]
duration = 10.0
[axes]
"vehicle.speed_kmh" = [40.0, 50.0]
"steering.amplitude_deg" = [2.0, 3.0, 4.0, 5.0]
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise TimeoutError(f"nothing listens on 127.0.0.1:{port}")


def test_a_sweep_runs_on_a_separately_started_scheduler_and_workers(tmp_path, fmu_dir):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([BIN / "dask", "scheduler", "--host", "127.0.0.1", "--port",
                               str(port), "--no-dashboard"], stderr=subprocess.DEVNULL)]
    try:
        wait_for_port(port)
        procs += [subprocess.Popen([BIN / "dask", "worker", address, "--nthreads", "1",
                                    "--host", "127.0.0.1", "--no-dashboard", "--name", f"w{i}"],
                                   stderr=subprocess.DEVNULL) for i in range(2)]
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=90)
            workers = set(c.scheduler_info()["workers"])
        path = tmp_path / "s.toml"
        path.write_text(SWEEP.replace("[2.0, 3.0, 4.0, 5.0]", "[2.0, 4.0]"))
        rc = main(["sweep", str(path), "--out", str(tmp_path / "out"), "--scheduler", address,
                   "--fmus", str(fmu_dir)])
        assert rc == 0
        rows = read_rows(tmp_path / "out")
        assert len(rows) == 4 and (rows["status"] == "ok").all()
        assert set(rows["worker"]) <= workers  # the rides ran on the cluster's workers
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def _default_sigint() -> None:
    # A shell's background job ignores SIGINT and children inherit that; Ctrl-C does not.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture(scope="module")
def engine():
    with Engine(2) as e:
        yield e


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, engine, fmu_dir):
    path = tmp_path_factory.mktemp("ref") / "s.toml"
    path.write_text(SWEEP)
    return run_sweep(path, path.parent / "out", fmu_dir=fmu_dir, engine=engine,
                     say=lambda _: None).table


@pytest.mark.parametrize("how", ["SIGINT", "SIGKILL"])
def test_a_killed_sweep_resumes_with_only_the_missing_rides(tmp_path, fmu_dir, engine,
                                                           uninterrupted, how):
    path, out = tmp_path / "s.toml", tmp_path / "out"
    path.write_text(SWEEP)
    proc = subprocess.Popen([BIN / "mscosim", "sweep", str(path), "--out", str(out),
                             "--workers", "1", "--fmus", str(fmu_dir)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, preexec_fn=_default_sigint)
    end = time.monotonic() + 180
    while not list((out / "rows").glob("part-*.parquet")) and time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.1)
    if how == "SIGINT":
        os.kill(proc.pid, signal.SIGINT)  # Ctrl-C of the client
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 130, err
        assert (out / "sweep.csv").is_file()  # written on the way out
    else:
        os.killpg(proc.pid, signal.SIGKILL)  # the client and its local workers
        proc.communicate(timeout=60)
    kept = read_rows(out)
    assert 1 <= (kept["status"] == "ok").sum() < 8, "not killed midway"
    run = run_sweep(path, out, fmu_dir=fmu_dir, engine=engine, say=lambda _: None)
    assert run.skipped == (kept["status"] == "ok").sum() and run.ran == 8 - run.skipped
    same = [c for c in uninterrupted.columns if c not in RUN_COLUMNS]
    assert run.table[same].equals(uninterrupted[same])
