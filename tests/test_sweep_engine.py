"""The sweep engine on a real Dask LocalCluster: equality with single rides, failures kept
per ride, resume, Sobol' indices of the Ishigami function, a real sensitivity sweep."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from series_compare import RIDE_RTOL

from orchestrator.cosim.master import run_scenario
from orchestrator.errors import UserError
from orchestrator.studies.sweep import run_sweep
from orchestrator.studies.sweep_engine import Engine, check_workers, local_versions
from orchestrator.studies.sweep_results import RUN_COLUMNS, read_rows

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
PI = math.pi


@pytest.fixture(scope="module")
def engine():
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MSCOSIM_TEST_HOOKS", "1")  # inherited by the worker processes
        with Engine(2) as e:
            yield e


def write(tmp_path: Path, body: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(f'scenario = "{SCENARIOS / "case2-2.toml"}"\n{body}')
    return path


GRID = """[overrides]
duration = 10.0
[axes]
"vehicle.speed_kmh" = [40.0, 60.0]
"steering.amplitude_deg" = [2.0, 4.0, 6.0]
"""


def quiet(_: str) -> None:
    pass


@pytest.mark.numerics
def test_a_grid_on_the_cluster_equals_single_rides_to_rounding(tmp_path, engine, fmu_dir):
    """Each ride of a grid on Dask's workers equals the same ride in this process; the two
    processes may round differently (their own thread settings, docs/sweeps.md), so to
    RIDE_RTOL, not bit for bit."""
    path = write(tmp_path, GRID)
    run = run_sweep(path, tmp_path / "out", fmu_dir=fmu_dir, engine=engine, say=quiet)
    table = run.table
    assert len(table) == 6 and (table["status"] == "ok").all()
    assert list(table.columns[:4]) == ["index", "ride", "vehicle.speed_kmh",
                                       "steering.amplitude_deg"]
    from orchestrator.inputs.scenario import load

    base = load(SCENARIOS / "case2-2.toml")
    for _, row in table.iterrows():
        s = base.replace(duration=10.0, vehicle={"initial_speed": row["vehicle.speed_kmh"] / 3.6},
                         steering=dataclasses.replace(
                             base.steering, amplitude_deg=row["steering.amplitude_deg"]))
        single = run_scenario(s, fmu_dir, build=False)
        for key in ("msi_final", "lat_acc_amplitude", "head_roll_amplitude_deg"):
            assert row[key] == pytest.approx(single.summary[key], rel=RIDE_RTOL), key
        series = pd.read_parquet(tmp_path / "out" / "series" / f"{row['ride']}.parquet")
        np.testing.assert_allclose(series["msi"], single.df["msi"], rtol=RIDE_RTOL, atol=0.0)
    assert (tmp_path / "out" / "sweep.csv").is_file()
    for png in ("msi_final_vs_vehicle.speed_kmh.png", "msi_final_heatmap.png",
                "msi_vs_time.png"):
        assert (tmp_path / "out" / png).stat().st_size > 5000
    again = run_sweep(path, tmp_path / "out", fmu_dir=fmu_dir, engine=engine, say=quiet)
    assert again.ran == 0 and again.skipped == 6  # resumed: nothing left to compute


FAILURES = """[overrides]
duration = 10.0
[engine]
timeout_s = 30.0
[axes]
"test.action" = ["none", "abort", "raise", "hang", "fmu-error"]
"""


@pytest.mark.slow  # waits out a hanging ride's timeout (~35 s)
def test_crashing_raising_hanging_and_failing_rides_are_recorded_the_rest_finish(
        tmp_path, engine, fmu_dir):
    path = write(tmp_path, FAILURES)
    table = run_sweep(path, tmp_path / "out", fmu_dir=fmu_dir, engine=engine, say=quiet).table
    status = dict(zip(table["test.action"], table["status"]))
    message = dict(zip(table["test.action"], table["message"]))
    assert status == {"none": "ok", "abort": "killed", "raise": "error", "hang": "timeout",
                      "fmu-error": "incomplete"}
    assert "RuntimeError: test hook: this ride raises" in message["raise"]
    assert "timeout of 30 s" in message["hang"]
    assert "failed halfway" in message["fmu-error"] and "t = 5 s" in message["fmu-error"]
    assert "killed its worker" in message["abort"]
    # The cluster still works: the nanny restarts the killed and the timed-out workers, and
    # the workers there are answer. (Once, on a loaded machine, a restart did not bring the
    # second worker back within 120 s; the closing note of that stop reports it.)
    engine.client.wait_for_workers(1, timeout=120)
    assert len(engine.client.run(local_versions)) >= 1


def test_a_worker_running_other_code_is_refused(engine):
    expected = dict(local_versions(), **{"guid:Vehicle": "{another}"})
    with pytest.raises(UserError, match=r"refusing Dask workers.*guid:Vehicle"):
        check_workers(engine.client, expected)


ISHIGAMI = f"""[overrides]
"test.function" = "ishigami"
[axes]
"test.x1" = {{ distribution = "uniform", low = {-PI!r}, high = {PI!r} }}
"test.x2" = {{ distribution = "uniform", low = {-PI!r}, high = {PI!r} }}
"test.x3" = {{ distribution = "uniform", low = {-PI!r}, high = {PI!r} }}
[design]
kind = "sobol-sensitivity"
samples = 128
seed = 3
metric = "ishigami"
[results]
series = []
"""
#: Ishigami function, a = 7, b = 0.1: analytic first- and total-order indices (Ishigami &
#: Homma 1990; Saltelli et al. 2008, Global Sensitivity Analysis: The Primer, sec. 4.7).
ISHIGAMI_S1 = (0.314, 0.442, 0.000)
ISHIGAMI_ST = (0.558, 0.442, 0.244)


def test_sobol_indices_of_the_ishigami_function_match_the_published_values(tmp_path, engine,
                                                                         fmu_dir):
    run = run_sweep(write(tmp_path, ISHIGAMI), tmp_path / "out", fmu_dir=fmu_dir,
                    engine=engine, say=quiet)
    assert len(run.table) == 128 * 5 and (run.table["status"] == "ok").all()
    idx = run.sensitivity.set_index("axis")
    for axis, s1, st in zip(("test.x1", "test.x2", "test.x3"), ISHIGAMI_S1, ISHIGAMI_ST):
        assert abs(idx.loc[axis, "S1"] - s1) <= idx.loc[axis, "S1_conf"], axis
        assert abs(idx.loc[axis, "ST"] - st) <= idx.loc[axis, "ST_conf"], axis
    # x3 acts only with x1: no first-order effect, a clear total effect.
    assert idx.loc["test.x3", "ST"] > 0.15 > abs(idx.loc["test.x3", "S1"])
    md = (tmp_path / "out" / "sensitivity.md").read_text()
    assert "| test.x2 |" in md and (tmp_path / "out" / "sensitivity.png").is_file()


REAL_SA = """[overrides]
duration = 10.0
[axes]
"vehicle.speed_kmh" = { start = 30.0, stop = 70.0 }
"steering.amplitude_deg" = { start = 2.0, stop = 8.0 }
[design]
kind = "sobol-sensitivity"
samples = 4
seed = 1
metric = "lat_acc_amplitude"
"""


def test_a_real_sensitivity_sweep_reports_indices(tmp_path, engine, fmu_dir):
    run = run_sweep(write(tmp_path, REAL_SA), tmp_path / "out", fmu_dir=fmu_dir,
                    engine=engine, say=quiet)
    assert len(run.table) == 16 and (run.table["status"] == "ok").all()
    idx = run.sensitivity.set_index("axis")
    assert list(idx.index) == ["vehicle.speed_kmh", "steering.amplitude_deg"]
    assert idx[["S1", "ST", "S1_conf", "ST_conf"]].notna().all().all()
    # Lateral acceleration is about steer x speed^2 / (L (1 + K v^2)): both axes matter.
    assert (idx["ST"] > 0.05).all()
    csv = pd.read_csv(tmp_path / "out" / "sensitivity.csv")
    assert list(csv.columns) == ["axis", "S1", "S1_conf", "ST", "ST_conf"]


def test_rows_are_parquet_with_the_dotted_keys(tmp_path, engine, fmu_dir):
    path = write(tmp_path, GRID.replace("[2.0, 4.0, 6.0]", "[3.0]"))
    run_sweep(path, tmp_path / "out", fmu_dir=fmu_dir, engine=engine, say=quiet)
    rows = read_rows(tmp_path / "out")
    assert {"ride", "vehicle.speed_kmh", "steering.amplitude_deg", "status", "message",
            "wall_time_s", "msi_final"} <= set(rows.columns)
    ran = {"wall_time_s", "worker", "finished_at", "time_in_commands_s", "time_in_vehicle_s",
           "time_in_passenger_s", "time_in_svc_s"}  # this ride's components
    assert ran <= set(RUN_COLUMNS) and ran <= set(rows.columns)
    assert (rows["wall_time_s"] > 0).all()
