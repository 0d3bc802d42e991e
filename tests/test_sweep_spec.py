"""Sweep files: designs, resolution into checked rides, and bad files named before any run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from orchestrator.cli import main
from orchestrator.errors import UserError
from orchestrator.studies.sweep_spec import read_sweep, resolve, ride_key

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def sweep_file(tmp_path: Path, axes: str, design: str = 'kind = "grid"', extra: str = "",
               overrides: str = "duration = 10.0") -> Path:
    path = tmp_path / "s.toml"
    path.write_text(f'scenario = "{SCENARIOS / "case2-2.toml"}"\n[overrides]\n{overrides}\n'
                    f"[axes]\n{axes}\n[design]\n{design}\n{extra}")
    return path


def test_the_issue_example_resolves_into_a_checked_grid(tmp_path, fmu_dir):
    path = sweep_file(tmp_path, '"vehicle.speed_kmh" = [40.0, 50.0, 60.0]\n'
                      '"steering.amplitude_deg" = { start = 2.0, stop = 8.0, num = 4 }',
                      'kind = "grid"\nsamples = 64\nseed = 1\nmetric = "msi_final"',
                      overrides="duration = 600.0")
    rides = resolve(read_sweep(path), fmu_dir)
    assert len(rides) == 12
    assert rides[5].values == {"vehicle.speed_kmh": 50.0, "steering.amplitude_deg": 4.0}
    s = rides[5].scenario
    assert s.duration == 600.0 and s.steering.amplitude_deg == 4.0
    assert s.vehicle["initial_speed"] == pytest.approx(50.0 / 3.6)
    assert s.steering.frequency_hz == 0.3  # the base scenario's value is kept


def test_ranges_by_step_and_svc_parameter_axes(tmp_path):
    path = sweep_file(tmp_path, '"svc.parameters.tau_I" = { start = 1.0, stop = 2.0, '
                      'step = 0.25 }\n"vehicle.seat_y" = [0.0, 0.3]')
    rides = resolve(read_sweep(path))
    assert [r.values["svc.parameters.tau_I"] for r in rides[::2]] == [1.0, 1.25, 1.5, 1.75, 2.0]
    assert rides[1].scenario.svc["tau_I"] == 1.0 and rides[1].scenario.vehicle["seat_y"] == 0.3


@pytest.mark.parametrize("kind", ["random", "lhs", "sobol"])
def test_sampled_designs_stay_in_bounds_and_repeat_with_their_seed(tmp_path, kind):
    path = sweep_file(tmp_path, '"vehicle.speed_kmh" = { start = 30.0, stop = 70.0 }\n'
                      '"steering.amplitude_deg" = { distribution = "normal", mean = 4.0, '
                      'sd = 0.5 }', f'kind = "{kind}"\nsamples = 16\nseed = 4')
    a, b = resolve(read_sweep(path)), resolve(read_sweep(path))
    speeds = np.array([r.values["vehicle.speed_kmh"] for r in a])
    assert len(a) == 16 and ((speeds >= 30) & (speeds <= 70)).all()
    assert [r.values for r in a] == [r.values for r in b]
    if kind == "lhs":  # one sample in each of the 16 strata of the speed range
        assert sorted(np.floor((speeds - 30) / 40 * 16).astype(int)) == list(range(16))


def test_saltelli_and_morris_sample_sizes(tmp_path):
    axes = ('"vehicle.speed_kmh" = { start = 30.0, stop = 70.0 }\n'
            '"steering.amplitude_deg" = { start = 2.0, stop = 8.0 }')
    sobol = resolve(read_sweep(sweep_file(tmp_path, axes, 'kind = "sobol-sensitivity"\n'
                                          'samples = 8')))
    assert len(sobol) == 8 * (2 + 2)  # Saltelli without second order: N (D + 2)
    morris = resolve(read_sweep(sweep_file(tmp_path, axes, 'kind = "morris"\nsamples = 5')))
    assert len(morris) == 5 * (2 + 1)  # r trajectories of D + 1 points


def test_the_key_follows_the_physics_not_the_name(tmp_path):
    path = sweep_file(tmp_path, '"vehicle.speed_kmh" = [40.0, 50.0]')
    r0, r1 = resolve(read_sweep(path))
    guids = {"vehicle": "{a}"}
    assert ride_key(r0.scenario, guids, {}) != ride_key(r1.scenario, guids, {})
    renamed = r0.scenario.replace(name="other")
    assert ride_key(renamed, guids, {}) == ride_key(r0.scenario, guids, {})
    assert ride_key(r0.scenario, {"vehicle": "{b}"}, {}) != ride_key(r0.scenario, guids, {})


@pytest.mark.parametrize("axes, design, message", [
    ('"vehicle.sped_kmh" = [40.0]', 'kind = "grid"', "vehicle.sped_kmh"),
    ('"steering.amplitud_deg" = [1.0]', 'kind = "grid"', "did you mean 'amplitude_deg'"),
    ('"vehicle.speed_kmh" = []', 'kind = "grid"', "is empty"),
    ('"vehicle.speed_kmh" = { start = 40.0, stop = 60.0, step = 0.0 }', 'kind = "grid"',
     "step must be a non-zero number"),
    ('"vehicle.speed_kmh" = [40.0]\n"steering.amplitude_deg" = [5.0, 50.0]', 'kind = "grid"',
     "ride 1 (vehicle.speed_kmh = 40.0, steering.amplitude_deg = 50.0) is invalid"),
    ('"passenger.fmu" = ["Passenger12DOF.fmu", "Nobody.fmu"]', 'kind = "grid"',
     "ride 1 (passenger.fmu = 'Nobody.fmu')"),
    ('"vehicle.speed_kmh" = [40.0]', 'kind = "sobol-sensitivity"', "design.samples is required"),
    ('"vehicle.speed_kmh" = { distribution = "uniform", low = 1.0, high = 2.0 }',
     'kind = "grid"', "a grid needs lists or ranges"),
    ('"test.action" = ["raise"]', 'kind = "grid"', "test-only"),
    ('"vehicle.speed_kmh" = [40.0]', 'kind = "grid"\nsmaples = 3', "did you mean 'samples'"),
])
def test_bad_sweep_files_fail_before_anything_runs(tmp_path, capsys, fmu_dir, monkeypatch,
                                                  axes, design, message):
    monkeypatch.delenv("MSCOSIM_TEST_HOOKS", raising=False)
    out = tmp_path / "out"
    rc = main(["sweep", str(sweep_file(tmp_path, axes, design)), "--out", str(out),
               "--fmus", str(fmu_dir)])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and "Traceback" not in err
    assert not out.exists()  # nothing ran, nothing written


def test_a_missing_base_scenario_is_named(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('scenario = "nowhere.toml"\n[axes]\n"duration" = [1.0]\n')
    with pytest.raises(UserError, match="nowhere.toml"):
        read_sweep(path)
