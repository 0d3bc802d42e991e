"""Vehicle.fmu through FMPy: agreement with the core, refusals of bad parameters and input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.analysis.head_motion import drive_fmu
from orchestrator.build.fmu_build import ensure_fmus
from orchestrator.errors import SimulationError, UserError
from vehicle_fmu import OUTPUT_NAMES, VehicleModel, VehicleParams


@pytest.fixture(scope="module")
def vehicle_fmu():
    return ensure_fmus(identifiers=["Vehicle"]) / "Vehicle.fmu"


def sine_steer(duration=20.0, h=0.01, amp_deg=5.0, freq=0.3):
    t = np.arange(int(round(duration / h)) + 1) * h
    return t, math.radians(amp_deg) * np.sin(2 * np.pi * freq * t)


def test_fmu_and_core_give_the_same_numbers(vehicle_fmu):
    t, steer = sine_steer()
    outs = ("seat_ay", "roll", "lat_acc", "yaw_rate", "seat_vz", "fz_fr")
    df = drive_fmu(vehicle_fmu, t, {"steer": steer}, outs)
    model = VehicleModel(VehicleParams())
    x = model.initial_state()
    zero = [0.0, 0.0, 0.0]
    ref = [model.outputs(x, [steer[0], *zero])]
    for k in range(len(t) - 1):
        x = model.step(x, [steer[k], *zero], [steer[k + 1], *zero], t[k + 1] - t[k])
        ref.append(model.outputs(x, [steer[k + 1], *zero]))
    ref = np.array(ref)
    for name in outs:
        np.testing.assert_allclose(df[name], ref[:, OUTPUT_NAMES.index(name)], rtol=0,
                                   atol=1e-12)
    assert df["lat_acc"].abs().max() > 3.0  # the manoeuvre is a real one


@pytest.mark.parametrize("name, value", [
    ("initial_speed", -5.0), ("mu", 0.0), ("m_total", -1530.0),
    ("k_susp_f", -1.0),
    ("c_f", -80000.0), ("j_x", 0.0),
])
def test_unphysical_parameter_is_refused_with_its_name(vehicle_fmu, name, value):
    t, steer = sine_steer(1.0)
    with pytest.raises(UserError, match=rf"\b{name}\b"):
        drive_fmu(vehicle_fmu, t, {"steer": steer}, ("lat_acc",), {name: value})


def test_nan_steering_is_refused_and_no_nan_reaches_the_outputs(vehicle_fmu):
    t, steer = sine_steer(2.0)
    steer[150] = np.nan
    with pytest.raises(SimulationError, match=r"steer=nan") as info:
        drive_fmu(vehicle_fmu, t, {"steer": steer}, ("lat_acc", "roll"))
    partial = info.value.partial
    assert len(partial) == 150
    assert np.isfinite(partial[["lat_acc", "roll"]].to_numpy()).all()
