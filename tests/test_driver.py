"""The route driver: its FMU against the port contract, a 1 m offset on a straight, the
tracking error on short routes, the master's wiring, and the shipped rides (slow)."""

from __future__ import annotations

import dataclasses
import glob
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from driver_fmu.core import DriverModel, DriverParams, RouteTable, project
from orchestrator.cosim.master import run_scenario
from orchestrator.cosim.port_check import check_fmu
from orchestrator.errors import UserError
from orchestrator.inputs.scenario import from_dict, load, read_toml

ROOT = Path(__file__).resolve().parent.parent


def _straight(kmh: float, length: float = 300.0, offset: float = 0.0):
    s = from_dict({"name": "offset", "step": 0.02, "vehicle": {"speed_kmh": kmh},
                   "route": {"source": "segments", "speed": "constant", "speed_kmh": kmh,
                             "segments": [{"type": "straight", "length": length}]}})
    table = RouteTable.from_text(s.route.table)
    table = dataclasses.replace(table, y=table.y + offset)
    return s.replace(route=dataclasses.replace(s.route, table=table.to_text()))


def test_driver_fmu_fits_its_role_and_others_do_not(fmu_dir):
    assert check_fmu(fmu_dir / "Driver.fmu", "driver").ok
    report = check_fmu(fmu_dir / "Vehicle.fmu", "driver")
    assert any("String parameter 'route'" in p for p in report.problems)
    assert any("tracking_error" in p for p in report.problems)
    cli = subprocess.run([sys.executable, "-m", "orchestrator.cli", "check-fmu",
                          str(fmu_dir / "Driver.fmu"), "--role", "driver"],
                         capture_output=True, text=True)
    assert cli.returncode == 0, cli.stdout + cli.stderr


def test_projection_gives_station_and_signed_offset():
    s = np.arange(0.0, 101.0)
    table = RouteTable(s, s.copy(), np.zeros_like(s), np.zeros_like(s), np.zeros_like(s),
                       np.full_like(s, 10.0), np.zeros_like(s))
    assert project(table, 42.3, 1.5, 40.0) == pytest.approx((42.3, 1.5))
    assert project(table, 42.3, -0.7, 40.0) == pytest.approx((42.3, -0.7))


def test_reaction_delay_holds_the_command_back():
    s = np.arange(0.0, 201.0)
    table = RouteTable(s, s.copy(), np.ones_like(s), np.zeros_like(s), np.zeros_like(s),
                       np.full_like(s, 10.0), np.zeros_like(s))
    model = DriverModel(DriverParams(reaction_delay=0.2).validate(), table)
    h, x = 0.05, model.initial_state()
    on_line = np.array([0.0, 1.0, 0.0, 10.0, 0.0])   # on the centre line: no steer
    off_line = np.array([0.0, 0.0, 0.0, 10.0, 0.0])  # 1 m right of it: steer left
    x = model.step(x, on_line, on_line, h)
    steer = []
    for _ in range(6):
        x = model.step(x, off_line, off_line, h)
        steer.append(model.outputs(x, off_line)[0])
    # 0.2 s = 4 steps: the first four commands are still the on-line one.
    assert steer[:4] == pytest.approx([0.0] * 4, abs=1e-12)
    assert steer[4] > 0.005


def test_driver_returns_to_a_straight_after_a_1_m_offset(fmu_dir):
    # Documented in docs/routes.md: within 5 cm after about 2.5 s of driving (35 m at
    # 50 km/h), overshoot below 10 cm.
    r = run_scenario(_straight(50.0, offset=1.0), fmu_dir)
    e, x = r.df["tracking_error"].to_numpy(), r.df["x"].to_numpy()
    assert e[0] == pytest.approx(-1.0, abs=1e-6)  # the road is 1 m to the car's left
    out = np.nonzero(np.abs(e) > 0.05)[0]
    settle = x[out[-1] + 1]
    assert 20.0 < settle < 45.0
    assert e.max() < 0.1
    assert r.summary["tracking_error_max_m"] == pytest.approx(1.0, abs=1e-6)


def test_a_climbing_banked_road_reaches_the_vehicle_through_the_driver(fmu_dir):
    """A straight that climbs at 6 % and leans 3 deg: the route table carries grade and bank,
    the driver passes them at its station, the vehicle's attitude outputs carry them and the
    passenger's head feels the hill; a flat route's table is the text it was before."""
    flat = _straight(50.0)
    assert flat.route.table.splitlines()[0] == "s,x,y,heading,curvature,speed,accel"
    table = RouteTable.from_text(flat.route.table)
    grade, bank = np.arctan(0.06), np.radians(3.0)
    table = dataclasses.replace(table, grade=np.full_like(table.s, grade),
                                bank=np.full_like(table.s, bank))
    assert RouteTable.from_text(table.to_text()).grade == pytest.approx(table.grade, abs=1e-9)
    hill = flat.replace(route=dataclasses.replace(flat.route, table=table.to_text()),
                        duration=10.0)
    r = run_scenario(hill, fmu_dir)
    late = r.df["time"] > 5.0
    assert r.df.loc[late, "road_grade"].to_numpy() == pytest.approx(grade, abs=1e-9)
    # Attitude to the level: the road's angles plus the body's on its springs: the hill
    # squats it by < 0.2 deg; the bank's pull to the right, g sin(3 deg) = 0.51 m/s^2 held by
    # the tyres, rolls it like a left turn, by the roll gradient 0.087 rad/g: 0.0046 rad.
    assert r.df.loc[late, "pitch"].to_numpy() == pytest.approx(-grade, abs=0.004)
    assert (r.df.loc[late, "roll"].to_numpy() - bank) == pytest.approx(0.0046, abs=3e-4)
    # The driver holds 50 km/h up the hill; the head feels g sin(grade) = 0.59 m/s^2 fore-aft.
    assert r.df.loc[late, "speed"].to_numpy() == pytest.approx(50.0 / 3.6, abs=0.1)
    assert r.df.loc[late, "head_fx"].mean() == pytest.approx(9.81 * np.sin(grade), abs=0.05)


def test_driver_stops_waits_its_dwell_and_drives_off(fmu_dir):
    s = from_dict({"name": "stop", "step": 0.02, "passenger": {"fmu": "PassengerRigid.fmu"},
                   "route": {"source": "segments", "speed": "comfort", "style": "cautious",
                             "max_speed_kmh": 40.0, "start_speed_kmh": 30.0,
                             "stops_m": [100.0], "segments": [
                                 {"type": "straight", "length": 200.0}],
                             "driver": {"parameters": {"stop_dwell": 3.0}}}})
    r = run_scenario(s, fmu_dir)
    t, v, station = (r.df[c].to_numpy() for c in ("time", "speed", "station"))
    at_rest = (v < 0.3) & (np.abs(station - 100.0) < 2.0)
    # Below 0.3 m/s at the stop for the dwell, plus about half a second each while coming
    # to rest and driving off; once.
    rest_time = at_rest.sum() * (t[1] - t[0])
    assert 3.0 <= rest_time < 4.5
    assert np.all(np.diff(np.nonzero(at_rest)[0]) == 1)
    assert station[-1] > 190.0  # and then it drove on
    assert v.min() >= 0.0  # no reversing
    # The travel time includes the dwell: the ride ends near the route's end.
    assert station[-1] == pytest.approx(200.0, abs=10.0)
    # The comfort limits hold on the real car (ISO 15622 decel 3.5, accel 2 m/s^2) within
    # the lag of the drive and brakes.
    assert r.df["long_acc"].min() > -3.5 * 1.1 and r.df["long_acc"].max() < 2.0 * 1.1


def test_driver_follows_a_100_m_curve_at_60_kmh(fmu_dir):
    s = from_dict({"name": "curve", "step": 0.02, "route": {
        "source": "segments", "speed": "constant", "speed_kmh": 60.0, "segments": [
            {"type": "straight", "length": 30.0},
            {"type": "clothoid", "length": 40.0, "from_radius": 0, "to_radius": 100.0},
            {"type": "arc", "length": 120.0, "radius": 100.0},
            {"type": "clothoid", "length": 40.0, "from_radius": 100.0, "to_radius": 0},
            {"type": "straight", "length": 30.0}]}})
    r = run_scenario(s, fmu_dir)
    assert r.complete
    # a_y = U^2 / R = 2.8 m/s^2 in the arc: the car really took the curve.
    assert r.df["lat_acc"].max() == pytest.approx(16.667**2 / 100, rel=0.05)
    assert r.summary["tracking_error_max_m"] < 0.3
    assert r.summary["tracking_error_rms_m"] < 0.15
    # The master applies the driver's command: its steer column is the driver's output.
    assert np.allclose(r.df["steer"], r.df["driver.steer"])
    assert r.df["station"].iloc[-1] == pytest.approx(r.df["time"].iloc[-1] * 16.667, rel=0.01)


def test_a_bad_route_table_is_refused_at_initialisation(fmu_dir):
    s = _straight(30.0)
    bad = s.replace(route=dataclasses.replace(s.route, table="s,x\n0,0\n"))
    with pytest.raises(UserError, match="route table header"):
        run_scenario(bad, fmu_dir)


def test_dlc_at_the_sporty_lane_change_speed(fmu_dir):
    s = load(ROOT / "scenarios" / "dlc-sporty.toml")
    r = run_scenario(s.replace(passenger_fmu="PassengerRigid.fmu"), fmu_dir)
    # The car changes 3.5 m over 30 m and back: its y reaches the side lane.
    assert r.df["y"].max() == pytest.approx(3.5, abs=0.2)
    assert r.summary["tracking_error_max_m"] < 0.3


SHIPPED = sorted(p for p in glob.glob(str(ROOT / "scenarios" / "*.toml"))
                 if "cautious" in p or "sporty" in p)


@pytest.mark.slow
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: Path(p).stem)
def test_shipped_rides_tracking_error_below_0_3_m(path, fmu_dir):
    # At the route's own speed policy: the driver's ax_cmd drives the vehicle's speed.
    s = load(path).replace(passenger_fmu="PassengerRigid.fmu")
    r = run_scenario(s, fmu_dir)
    assert r.complete
    assert r.summary["tracking_error_max_m"] < 0.3
    # The comfort limits hold on the real car within its transients (docs/results.md: at
    # most 11 % over, in the urban 15 m turns); ISO 15622 longitudinal defaults.
    style = read_toml(Path(path), "scenario")["route"].get("style")
    if style:
        assert np.abs(r.df["lat_acc"]).max() < 1.15 * {"cautious": 1.5, "sporty": 3.0}[style]
        assert r.df["long_acc"].min() > -1.15 * 3.5 and r.df["long_acc"].max() < 1.15 * 2.0


@pytest.mark.parametrize("roads", [None, ["2", "0"], ["0", "2"]],
                         ids=["merge", "fabriksgatan-2-0", "fabriksgatan-0-2-backwards"])
def test_networks_are_driven_along_the_chosen_lane(roads, fmu_dir):
    """The shipped merge (roads 1 > 10 > 2 through a junction, road 2 backwards, climbing and
    banked) and esmini's Fabriksgatan crossing (through its junction, both ways) are driven
    within 0.3 m of the lane's centre after the first 20 m; the road's grade and bank reach
    the vehicle."""
    s = load(ROOT / "scenarios" / "merge-network.toml").replace(
        passenger_fmu="PassengerRigid.fmu")
    if roads is not None:
        data = read_toml(ROOT / "scenarios" / "merge-network.toml", "scenario")
        data["route"] = {"source": "xodr", "file": "routes/fabriksgatan.xodr", "roads": roads,
                         "speed": "comfort", "style": "cautious", "max_speed_kmh": 40.0}
        s = from_dict(data, str(ROOT / "scenarios" / "merge-network.toml")).replace(
            passenger_fmu="PassengerRigid.fmu")
    r = run_scenario(s, fmu_dir)
    after = r.df["station"] > 20.0
    worst = float(np.abs(r.df.loc[after, "tracking_error"].to_numpy()).max())
    assert worst < 0.3, worst
    if roads is None:
        assert r.df["road_grade"].max() == pytest.approx(0.030, abs=0.002)
        assert r.df["road_bank"].max() == pytest.approx(0.040, abs=0.002)


def test_route_scenarios_refuse_the_reference_and_the_exports(tmp_path):
    from orchestrator.analysis.reference import run_reference
    from orchestrator.exports.ssp import export_ssp

    s = _straight(30.0)
    with pytest.raises(UserError, match="no driver"):
        run_reference(s)
    # Exported self-contained (tests/test_exports_self_contained.py), not with open inputs.
    with pytest.raises(UserError, match="without --open-inputs"):
        export_ssp(s, tmp_path / "x.ssp", build=False, open_inputs=True)


def test_cli_runs_a_route_and_swaps_the_driver(tmp_path, fmu_dir, capsys):
    import json
    import shutil

    from orchestrator.cli import main

    scenario = str(ROOT / "scenarios" / "dlc-cautious.toml")
    mine = shutil.copy(fmu_dir / "Driver.fmu", tmp_path / "MyDriver.fmu")
    out = tmp_path / "out"
    assert main(["run", scenario, "--driver", str(mine), "--out", str(out),
                 "--passenger", str(fmu_dir / "PassengerRigid.fmu")]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["tracking_error_max_m"] < 0.3
    assert (out / "route.png").is_file() and (out / "speed.png").is_file()
    assert "tracking error: max" in capsys.readouterr().out
    # The flag takes effect: a vehicle FMU offered as the driver is refused with the report.
    assert main(["run", scenario, "--driver", str(fmu_dir / "Vehicle.fmu"),
                 "--out", str(tmp_path / "bad")]) == 2
    assert "is not a driver FMU" in capsys.readouterr().err
    assert main(["run", str(ROOT / "scenarios" / "case2-2.toml"), "--driver", str(mine)]) == 2


def test_speed_controller_feeds_forward_and_corrects():
    s = np.arange(0.0, 101.0)
    accel = np.full_like(s, 0.8)
    table = RouteTable(s, s.copy(), np.zeros_like(s), np.zeros_like(s), np.zeros_like(s),
                       np.full_like(s, 15.0), accel)
    p = DriverParams().validate()
    model = DriverModel(p, table)
    on_target = np.array([10.0, 0.0, 0.0, 15.0, 0.0])
    slow = np.array([10.0, 0.0, 0.0, 13.0, 0.0])
    assert model.accel_command(on_target, 10.0, 0.0) == pytest.approx(0.8)
    # The feed-forward is the policy's dU/dt at the car's own speed: 0.8 * 13/15.
    ff = 0.8 * 13.0 / 15.0
    assert model.accel_command(slow, 10.0, 0.0) == pytest.approx(ff + p.speed_kp * 2.0)
    assert model.accel_command(slow, 10.0, 1.0) == pytest.approx(
        ff + p.speed_kp * 2.0 + p.speed_ki)
    stopped = np.array([10.0, 0.0, 0.0, 0.0, 0.0])
    assert model.accel_command(stopped, 10.0, 0.0) == pytest.approx(p.max_accel)


def test_recorded_gpx_speeds_become_the_policy():
    s = load(ROOT / "scenarios" / "town-gpx-recorded.toml")
    t = RouteTable.from_text(s.route.table)
    # make_roads.py drove the track at a cautious comfort speed of at most 50 km/h.
    assert t.speed.max() < 50 / 3.6 * 1.05
    assert s.duration == pytest.approx(142.7, rel=0.02)  # 1 Hz points: ~143 s recorded


def test_the_delay_line_keeps_its_length_whatever_the_last_bit_of_the_step():
    """0.15 s is 7.5 steps of 0.02 s: a master that hands the step over as 0.02 +- 1 ulp
    (libcosim computes it from its time points) must not resize the line between steps."""
    from driver_fmu.core import _delay_steps

    steps = {_delay_steps(0.15, h) for h in (0.02, 0.019999999999999997, 0.020000000000000004)}
    assert steps == {8}
    assert _delay_steps(0.1, 0.02) == 5 and _delay_steps(0.0, 0.02) == 0
    assert _delay_steps(0.15, 0.05) == 3
