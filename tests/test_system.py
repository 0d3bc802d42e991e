"""One system, one master (orchestrator/cosim/system.py, docs/architecture.md): a scenario
compiled to a System, the master that steps it, the SSP archive that writes it, read back.

The round trip is bit for bit: the archive holds the same FMUs (the tables as resources, the
same text as the String parameters), every parameter written with repr (exact), the same
method, order and initialisation, in one process on one code path."""

from __future__ import annotations

import dataclasses
import zipfile
from pathlib import Path

import numpy as np
import pytest

from orchestrator.cosim.master import JACOBI, run_scenario, run_system
from orchestrator.cosim.scenario_system import system_of
from orchestrator.cosim.system import Component, Connection, System
from orchestrator.errors import UserError
from orchestrator.exports import ssp
from orchestrator.inputs.scenario import load

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted((ROOT / "scenarios").glob("*.toml")) + sorted(
    (ROOT / "scenarios" / "controllers").glob("*.toml"))


def _short(name: str, duration: float):
    return load(ROOT / "scenarios" / f"{name}.toml").replace(duration=duration)


@pytest.mark.parametrize("name", ["case2-2", "brake-into-curve", "merge-network",
                                  "controllers/country-sporty-tilt-0.5", "recorded-motion"])
def test_an_exported_archive_runs_to_the_scenarios_numbers_bit_for_bit(name, fmu_dir,
                                                                       tmp_path):
    s = _short(name, 4.0)
    ref = run_scenario(s, fmu_dir, build=False, method=JACOBI)
    path = ssp.export_ssp(s, tmp_path / "x.ssp", fmu_dir, build=False)
    got = run_system(ssp.read_system(path, tmp_path / "x"))
    assert got.complete, got.message
    assert list(got.df.columns) == list(ref.df.columns)
    assert np.array_equal(got.df.to_numpy(), ref.df.to_numpy())
    assert got.summary["msi_final"] == ref.summary["msi_final"] > 0


@pytest.mark.slow  # 38 archives written and read (~20 s)
def test_every_shipped_scenario_compiles_to_a_system_that_exports(fmu_dir, tmp_path):
    """Controllers and recordings included; writing is checked by FMPy's schema reader."""
    for path in SHIPPED:
        s = load(path).replace(duration=1.0)
        out = ssp.export_ssp(s, tmp_path / f"{path.stem}.ssp", fmu_dir, build=False)
        system = ssp.read_system(out, tmp_path / path.stem)
        assert system.method == JACOBI and system.outputs, path.name
        assert {c.name for c in system.components} >= {"vehicle", "passenger", "svc"}


def test_the_scenario_system_steps_every_computation_as_a_component(fmu_dir):
    s = load(ROOT / "scenarios" / "controllers" / "country-sporty-tilt-0.5.toml")
    system = system_of(s, fmu_dir)
    assert system.names() == ["driver", "controller", "limits", "vehicle", "passenger", "svc"]
    # The driver and the controller start from the vehicle's first outputs.
    assert system.init_order() == ["vehicle", "driver", "controller", "limits", "passenger",
                                   "svc"]
    into_vehicle = {(c.src, c.dst_var) for c in system.into("vehicle")}
    assert ("limits", "seat_tilt_cmd") in into_vehicle and ("driver", "steer") in into_vehicle
    cmd = system_of(_short("brake-into-curve", 2.0), fmu_dir).component("commands")
    assert cmd.parameters["lead"] == 0.0 and "table" in cmd.strings
    jac = system_of(_short("brake-into-curve", 2.0), fmu_dir, method=JACOBI)
    assert jac.component("commands").parameters["lead"] == pytest.approx(0.05)


def _with_ssd(entries: dict[str, bytes], ssd: str, out: Path) -> Path:
    """An archive of ``entries`` with its SystemStructure.ssd replaced by ``ssd``."""
    with zipfile.ZipFile(out, "w") as zf:
        for name, data in entries.items():
            zf.writestr(name, ssd.encode() if name == "SystemStructure.ssd" else data)
    return out


def test_another_tools_archive_runs_jacobi_and_records_every_output(fmu_dir, tmp_path):
    """Without mscosim's annotation: elements in order, Jacobi, ``component.output``
    columns; the step from libcosim's annotation, else --step (refused without)."""
    s = _short("case2-2", 3.0)
    path = ssp.export_ssp(s, tmp_path / "x.ssp", fmu_dir, build=False)
    with zipfile.ZipFile(path) as zf:
        entries = {n: zf.read(n) for n in zf.namelist()}
    text = entries["SystemStructure.ssd"].decode()
    start = text.index('<ssc:Annotation type="org.mscosim.run">')
    end = text.index("</ssc:Annotation>", start) + len("</ssc:Annotation>")
    foreign = _with_ssd(entries, text[:start] + text[end:], tmp_path / "foreign.ssp")
    system = ssp.read_system(foreign, tmp_path / "f")
    assert system.method == JACOBI and system.step == s.step
    assert system.init_order() == system.names() == ["commands", "vehicle", "passenger", "svc"]
    ours = run_scenario(s, fmu_dir, build=False, method=JACOBI)
    got = run_system(system)
    assert "svc.msi" in got.df and "vehicle.lat_acc" in got.df
    # Initialised in element order, the vehicle starts with the first command instead of
    # ramping to it over the first step: the first step's transient, in the MSI's trace.
    assert got.summary["msi_final"] == pytest.approx(ours.summary["msi_final"], rel=0.02)
    assert got.df["vehicle.lat_acc"].iloc[-1] == pytest.approx(ours.df["lat_acc"].iloc[-1],
                                                              rel=1e-3)
    no_step = text[:start] + text[end:]
    i = no_step.index("<ssc:Annotation type=\"com.opensimulationplatform\">")
    j = no_step.index("</ssc:Annotation>", i) + len("</ssc:Annotation>")
    bare = _with_ssd(entries, no_step[:i] + no_step[j:], tmp_path / "bare.ssp")
    with pytest.raises(UserError, match="--step"):
        ssp.read_system(bare, tmp_path / "b")
    assert ssp.read_system(bare, tmp_path / "b2", step=0.05).step == 0.05


def test_mscosim_runs_an_archive_from_the_command_line(fmu_dir, tmp_path, capsys):
    import json

    from orchestrator.cli import main

    s = _short("case2-2", 3.0)
    path = ssp.export_ssp(s, tmp_path / "x.ssp", fmu_dir, build=False)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    ours = run_scenario(s, fmu_dir, build=False, method=JACOBI)
    assert summary["msi_final"] == ours.summary["msi_final"]
    assert main(["run", str(path), "--passenger", "PassengerRigid.fmu", "--out",
                 str(tmp_path / "o2")]) == 2
    assert "apply to a scenario" in capsys.readouterr().err
    bad = tmp_path / "bad.ssp"
    bad.write_text("not a zip")
    assert main(["run", str(bad), "--out", str(tmp_path / "o3")]) == 2
    assert "not an SSP archive" in capsys.readouterr().err


def test_a_system_that_cannot_run_is_refused_naming_the_problem(fmu_dir):
    vehicle = Component("vehicle", fmu_dir / "Vehicle.fmu")
    base = System("s", (vehicle,), (), 0.05, 1.0)
    for change, match in (
        ({"components": (vehicle, vehicle)}, "share a name"),
        ({"method": "euler"}, "unknown master method"),
        ({"step": 0.0}, "must be > 0"),
        ({"output_interval": 0.07}, "not a multiple"),
        ({"connections": (Connection("nobody", "y", "vehicle", "steer"),)}, "does not have"),
        ({"initialization": ("vehicle", "vehicle")}, "each component once"),
    ):
        with pytest.raises(UserError, match=match):
            dataclasses.replace(base, **change).validate()
    open_input = dataclasses.replace(base, connections=(Connection(None, "steer", "vehicle",
                                                                   "steer"),))
    with pytest.raises(UserError, match="open inputs"):
        run_system(open_input)
    wrong = dataclasses.replace(base, components=(vehicle, Component(
        "svc", fmu_dir / "SVC.fmu")), connections=(Connection("vehicle", "no_such", "svc",
                                                              "f_x"),))
    with pytest.raises(UserError, match="no output 'no_such'"):
        run_system(wrong)
