"""The port checker: broken passenger FMUs are reported, refused by the CLI and the master."""

from __future__ import annotations

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from orchestrator.cli import main as cli_main
from orchestrator.cosim.connections import ROLE_PORTS
from orchestrator.cosim.master import run_scenario
from orchestrator.cosim.port_check import check_fmu, check_role
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import load

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "passenger_example.py"


def rewritten(src: Path, dst: Path, variable: str, **attrs: str) -> Path:
    """A copy of ``src`` whose ``variable`` gets new attributes (``unit`` on its Real)."""
    with zipfile.ZipFile(src) as zf:
        entries = {n: zf.read(n) for n in zf.namelist()}
    root = ET.fromstring(entries["modelDescription.xml"])
    sv = next(v for v in root.iter("ScalarVariable") if v.get("name") == variable)
    for key, value in attrs.items():
        if key == "unit":
            sv.find("Real").set("unit", value)
        else:
            sv.set(key, value)
    entries["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    with zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zf:
        for n, data in entries.items():
            zf.writestr(n, data)
    return dst


@pytest.fixture(scope="module")
def good(fmu_dir) -> Path:
    return fmu_dir / "PassengerRigid.fmu"


@pytest.fixture(scope="module")
def broken(good, tmp_path_factory) -> dict[str, tuple[Path, str]]:
    """Broken passengers: (path, text the report must contain)."""
    tmp = tmp_path_factory.mktemp("broken")
    return {
        "renamed": (rewritten(good, tmp / "Renamed.fmu", "head_fy", name="head_f_y"),
                    "missing output 'head_fy' [m/s2]"),
        "unit": (rewritten(good, tmp / "WrongUnit.fmu", "seat_ay", unit="m/s"),
                 "'seat_ay' has unit 'm/s', the role needs 'm/s2'"),
        "causality": (rewritten(good, tmp / "InputAsOutput.fmu", "roll", causality="output"),
                      "'roll' is declared output, the role needs input"),
        "no_pitch_out": (rewritten(good, tmp / "NoHeadPitch.fmu", "head_pitch",
                                   name="head_theta"), "missing output 'head_pitch' [rad]"),
        "pitch_unit": (rewritten(good, tmp / "PitchInDegrees.fmu", "pitch", unit="deg"),
                       "'pitch' has unit 'deg', the role needs 'rad'"),
        "no_seat_ax": (rewritten(good, tmp / "NoSeatAx.fmu", "seat_ax", name="seat_a_x"),
                       "missing input 'seat_ax' [m/s2]"),
    }


KINDS = ["renamed", "unit", "causality", "no_pitch_out", "pitch_unit", "no_seat_ax"]


def test_the_shipped_passengers_pass(fmu_dir):
    for name in ("Passenger12DOF", "PassengerRigid", "PassengerHeadRoll", "PassengerDriver"):
        report = check_fmu(fmu_dir / f"{name}.fmu", "passenger")
        assert report.ok, report.text()
        check_role(fmu_dir / f"{name}.fmu", "passenger")


@pytest.mark.parametrize("kind", KINDS)
def test_check_fmu_names_the_broken_port(broken, kind):
    path, expected = broken[kind]
    report = check_fmu(path, "passenger")
    assert not report.ok
    assert any(expected in p for p in report.problems), report.text()
    assert len(report.problems) == 1, report.text()
    assert expected in report.text()


@pytest.mark.parametrize("kind", KINDS)
def test_cli_check_fmu_exits_non_zero(broken, kind, capsys):
    path, expected = broken[kind]
    assert cli_main(["check-fmu", str(path), "--role", "passenger"]) != 0
    assert expected in capsys.readouterr().out


def test_cli_check_fmu_exit_status_in_a_shell(broken, good):
    cmd = [sys.executable, "-m", "orchestrator.cli", "check-fmu"]
    bad = subprocess.run([*cmd, str(broken["unit"][0]), "--role", "passenger"],
                         capture_output=True, text=True, cwd=ROOT)
    assert bad.returncode != 0 and "seat_ay" in bad.stdout, (bad.stdout, bad.stderr)
    ok = subprocess.run([*cmd, str(good), "--role", "passenger"], capture_output=True,
                        text=True, cwd=ROOT)
    assert ok.returncode == 0 and "OK" in ok.stdout, (ok.stdout, ok.stderr)


@pytest.mark.parametrize("kind", ["renamed", "unit", "causality"])
def test_run_scenario_refuses_a_broken_passenger_with_the_report(broken, kind, fmu_dir):
    path, expected = broken[kind]
    scenario = load(ROOT / "scenarios" / "case2-2.toml").replace(
        duration=1.0, passenger_fmu=str(path))
    with pytest.raises(UserError, match="cannot be the passenger FMU") as info:
        run_scenario(scenario, fmu_dir, build=False)
    assert expected in str(info.value)
    assert check_fmu(path, "passenger").text() in str(info.value)


def test_the_vehicle_offers_the_fore_aft_and_pitch_outputs(fmu_dir, tmp_path):
    path = fmu_dir / "Vehicle.fmu"
    report = check_fmu(path, "vehicle")
    assert report.ok, report.text()
    from orchestrator.cosim.connections import ROLE_PORTS, VEHICLE_TO_PASSENGER

    offered = {n for n, c, _ in ROLE_PORTS["vehicle"] if c == "output"}
    assert {"seat_ax", "pitch", "pitch_rate", "pitch_acc", "speed", "long_acc"} <= offered
    assert {s for s, _ in VEHICLE_TO_PASSENGER} <= offered  # every seat-port source is checked
    old = rewritten(path, tmp_path / "ConstantSpeedVehicle.fmu", "seat_ax", name="seat_a_x")
    report = check_fmu(old, "vehicle")
    assert report.problems == ["missing output 'seat_ax' [m/s2]"], report.text()


def test_an_fmu_of_another_role_is_reported_with_every_missing_port(fmu_dir):
    report = check_fmu(fmu_dir / "SVC.fmu", "passenger")
    missing = {p.split("'")[1] for p in report.problems if p.startswith("missing")}
    # Read independently of the checker: the passenger's ports the SVC's description lacks.
    declared = {v.name for v in read_model_description(str(fmu_dir / "SVC.fmu")).modelVariables}
    expected = {name for name, _, _ in ROLE_PORTS["passenger"]} - declared
    assert {"seat_ay", "roll", "head_fy", "head_wx", "seat_force_z"} <= expected
    assert missing == expected, report.text()


def test_a_plain_pythonfmu_build_lacks_units_and_is_refused(tmp_path, fmu_dir):
    """pythonfmu writes no units: the checker names every port (docs/fmus.md)."""
    out = subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(EXAMPLE), "-d", str(tmp_path),
         str(ROOT / "mscosim_slave")], capture_output=True, text=True, cwd=tmp_path)
    path = tmp_path / "PassengerExample.fmu"
    assert path.is_file(), (out.stdout, out.stderr)
    report = check_fmu(path, "passenger")
    # One problem per port of the role: each lacks its unit (a String parameter has none).
    expected = {f"{name!r} has unit 'none', the role needs {unit!r}"
                for name, _, unit in ROLE_PORTS["passenger"]}
    assert set(report.problems) == expected, report.text()
    assert "'head_fy' has unit 'none', the role needs 'm/s2'" in report.problems
    assert "'pitch_acc' has unit 'none', the role needs 'rad/s2'" in report.problems
    scenario = load(ROOT / "scenarios" / "case2-2.toml").replace(
        duration=1.0, passenger_fmu=str(path))
    with pytest.raises(UserError, match="head_fy"):
        run_scenario(scenario, fmu_dir, build=False)


def test_a_missing_file_and_an_unknown_role_are_user_errors(tmp_path, good):
    with pytest.raises(UserError, match="does not exist"):
        check_fmu(tmp_path / "Nope.fmu", "passenger")
    with pytest.raises(UserError, match="unknown role"):
        check_fmu(good, "navigator")
    junk = shutil.copy(good, tmp_path / "Junk.fmu")
    Path(junk).write_bytes(b"not a zip")
    with pytest.raises(UserError, match="not a readable FMU"):
        check_fmu(junk, "passenger")
