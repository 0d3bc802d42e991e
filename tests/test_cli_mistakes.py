"""CLI mistakes are refused before simulating (exit 2, message naming the flag and the fix),
and a result that cannot be written where asked is saved to a fallback folder."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from processes import wait_for_output

from orchestrator.cli import main

CASE22 = "scenarios/case2-2.toml"
ROOT = Path(__file__).resolve().parent.parent


def _mscosim(*args: str, env: dict[str, str] | None = None, timeout: float = 60.0):
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "orchestrator.cli", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})
    return proc, time.perf_counter() - t0


@pytest.mark.parametrize("flag, value", [
    ("--duration", "nan"), ("--duration", "inf"), ("--duration", "-5"), ("--duration", "0"),
    ("--step", "nan"), ("--step", "-inf"), ("--step", "abc"),
])
def test_non_finite_or_negative_numbers_exit_2_naming_the_flag(tmp_path, capsys, flag, value):
    with pytest.raises(SystemExit) as exc:
        main(["run", CASE22, f"{flag}={value}", "--out", str(tmp_path / "o")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {flag}: {value!r} is not a finite number of seconds > 0" in err
    assert not (tmp_path / "o").exists()


# Seconds a refused command may take as a fresh process: about 1.5 s on an idle 2-core
# machine, most of it importing pandas; the bound leaves room for a loaded CI runner.
WITHIN_S = 30.0


def test_a_mistake_exits_2_within_seconds_as_a_process(tmp_path):
    proc, seconds = _mscosim("run", CASE22, "--duration", "nan", "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "argument --duration" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert seconds < WITHIN_S


def test_out_is_a_file(tmp_path, fmu_dir):
    target = tmp_path / "taken"
    target.write_text("x")
    proc, seconds = _mscosim("run", CASE22, "--out", str(target), "--fmus", str(fmu_dir))
    assert proc.returncode == 2
    assert f"argument --out: {target} is a file; give a folder path" in proc.stderr
    assert seconds < WITHIN_S and target.read_text() == "x"


def test_out_under_a_file(tmp_path, fmu_dir):
    (tmp_path / "f").write_text("x")
    out = tmp_path / "f" / "sub" / "run"
    proc, seconds = _mscosim("run", CASE22, "--out", str(out), "--fmus", str(fmu_dir))
    assert proc.returncode == 2
    assert f"lies under the file {tmp_path / 'f'}" in proc.stderr
    assert seconds < WITHIN_S


def test_out_not_writable(tmp_path, fmu_dir):
    # Root ignores permission bits, so an unwritable folder is one on a read-only file
    # system: /proc is one on every Linux.
    proc, seconds = _mscosim("run", CASE22, "--out", "/proc/mscosim-out", "--fmus", str(fmu_dir))
    assert proc.returncode == 2
    assert "--out /proc/mscosim-out is not writable" in proc.stderr
    assert "choose a folder you can write to" in proc.stderr
    assert seconds < WITHIN_S


def test_result_file_name_taken_by_a_folder(tmp_path, fmu_dir):
    (tmp_path / "o" / "summary.json").mkdir(parents=True)
    proc, _ = _mscosim("run", CASE22, "--out", str(tmp_path / "o"), "--fmus", str(fmu_dir))
    assert proc.returncode == 2
    assert "summary.json is a folder" in proc.stderr


def test_msi_out_is_a_file(tmp_path, fmu_dir):
    (tmp_path / "f").write_text("x")
    (tmp_path / "head.csv").write_text("time,f_x\n0,0\n")
    proc, _ = _mscosim("msi", str(tmp_path / "head.csv"), "--out", str(tmp_path / "f"))
    assert proc.returncode == 2 and "--out" in proc.stderr and "is a file" in proc.stderr


@pytest.mark.slow  #
def test_output_folder_replaced_during_the_ride_goes_to_the_fallback(tmp_path, fmu_dir):
    out, rescue = tmp_path / "out", tmp_path / "rescue"
    proc = subprocess.Popen(
        [sys.executable, "-m", "orchestrator.cli", "run", CASE22, "--duration", "3000",
         "--out", str(out), "--fmus", str(fmu_dir)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "MSCOSIM_RESCUE_DIR": str(rescue)})
    # The folder is checked before the FMUs load; the ride (over 50 000 steps, so it reports
    # its progress) says when it is under way.
    wait_for_output(proc, "co-simulating", timeout=120.0)
    assert out.is_dir() and proc.poll() is None, "the run ended before the test could act"
    # The check has passed; now make the folder impossible: a file where it was.
    shutil.rmtree(out)
    out.write_text("not a folder")
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 2, stderr
    saved = list(rescue.glob("CASE2-2-*"))
    assert len(saved) == 1
    assert f"they were saved to {saved[0]} instead" in stderr
    df = pd.read_parquet(saved[0] / "timeseries.parquet")
    assert df["time"].iloc[-1] == pytest.approx(3000.0)
    assert (saved[0] / "summary.json").is_file() and (saved[0] / "ride.png").is_file()


# -- every family of mistake: exit 2, the problem and the fix named, no traceback, nothing
# -- half-written, refused before the work (in-process: argparse and the commands' checks) --

SCENARIOS = ROOT / "scenarios"


def _refused(capsys, argv: list[str], *needles: str) -> str:
    """Run ``mscosim argv`` in this process; it must exit 2 with every needle in stderr."""
    t0 = time.perf_counter()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's refusals
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    for needle in needles:
        assert needle in err, err
    assert "Traceback" not in err
    # Refused before any ride: a ride would take seconds, the checks milliseconds (a loaded
    # CI machine aside: the bound is the cost of the work the checks must come before).
    assert time.perf_counter() - t0 < WITHIN_S
    return err


def _scenario(tmp_path: Path, body: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(body, encoding="utf-8")
    return path


def test_a_scenario_not_in_utf8_names_the_byte_and_the_fix(tmp_path, capsys):
    path = tmp_path / "latin1.toml"
    path.write_bytes('name = "x"\ndescription = "Stra\xdfe"\nduration = 5.0\n'.encode("latin-1"))
    _refused(capsys, ["run", str(path)], f"{path} is not UTF-8", "byte 0xdf on line 2",
             "save it as UTF-8")


@pytest.mark.parametrize("what, data, needle", [
    ("Vehicle.fmu", b"PK\x03\x04rest", "is not a scenario (expected a .toml or .ssp file)"),
    ("picture.toml", b"\x89PNG\r\n\x1a\n\x00\x00", "is a PNG picture, not a text file"),
    ("zip.toml", b"PK\x03\x04\x14\x00", "is a zip archive (an .fmu or .ssp is one)"),
])
def test_a_binary_file_given_as_the_scenario(tmp_path, capsys, what, data, needle):
    path = tmp_path / what
    path.write_bytes(data)
    _refused(capsys, ["run", str(path)], needle)


def test_a_folder_given_as_a_file(tmp_path, capsys):
    folder = tmp_path / "case.toml"
    folder.mkdir()
    _refused(capsys, ["run", str(folder)], "is a folder; give the scenario file in it")
    _refused(capsys, ["msi", str(tmp_path)], "is a folder; give the head-motion CSV file")


@pytest.mark.parametrize("content, needle", [
    (b"", "is empty; it needs a header line and rows"),
    (b"\x00\x01\x02\x03binary", "is a binary file, not a text file"),
    ("x,y\n0,0\n\xe9,1\n".encode("latin-1"), "is not UTF-8"),
])
def test_a_bad_route_csv(tmp_path, capsys, content, needle):
    (tmp_path / "road.csv").write_bytes(content)
    path = _scenario(tmp_path, 'name = "r"\n[route]\nsource = "csv"\nfile = "road.csv"\n')
    _refused(capsys, ["run", str(path)], needle)


def test_an_empty_steering_table(tmp_path, capsys):
    (tmp_path / "steer.csv").write_text("")
    path = _scenario(tmp_path, 'name = "t"\nduration = 5.0\n[steering]\nkind = "table"\n'
                     'file = "steer.csv"\n')
    _refused(capsys, ["run", str(path)], "steering table", "is empty")


def test_a_ride_longer_than_its_route_is_refused_with_the_travel_time(capsys):
    err = _refused(capsys, ["run", str(SCENARIOS / "dlc-cautious.toml"), "--duration", "600"],
                   "is longer than the route: its speed policy drives it in",
                   "leave it out (it defaults to the travel time)")
    travel = float(re.search(r"drives it in ([\d.]+) s", err).group(1))
    assert 5.0 < travel < 60.0  # a double lane change of ~120 m at 25-40 km/h


def test_a_step_too_long_for_the_steering_is_refused(capsys):
    # CASE2-2 steers at 0.3 Hz: 10 steps a period need step <= 0.333 s; 1/(2f) = 1.667 s
    # would sample the sine at its zeros (MSI 0).
    _refused(capsys, ["run", CASE22, "--step", "1.6666666666666667"],
             "is too long for the sine steering at 0.3 Hz", "step <= 0.333 s")


def test_a_step_too_long_for_the_road_at_its_speed_is_refused(capsys):
    # The sporty double lane change asks for lateral acceleration up to ~1.1 Hz (95 % of its
    # energy): 10 steps a period need step <= ~0.087 s.
    err = _refused(capsys, ["run", str(SCENARIOS / "dlc-sporty.toml"), "--step", "0.1"],
                   "is too long for this road at its speed")
    band = float(re.search(r"lies below ([\d.]+) Hz", err).group(1))
    assert 0.8 < band < 1.5


def test_a_start_speed_above_the_top_speed_is_refused(tmp_path, capsys):
    path = _scenario(tmp_path, f'name = "r"\n[route]\nsource = "csv"\nfile = '
                     f'"{SCENARIOS / "roads" / "dlc.csv"}"\nstart_speed_kmh = 60.0\n'
                     'max_speed_kmh = 40.0\n')
    _refused(capsys, ["run", str(path)], "start_speed_kmh = 60 km/h is above max_speed_kmh")


@pytest.mark.parametrize("argv", [
    ["compare", CASE22, "--duration", "nan"],
    ["optimize", CASE22, "--controller", "TiltingSeatController.fmu", "--duration", "-1"],
    ["export-ssp", CASE22, "-o", "x.ssp", "--duration", "inf"],
    ["container", CASE22, "-o", "x.fmu", "--step", "nan"],
    ["reproduce", "bond", "--step", "0"],
])
def test_numbers_are_checked_in_every_command(capsys, argv):
    _refused(capsys, argv, "is not a finite number of seconds > 0")


@pytest.mark.parametrize("argv", [
    ["compare", CASE22, "--workers", "0"],
    ["sweep", str(SCENARIOS / "case2-2.toml"), "--workers", "0"],
    ["reproduce", "table1", "--workers", "-2"],
    ["optimize", CASE22, "--controller", "X.fmu", "--workers", "0"],
    ["optimize", CASE22, "--controller", "X.fmu", "--trials", "0"],
])
def test_counts_below_one_are_refused_everywhere(capsys, argv):
    _refused(capsys, argv, "is not a whole number >= 1")


@pytest.mark.parametrize("address, needle", [
    ("notanaddress", "is not a scheduler address; give tcp://HOST:PORT"),
    ("tcp://127.0.0.1:99999", "is not a scheduler address"),
    ("127.0.0.1:1", "no Dask scheduler answers at 127.0.0.1:1"),
])
def test_a_bad_scheduler_is_refused_at_once(capsys, address, needle):
    t0 = time.perf_counter()
    _refused(capsys, ["compare", CASE22, "--scheduler", address], needle)
    assert time.perf_counter() - t0 < 5.0  # a refused connection is known at once


@pytest.mark.parametrize("command", [
    ["sweep", str(SCENARIOS / "case2-2.toml")],
    ["optimize", CASE22, "--controller", "TiltingSeatController.fmu"],
    ["compare", CASE22],
])
def test_every_out_is_checked_as_run_does(tmp_path, capsys, command):
    (tmp_path / "f").write_text("x")
    _refused(capsys, [*command, "--out", str(tmp_path / "f")], "is a file; give a folder path")
    _refused(capsys, [*command, "--out", str(tmp_path / "f" / "sub")],
             f"lies under the file {tmp_path / 'f'}")


@pytest.mark.parametrize("command, suffix", [
    (["export-ssp", CASE22], ".ssp"), (["container", CASE22], ".fmu")])
def test_every_output_file_is_checked(tmp_path, capsys, command, suffix):
    (tmp_path / "f").write_text("x")
    _refused(capsys, [*command, "-o", str(tmp_path / "f" / f"x{suffix}")], "its folder",
             "is a file; give a path in a folder")
    _refused(capsys, [*command, "-o", str(tmp_path)], "is a folder; give a file name")
    _refused(capsys, [*command, "-o", str(tmp_path / "x.zip")], f"does not end in {suffix}")
    _refused(capsys, [*command, "-o", f"/proc/mscosim{suffix}"], "is not writable")
    assert not list(tmp_path.glob("*.part"))


def test_a_bare_fmu_name_is_found_for_every_role_flag(tmp_path, capsys, fmu_dir):
    out = tmp_path / "rigid"
    assert main(["run", CASE22, "--duration", "2", "--passenger", "PassengerRigid.fmu",
                 "--out", str(out), "--fmus", str(fmu_dir)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"]


def test_an_fmu_of_the_wrong_role_is_refused_before_any_ride(tmp_path, capsys, fmu_dir):
    _refused(capsys, ["optimize", CASE22, "--controller", "Vehicle.fmu", "--vary",
                      "gain=0:1", "--out", str(tmp_path / "o"), "--fmus", str(fmu_dir)],
             "--controller Vehicle.fmu is not a controller FMU", "check-fmu")
    assert not (tmp_path / "o" / "trials.csv").exists()
    _refused(capsys, ["run", CASE22, "--passenger", "SVC.fmu", "--fmus", str(fmu_dir)],
             "--passenger SVC.fmu is not a passenger FMU")


def test_check_fmu_with_the_wrong_role_names_the_role_it_fits(capsys, fmu_dir):
    err = _refused(capsys, ["check-fmu", str(fmu_dir / "Vehicle.fmu"), "--role", "passenger"],
                   "is not a passenger FMU", "it fits the role vehicle")
    assert "problem" in capsys.readouterr().out or err


def test_every_command_uses_the_shared_argument_types():
    import argparse

    from orchestrator import arguments
    from orchestrator.cli import build_parser

    arguments.audit(build_parser())  # the real parser passes
    bad = argparse.ArgumentParser(prog="x")
    bad.add_argument("--duration", type=float)
    with pytest.raises(TypeError, match="argument duration must use a type"):
        arguments.audit(bad)


# -- sweep folders ----------------------------------------------------------------------------

ISHIGAMI = """scenario = "{base}"
[overrides]
"test.function" = "ishigami"
[axes]
"test.x1" = [-1.0, 0.0, 1.0]
"test.x2" = [0.5, 1.5]
"test.x3" = [0.2]
[design]
kind = "grid"
metric = "{metric}"
[results]
series = []
"""


def _ishigami(tmp_path: Path, name: str = "s.toml", metric: str = "ishigami",
              extra: str = "") -> Path:
    path = tmp_path / name
    path.write_text(ISHIGAMI.format(base=SCENARIOS / "case2-2.toml", metric=metric) + extra)
    return path


@pytest.fixture(autouse=False)
def hooks(monkeypatch):
    """The test-only analytic "ride" (the Ishigami function): sweeps without FMUs."""
    monkeypatch.setenv("MSCOSIM_TEST_HOOKS", "1")


def _sweep(argv: list[str]) -> int:
    return main(["sweep", *argv, "--workers", "1"])


def test_a_misspelt_metric_stops_after_the_first_ride_with_a_suggestion(tmp_path, capsys, hooks):
    out = tmp_path / "out"
    assert _sweep([str(_ishigami(tmp_path, metric="ishigamy")), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "design.metric = 'ishigamy' is not in a ride's summary; did you mean 'ishigami'?" \
        in err and "Traceback" not in err
    assert pd.read_csv(out / "sweep.csv")["status"].eq("ok").sum() >= 1  # kept
    # The rides done, the metric still wrong: the re-run says so before its report.
    assert _sweep([str(_ishigami(tmp_path, metric="ishigamy")), "--out", str(out)]) == 2
    assert "did you mean 'ishigami'?" in capsys.readouterr().err


def test_a_sweep_folder_belongs_to_one_sweep_file(tmp_path, capsys, hooks):
    out = tmp_path / "out"
    assert _sweep([str(_ishigami(tmp_path)), "--out", str(out)]) == 0
    before = (out / "sweep.csv").read_bytes()
    other = _ishigami(tmp_path, name="other.toml")
    _refused(capsys, ["sweep", str(other), "--out", str(out)],
             f"--out {out} holds the sweep of {tmp_path / 's.toml'}", "give another --out")
    assert (out / "sweep.csv").read_bytes() == before


def test_a_damaged_design_is_named_with_the_fix(tmp_path, capsys, hooks):
    out = tmp_path / "out"
    assert _sweep([str(_ishigami(tmp_path)), "--out", str(out)]) == 0
    (out / "design.json").write_text('{"sweep": ')
    _refused(capsys, ["sweep-report", str(out)], "design.json is damaged",
             "to write it again (finished rides are kept)")


def test_sweep_report_never_shrinks_the_table(tmp_path, capsys, hooks):
    out = tmp_path / "out"
    assert _sweep([str(_ishigami(tmp_path)), "--out", str(out)]) == 0
    before = (out / "sweep.csv").read_bytes()
    shutil.rmtree(out / "rows")
    _refused(capsys, ["sweep-report", str(out)], "the row files hold 0 finished rides but",
             "lists 6", "is kept as it is")
    assert (out / "sweep.csv").read_bytes() == before


def test_a_truncated_row_file_is_set_aside_and_its_rides_run_again(tmp_path, capsys, caplog,
                                                                    hooks):
    out = tmp_path / "out"
    assert _sweep([str(_ishigami(tmp_path)), "--out", str(out)]) == 0
    (part,) = (out / "rows").glob("part-*.parquet")
    part.write_bytes(part.read_bytes()[: len(part.read_bytes()) // 2])  # what a crash leaves
    assert _sweep([str(_ishigami(tmp_path)), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "cannot be read" in caplog.text and "its rides will be run again" in caplog.text
    assert "6 to run" in err
    assert (out / "rows" / "unreadable" / part.name).is_file()
    assert pd.read_csv(out / "sweep.csv")["status"].eq("ok").all()


def test_a_huge_design_prints_its_size_and_asks_for_yes(tmp_path, capsys, hooks):
    axes = "\n".join(f'"test.x{i}" = {{ start = 0.0, stop = 1.0, num = 100 }}' for i in (1, 2, 3))
    path = tmp_path / "huge.toml"
    path.write_text(f'scenario = "{SCENARIOS / "case2-2.toml"}"\n[overrides]\n'
                    f'"test.function" = "ishigami"\n[axes]\n{axes}\n[design]\nkind = "grid"\n'
                    'metric = "ishigami"\n')
    _refused(capsys, ["sweep", str(path), "--out", str(tmp_path / "o")],
             "1000000 rides planned", "more than 2000; add --yes")


@pytest.mark.parametrize("table, needle", [
    ("[vehicle]\nm_total = 1.53\nm_sprung = 1.37\n",  # tonnes for kg
     "VehicleParams.m_total = 1.53 is outside 200 to 10000"),
    ("[vehicle]\ninitial_speed = 180.0\n",  # km/h for m/s
     "VehicleParams.initial_speed = 180.0 is outside 0 to 100"),
])
def test_numbers_no_road_vehicle_could_have_are_refused(tmp_path, capsys, fmu_dir, table,
                                                        needle):
    path = _scenario(tmp_path, f'name = "odd"\nduration = 5.0\n{table}')
    _refused(capsys, ["run", str(path), "--out", str(tmp_path / "o"), "--fmus", str(fmu_dir)],
             needle, "check the unit")
    assert not (tmp_path / "o" / "summary.json").exists()
