"""SSP export and the container FMU with open inputs (the host drives ``steer``), run by FMPy
and compared with the orchestrator (the self-contained variant: test_exports_self_contained.py).

FMPy's SSP master and the container FMU both step Jacobi-style. Against the orchestrator's
Gauss-Seidel master their results converge at first order in the step; against its Jacobi
master, with the steering shifted to the same timing, they agree except for a start transient
(FMPy's SSP master starts every connector at 0; FMPy's ``simulate_fmu`` applies the shifted
input already at initialisation), which has decayed to round-off within a few seconds.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from series_compare import rms, rms_diff

from orchestrator.cosim.master import JACOBI, run_scenario
from orchestrator.exports import container, ssp
from orchestrator.inputs.scenario import load

ROOT = Path(__file__).resolve().parent.parent
DURATION = 10.0
STEPS = (0.04, 0.02, 0.01)


def _scenario(step: float = 0.01):
    return load(ROOT / "scenarios" / "case2-2.toml").replace(
        duration=DURATION, step=step, output_interval=step)




@pytest.fixture(scope="module")
def orchestrated(fmu_dir):
    """Orchestrator results per step: Gauss-Seidel and Jacobi."""
    return {h: {m: run_scenario(_scenario(h), fmu_dir, method=m, build=False).df
                for m in ("gauss-seidel", JACOBI)} for h in STEPS}


@pytest.fixture(scope="module")
def ssp_file(fmu_dir, tmp_path_factory):
    return ssp.export_ssp(_scenario(), tmp_path_factory.mktemp("ssp") / "system.ssp",
                          fmu_dir, build=False, open_inputs=True)


def test_ssp_archive_reads_back(ssp_file):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp_file), validate=True)
    comps = {c.name: c for c in ssd.system.elements}
    assert set(comps) == {"vehicle", "passenger", "svc"}
    with zipfile.ZipFile(ssp_file) as zf:
        names = set(zf.namelist())
        root = zf.read("SystemStructure.ssd").decode()
    assert {c.source for c in comps.values()} <= names
    assert {ssp.parameters_ssv(c) for c in comps} | {ssp.STEER_CSV} <= names
    assert 'stopTime="10.0"' in root
    # connections: steer in, the one-way wiring, the system outputs
    conns = {(c.startElement, c.startConnector, c.endElement, c.endConnector)
             for c in ssd.system.connections}
    assert (None, "steer", "vehicle", "steer") in conns
    assert ("vehicle", "tilted_roll_acc", "passenger", "roll_acc") in conns  # the seat port
    assert ("passenger", "head_fz", "svc", "f_z") in conns
    assert not any(c.endElement is None for c in ssd.system.connections)  # libcosim
    assert not any(c.endConnector.startswith("ext_") for c in ssd.system.connections)
    # the parameter set, with units, carries the scenario's values
    params = {p.name: p for p in ssp.read_parameter_set(ssp_file).parameters}
    assert float(params["vehicle.initial_speed"].value) == pytest.approx(50 / 3.6)
    assert params["vehicle.initial_speed"].unit == "m/s"
    assert params["svc.tau_I"].unit == "s"
    assert float(params["svc.P"].value) == pytest.approx(_scenario().svc_parameters()["P"])
    assert "passenger.k_neck_roll" in params


def test_ssp_converges_to_orchestrator(ssp_file, orchestrated):
    gs_err, ja_err = [], []
    for h in STEPS:
        raw = ssp.simulate(ssp_file, _scenario(h), h)
        lead = ssp.simulate(ssp_file, _scenario(h), h, lead=2 * h)
        ref = orchestrated[h]
        gs_err.append([rms_diff(raw, ref["gauss-seidel"], c) for c in ("lat_acc", "head_roll")])
        ja_err.append([rms_diff(lead, ref[JACOBI], c) for c in ("lat_acc", "head_roll")])
        # past the start transient FMPy's SSP master and the orchestrator's Jacobi master
        # are the same computation
        for c in ("lat_acc", "head_roll"):
            assert rms_diff(lead, ref[JACOBI], c, t_min=5.0) < 1e-5 * rms(ref[JACOBI][c])
    gs_err, ja_err = np.array(gs_err), np.array(ja_err)
    # first order: the error halves with the step
    assert np.all(np.diff(gs_err, axis=0) < 0)
    assert np.all(gs_err[1:] / gs_err[:-1] < 0.6)
    assert gs_err[-1, 0] < 0.05 * rms(orchestrated[0.01]["gauss-seidel"]["lat_acc"])
    # head roll (about 0.36 rad RMS): FMPy's master holds inputs, 6 % at h = 0.01 s
    assert gs_err[-1, 1] < 0.065 * rms(orchestrated[0.01]["gauss-seidel"]["head_roll"])
    assert np.all(np.diff(ja_err, axis=0) < 0)
    assert np.all(ja_err < 0.15 * gs_err)


@pytest.fixture(scope="module")
def container_fmus(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("container")
    return {h: container.build_container(_scenario(h), out / f"MS_{h:g}.fmu", fmu_dir,
                                         build=False, open_inputs=True) for h in (0.02, 0.01)}


def test_container_valid_with_scenario_start_values(container_fmus):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    path = container_fmus[0.01]
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    v = {x.name: x for x in md.modelVariables}
    assert [x.name for x in md.modelVariables if x.causality == "input"] == ["steer"]
    assert {"msi", "lat_acc", "head_roll", "conflict"} <= {
        x.name for x in md.modelVariables if x.causality == "output"}
    assert float(v["vehicle.initial_speed"].start) == pytest.approx(50 / 3.6)
    assert v["svc.tau_I"].unit == "s"
    with zipfile.ZipFile(path) as zf:
        config = json.loads(zf.read("resources/container.json"))
        assert "Container.zip" not in zf.namelist()
    assert config["fixedStepSize"] == pytest.approx(0.01)
    assert config["parallelDoStep"] is False
    assert {c["variableType"] for c in config["connections"]} == {"Float64"}


def test_container_matches_orchestrator_jacobi(container_fmus, orchestrated):
    for h, path in container_fmus.items():
        ref = orchestrated[h]
        lead = container.simulate(path, _scenario(h), lead=h)
        raw = container.simulate(path, _scenario(h))
        for c in ("lat_acc", "head_roll"):
            # the container's master is Jacobi: the same numbers once the start transient
            # (steer(h) applied at initialisation) has decayed
            assert rms_diff(lead, ref[JACOBI], c, t_min=5.0) < 1e-5 * rms(ref[JACOBI][c])
        assert rms_diff(lead, ref[JACOBI], "head_roll") < 1e-4
        # the MSI integrates the transient's trace: it stays, small
        assert rms_diff(lead, ref[JACOBI], "msi") < 1e-3 * rms(ref[JACOBI]["msi"])
        # as delivered (steer(t) set before doStep(t, h)): two steps behind Gauss-Seidel at
        # the head (one at the steering, one vehicle -> passenger), about 1.3 h rad RMS here
        assert rms_diff(raw, ref["gauss-seidel"], "head_roll") < 2 * h
    assert rms_diff(container.simulate(container_fmus[0.01], _scenario(0.01)),
                    orchestrated[0.01]["gauss-seidel"], "lat_acc") < rms_diff(
        container.simulate(container_fmus[0.02], _scenario(0.02)),
        orchestrated[0.02]["gauss-seidel"], "lat_acc")


def test_container_start_values_reach_the_vehicle(container_fmus):
    path = container_fmus[0.02]
    s = _scenario(0.02).replace(duration=4.0)
    slow = container.simulate(path, s, start_values={"vehicle.initial_speed": 8.0})
    fast = container.simulate(path, s)
    assert not np.allclose(slow["yaw_rate"], fast["yaw_rate"])


def test_cli_sub_commands(fmu_dir, tmp_path, capsys):
    from orchestrator.cli import main

    scenario = str(ROOT / "scenarios" / "case2-2.toml")
    out = tmp_path / "system.ssp"
    assert main(["export-ssp", scenario, "-o", str(out), "--duration", "2",
                 "--fmus", str(fmu_dir)]) == 0
    ssp.validate_ssp(out)
    fmu = tmp_path / "MotionSickness.fmu"
    assert main(["container", "-o", str(fmu), scenario, "--fmus", str(fmu_dir)]) == 0
    assert "no problems found" in capsys.readouterr().out
    s = load(scenario).replace(coupling="two-way", duration=2.0)
    with pytest.raises(Exception, match="one-way"):
        ssp.export_ssp(s, tmp_path / "two_way.ssp", fmu_dir, build=False)
