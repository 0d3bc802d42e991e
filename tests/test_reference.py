"""Co-simulation against the monolithic reference; two-way coupling (the normal bond)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from orchestrator.analysis.reference import run_reference
from orchestrator.cli import main
from orchestrator.cosim.master import run_scenario
from orchestrator.inputs.scenario import load
from orchestrator.studies.convergence import bond, convergence, rms_error

CASE22 = "scenarios/case2-2.toml"


@pytest.fixture(scope="module")
def study(fmu_dir):
    return convergence(load(CASE22).replace(duration=60.0), fmu_dir, (0.1, 0.05, 0.02, 0.01))


@pytest.mark.slow  # the step-convergence study's rides against the reference (~20 s, shared)
def test_small_step_agrees_with_the_reference(study):
    row = study.set_index("step_s").loc[0.01]
    assert row["msi_final_err"] < 5e-3
    assert row["head_roll_rms_err"] < 1e-2
    assert row["lat_acc_rms_err"] < 1e-2


@pytest.mark.slow  # the step-convergence study's rides against the reference (~20 s, shared)
def test_error_falls_at_second_order_with_the_step(study):
    for column in ("lat_acc_rms_err", "head_roll_rms_err", "msi_final_err"):
        errors = study[column].to_numpy()
        assert np.all(np.diff(errors) < 0), column
        assert 1.8 < study.attrs["orders"][column] < 2.3, (column, study.attrs["orders"])


@pytest.mark.slow  # the step-convergence study's rides against the reference (~20 s, shared)
def test_default_step_error_is_below_a_quarter_percent(study):
    row = study.set_index("step_s").loc[load(CASE22).step]
    assert max(row["lat_acc_rms_err"], row["head_roll_rms_err"], row["msi_final_err"]) < 2.5e-3


def test_two_way_with_a_massless_passenger_is_one_way(fmu_dir):
    s = load(CASE22).replace(duration=20.0, passenger={"body_mass": 1e-4})
    one = run_scenario(s, fmu_dir).df
    two = run_scenario(s.replace(coupling="two-way"), fmu_dir).df
    for column in ("lat_vel", "roll_rate", "head_roll", "msi"):
        assert rms_error(two[column], one[column]) < 1e-5, column


def test_two_way_cosimulation_converges_to_the_exact_loop(fmu_dir):
    s = load(CASE22).replace(duration=20.0, coupling="two-way")
    ref = run_reference(s)
    errors = [rms_error(run_scenario(s.replace(step=h), fmu_dir).df["roll_rate"],
                        ref.df["roll_rate"]) for h in (0.05, 0.025)]
    # The loop is closed one step late: first order.
    assert errors[1] < errors[0] < 0.02
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.2)


@pytest.mark.slow  # one- and two-way rides against the reference (~20 s)
def test_bond_figures_match_the_reference(tmp_path, fmu_dir):
    s = load(CASE22).replace(duration=30.0, step=0.01, output_interval=0.1)
    figures = bond(s, fmu_dir, tmp_path)
    saved = json.loads((tmp_path / "bond.json").read_text())
    assert saved["roll_rate_rms_diff_pct"] == figures["roll_rate_rms_diff_pct"]
    one, two = run_reference(s), run_reference(s.replace(coupling="two-way"))
    for key, column in (("lat_vel_rms_diff_pct", "lat_vel"), ("roll_rate_rms_diff_pct",
                                                                "roll_rate")):
        exact = 100 * rms_error(two.df[column], one.df[column])
        assert figures[key] == pytest.approx(exact, rel=0.05), key
    assert (tmp_path / "bond.png").stat().st_size > 10_000


def test_run_reference_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "ref"
    assert main(["run", CASE22, "--reference", "--duration", "10", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solver"] == "DOP853" and summary["lat_acc_amplitude"] > 4.0


@pytest.mark.slow  # the convergence study from the shell (~16 s)
def test_convergence_and_bond_commands_write_their_files(tmp_path, capsys, fmu_dir):
    conv = tmp_path / "conv"
    assert main(["convergence", CASE22, "--duration", "10", "--steps", "0.1", "0.05",
                 "--out", str(conv), "--fmus", str(fmu_dir)]) == 0
    data = json.loads((conv / "convergence.json").read_text())
    assert [r["step_s"] for r in data["rows"]] == [0.1, 0.05]
    assert data["rows"][1]["head_roll_rms_err"] < data["rows"][0]["head_roll_rms_err"]
    assert (conv / "convergence.png").stat().st_size > 10_000
    bond_dir = tmp_path / "bond"
    assert main(["reproduce", "bond", "--duration", "10", "--out", str(bond_dir),
                 "--fmus", str(fmu_dir)]) == 0
    saved = json.loads((bond_dir / "bond.json").read_text())
    assert {"lat_vel_rms_diff_pct", "roll_rate_rms_diff_pct", "wall_time_ratio"} <= set(saved)
    assert "roll rate RMS difference" in capsys.readouterr().out
