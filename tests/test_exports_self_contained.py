"""Self-contained exports: the command source or the route driver inside the SSP archive and
the container FMU, run by FMPy with no input and compared with the orchestrator.

Tolerances (docs/ssp.md): FMPy's masters are Jacobi. With the command source's one-step
lead, a steering ride computes the orchestrator's Jacobi numbers once the start transient
has gone; on a route the driver's commands reach the vehicle one step later than in the
orchestrator (which steps the driver first), and the final MSI of a 20 s curve stays within
2 % (measured: SSP +0.8 %, container -0.1 %).
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from series_compare import rms, rms_diff

from orchestrator.cosim.master import JACOBI, run_scenario
from orchestrator.cosim.scenario_system import command_table
from orchestrator.errors import UserError
from orchestrator.exports import container, ssp
from orchestrator.exports.shipping import STRING_RESOURCES
from orchestrator.inputs.scenario import from_dict, load
from orchestrator.inputs.speed_profile import SpeedController
from scenario_commands_fmu.core import CommandsModel, CommandsParams, CommandTable

ROOT = Path(__file__).resolve().parent.parent

CURVE = {"name": "curve", "step": 0.02, "duration": 20.0, "route": {
    "source": "segments", "speed": "constant", "speed_kmh": 60.0, "segments": [
        {"type": "straight", "length": 30.0},
        {"type": "clothoid", "length": 40.0, "from_radius": 0, "to_radius": 100.0},
        {"type": "arc", "length": 120.0, "radius": 100.0},
        {"type": "clothoid", "length": 40.0, "from_radius": 100.0, "to_radius": 0},
        {"type": "straight", "length": 200.0}]}}




@pytest.fixture(scope="module")
def curve():
    return from_dict(CURVE)


@pytest.fixture(scope="module")
def curve_reference(curve, fmu_dir):
    return run_scenario(curve, fmu_dir, build=False).df


def test_command_table_gives_the_masters_commands():
    s = load(ROOT / "scenarios" / "foreaft-0.2hz.toml").replace(duration=4.0)
    table = CommandTable.from_text(command_table(s))
    times = np.arange(int(round(4.0 / s.step)) + 2) * s.step
    ctrl = SpeedController(s.speed.reference(s.base_dir), s.vehicle_params().tau_ax, times,
                           s.speed.gain)
    model = CommandsModel(CommandsParams(speed_gain=s.speed.gain, lead=s.step), table)
    # After the step from t_k the source gives, with the speed U(t_k) it was fed, the
    # master's command for the step t_{k+1} -> t_{k+2} (lead = one step): to round-off.
    x = model.initial_state()
    for k in range(5):
        u = np.array([13.0 + 0.1 * k])
        x = model.step(x, u, u, s.step)
        assert model.outputs(x, u)[1] == pytest.approx(ctrl.command(k + 2, u[0]), abs=1e-12)
    # The first step takes the vehicle's initial speed when given, not a zero input.
    model = CommandsModel(CommandsParams(initial_speed=13.9), table)
    x = model.step(model.initial_state(), np.zeros(1), np.zeros(1), s.step)
    assert x[1] == 13.9
    with pytest.raises(ValueError, match="header"):
        CommandTable.from_text("t,steer\n0,0\n1,0\n")


def test_route_archive_has_the_driver_and_no_input(curve, fmu_dir, tmp_path):
    from fmpy.ssp.ssd import read_ssd

    path = ssp.export_ssp(curve, tmp_path / "curve.ssp", fmu_dir, build=False)
    ssd = read_ssd(str(path), validate=True)
    assert [c.name for c in ssd.system.elements] == ["driver", "vehicle", "passenger", "svc"]
    assert not [c for c in ssd.system.connectors if c.kind == "input"]
    conns = {(c.startElement, c.startConnector, c.endElement, c.endConnector)
             for c in ssd.system.connections}
    assert ("driver", "steer", "vehicle", "steer") in conns
    assert ("driver", "ax_cmd", "vehicle", "ax_cmd") in conns
    assert ("vehicle", "yaw", "driver", "yaw") in conns
    params = {p.name: p for p in ssp.read_parameter_set(path).parameters}
    assert float(params["driver.initial_speed"].value) == pytest.approx(60 / 3.6)
    assert "driver.route" not in params  # a String: it ships in the driver FMU
    with zipfile.ZipFile(path) as zf, zipfile.ZipFile(zf.open("resources/Driver.fmu")) as drv:
        assert drv.read(STRING_RESOURCES["route"]).decode() == curve.route.table


def test_route_ssp_runs_without_input_and_agrees(curve, curve_reference, fmu_dir, tmp_path):
    from fmpy.ssp.simulation import simulate_ssp

    path = ssp.export_ssp(curve, tmp_path / "curve.ssp", fmu_dir, build=False)
    # Nothing but the archive and its parameter set.
    raw = simulate_ssp(str(path), stop_time=1.0, step_size=0.02,
                       parameter_set=ssp.read_parameter_set(path))
    assert raw["vehicle.speed"][-1] == pytest.approx(60 / 3.6, abs=0.01)
    df = ssp.simulate(path, curve, curve.step)
    ref = curve_reference
    assert df["time"].iloc[-1] == pytest.approx(20.0)
    # The car took the curve: a_y = U^2/R = 2.8 m/s^2.
    assert df["lat_acc"].max() == pytest.approx(16.667**2 / 100, rel=0.05)
    assert np.abs(df["tracking_error"]).max() < 0.3
    assert rms_diff(df, ref, "lat_acc") < 0.01 * rms(ref["lat_acc"])
    assert rms_diff(df, ref, "head_roll") < 0.01 * rms(ref["head_roll"])
    assert df["msi"].iloc[-1] == pytest.approx(ref["msi"].iloc[-1], rel=0.02)


def test_route_container_runs_without_input_and_agrees(curve, curve_reference, fmu_dir,
                                                       tmp_path):
    from fmpy import read_model_description

    path = container.build_container(curve, tmp_path / "Curve.fmu", fmu_dir, build=False)
    md = read_model_description(str(path))
    assert not [v for v in md.modelVariables if v.causality == "input"]
    df = container.simulate(path, curve)
    ref = curve_reference
    assert rms_diff(df, ref, "lat_acc") < 0.01 * rms(ref["lat_acc"])
    assert df["msi"].iloc[-1] == pytest.approx(ref["msi"].iloc[-1], rel=0.02)


def test_steering_ride_self_contained_is_the_orchestrators_jacobi(fmu_dir, tmp_path):
    s = load(ROOT / "scenarios" / "case2-2.toml").replace(duration=10.0)
    ja = run_scenario(s, fmu_dir, method=JACOBI, build=False).df
    path = ssp.export_ssp(s, tmp_path / "case.ssp", fmu_dir, build=False)
    with zipfile.ZipFile(path) as zf:
        assert ssp.STEER_CSV not in zf.namelist()
        with zipfile.ZipFile(zf.open("resources/ScenarioCommands.fmu")) as cmd:
            assert STRING_RESOURCES["table"] in cmd.namelist()
    df = ssp.simulate(path, s, s.step)
    cf = container.simulate(container.build_container(s, tmp_path / "C.fmu", fmu_dir,
                                                      build=False), s)
    for out in (df, cf):
        # the source's lead of one step gives the vehicle the orchestrator's steer(t + h):
        # the same numbers after the start transient (FMPy's connectors start at 0)
        assert rms_diff(out, ja, "lat_acc", t_min=5.0) < 1e-8 * rms(ja["lat_acc"])
        assert rms_diff(out, ja, "head_roll", t_min=5.0) < 1e-4 * rms(ja["head_roll"])
        assert out["msi"].iloc[-1] == pytest.approx(ja["msi"].iloc[-1], rel=0.01)


RIDES_FOR_OTHER_MASTERS = (("case2-2", 60.0, 1e-3), ("brake-into-curve", 20.0, 1e-9),
                           ("controllers/case2-2-active-roll", 20.0, 2e-3),
                           ("recorded-motion", 20.0, 1e-4), ("country-sporty", 20.0, 1e-2))


@pytest.mark.parametrize("name, duration, fmpy_rtol", [
    RIDES_FOR_OTHER_MASTERS[0],
    *(pytest.param(*ride, marks=pytest.mark.slow) for ride in RIDES_FOR_OTHER_MASTERS[1:])])
def test_libcosim_and_fmpy_run_the_archive_as_written(name, duration, fmpy_rtol, fmu_dir,
                                                       tmp_path):
    """DNV's libcosim (a C++ SSP master) loads the archive with the step of its annotation or
    a given one, applies the components' parameter sets and gives the orchestrator's Jacobi
    MSI to 1e-9 (measured about 1e-14: same FMUs, same order of operations, rounding only)
    for steering, speed-profile, controller, motion-replay and route archives (the route
    driver's delay line keeps its length when libcosim hands over a step of 0.02 s as
    0.020000000000000004). FMPy's master, which applies every connection only after a step,
    differs by the vehicle's first step with steer = 0 and ax_cmd = 0 (5.6e-4 of CASE2-2's
    MSI after 60 s, 1e-3 on the country road; the speed profile, which starts straight,
    agrees to rounding)."""
    pytest.importorskip("libcosimpy", reason="libcosim's Python binding is not installed")
    import libcosim_run as libcosim
    s = load(ROOT / "scenarios" / f"{name}.toml").replace(duration=duration)
    ja = run_scenario(s, fmu_dir, method=JACOBI, build=False).df
    path = ssp.export_ssp(s, tmp_path / f"{s.name}.ssp", fmu_dir, build=False)
    for step in (None, s.step) if name == "case2-2" else (None,):
        got = libcosim.final_values(path, s.duration, {"svc": ["msi"]}, step)
        assert got["svc.msi"] == pytest.approx(ja["msi"].iloc[-1], rel=1e-9, abs=0)
    fmpy_msi = ssp.simulate(path, s, s.step)["msi"].iloc[-1]
    assert fmpy_msi == pytest.approx(ja["msi"].iloc[-1], rel=fmpy_rtol)


def test_speed_profile_is_followed_inside_the_container(fmu_dir, tmp_path):
    s = load(ROOT / "scenarios" / "foreaft-0.2hz.toml").replace(duration=10.0)
    ref = run_scenario(s, fmu_dir, build=False).df
    cf = container.simulate(container.build_container(s, tmp_path / "F.fmu", fmu_dir,
                                                      build=False), s)
    # the speed loop is closed in the container: the fore-aft sine is driven
    assert np.ptp(cf["speed"]) > 0.5 * np.ptp(ref["speed"]) > 0
    assert rms_diff(cf, ref, "speed") < 0.05 * np.ptp(ref["speed"])
    assert cf["msi"].iloc[-1] == pytest.approx(ref["msi"].iloc[-1], rel=0.03)


def test_open_inputs_still_export_and_refuse_closed_loops(fmu_dir, tmp_path, curve):
    from orchestrator.cli import main

    scenario = str(ROOT / "scenarios" / "case2-2.toml")
    out = tmp_path / "open.ssp"
    assert main(["export-ssp", scenario, "-o", str(out), "--duration", "2", "--open-inputs",
                 "--fmus", str(fmu_dir)]) == 0
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(out))
    assert [c.name for c in ssd.system.connectors if c.kind == "input"] == ["steer"]
    assert main(["container", "-o", str(tmp_path / "O.fmu"), scenario, "--open-inputs",
                 "--fmus", str(fmu_dir)]) == 0
    fore = load(ROOT / "scenarios" / "foreaft-0.2hz.toml")
    for s in (curve, fore):
        with pytest.raises(UserError, match="without --open-inputs"):
            ssp.export_ssp(s, tmp_path / "x.ssp", fmu_dir, build=False, open_inputs=True)
    ctl = load(ROOT / "scenarios" / "case2-2.toml").replace(controller_fmu="PassiveController.fmu")
    with pytest.raises(UserError, match=r"\[controller\] needs .* without --open-inputs"):
        ssp.export_ssp(ctl, tmp_path / "y.ssp", fmu_dir, build=False, open_inputs=True)
    two_way = load(ROOT / "scenarios" / "case2-2.toml").replace(coupling="two-way")
    with pytest.raises(UserError, match="set coupling = \"one-way\""):
        ssp.export_ssp(two_way, tmp_path / "z.ssp", fmu_dir, build=False)


@pytest.mark.parametrize("mode", ["motion", "vehicle"])
def test_recorded_drive_exports_run_without_input_and_agree(mode, fmu_dir, tmp_path):
    # Motion replay: RecordedVehicle.fmu carries the table in its resources, no source.
    # Vehicle-level replay: the recorded steering and speed go in ScenarioCommands.fmu.
    s = load(ROOT / "scenarios" / f"recorded-{mode}.toml").replace(duration=20.0)
    ref = run_scenario(s, fmu_dir, build=False).df
    path = ssp.export_ssp(s, tmp_path / f"{mode}.ssp", fmu_dir, build=False)
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
    assert ("resources/ScenarioCommands.fmu" in names) == (mode == "vehicle")
    df = ssp.simulate(path, s, s.step)
    cf = container.simulate(container.build_container(s, tmp_path / "R.fmu", fmu_dir,
                                                      build=False), s)
    for name, out in (("ssp", df), ("container", cf)):
        # FMPy's Jacobi masters: one step of lag per link against the orchestrator's order.
        err = rms_diff(out, ref, "head_roll", t_min=5.0) / rms(ref["head_roll"])
        msi = out["msi"].iloc[-1] / ref["msi"].iloc[-1] - 1.0
        print(f"{mode} {name}: head roll rms diff {err:.2%}, final MSI {msi:+.2%}")
        assert err < 0.05
        assert abs(msi) < 0.05
    with pytest.raises(UserError, match="open-inputs" if mode == "motion" else "closed-loop"):
        ssp.export_ssp(s, tmp_path / "open.ssp", fmu_dir, build=False, open_inputs=True)
