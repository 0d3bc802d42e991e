"""Run each compiled core over a short ride and save its states and outputs (tests/test_jit.py).

``python tests/jit_probe.py OUT.npz`` writes one array per core; run once with numba and
once with NUMBA_DISABLE_JIT=1, the two files must agree. The rides exercise every branch the
kernels have on a real drive: steering, braking and driving (the friction ellipse), substeps,
the passenger's pitch port and the SVC's multi-substep path. Each core's ride is also run
through its fused per-step path (``kernel``, the one the FMUs take), saved as
``<core>_fused``: it must equal the plain ``step`` and ``outputs`` bit for bit.
"""

from __future__ import annotations

import sys

import numpy as np


def vehicle() -> np.ndarray:
    from vehicle_fmu.dynamics import VehicleModel
    from vehicle_fmu.params import VehicleParams

    model = VehicleModel(VehicleParams(initial_speed=20.0))
    x = model.initial_state()
    rows, u0 = [], np.zeros(8)
    for k in range(1, 601):
        t = 0.01 * k
        # Sine steering, then a brake pulse and a drive pulse (combined slip), passenger loads,
        # a road that climbs and leans.
        ax = -6.0 if 2.0 < t < 3.0 else (2.0 if 4.0 < t < 5.0 else 0.0)
        u1 = np.array([0.08 * np.sin(2.0 * t), 40.0 * np.sin(t), -30.0, 5.0, ax, 0.0,
                       0.05 * np.sin(0.5 * t), 0.03 * np.cos(t)])
        x = model.step(x, u0, u1, 0.01)
        rows.append(np.concatenate((x, model.outputs(x, u1), model.derivatives(x, u1))))
        u0 = u1
    return np.array(rows)


def passenger() -> np.ndarray:
    from passenger_fmu import default_params
    from passenger_fmu.core import PassengerModel

    model = PassengerModel(default_params())
    x = model.initial_state()
    rows, u0 = [], np.zeros(12)
    for k in range(1, 401):
        t = 0.01 * k
        u1 = np.array([0.0, 0.0, 3.0 * np.sin(2.0 * t), 0.2 * np.sin(5.0 * t),
                       0.05 * np.sin(2.0 * t), 0.1 * np.cos(2.0 * t), -0.2 * np.sin(2.0 * t),
                       0.1, 1.0 * np.sin(t), 0.02 * np.sin(t), 0.02 * np.cos(t),
                       -0.02 * np.sin(t)])
        x = model.step(x, u0, u1, 0.01)
        rows.append(np.concatenate((x, model.outputs(x, u1))))
        u0 = u1
    return np.array(rows)


def svc() -> np.ndarray:
    import svc_fmu
    from svc_fmu.integrator import SVCStepper

    stepper = SVCStepper(svc_fmu.IN1)
    x = stepper.initial_state()
    rows, u0 = [], np.array([0.0, 0.0, 9.81, 0.0, 0.0, 0.0])
    for k in range(1, 401):
        t = 0.05 * k
        u1 = np.array([0.5 * np.sin(t), 3.0 * np.sin(1.9 * t), 9.81 + np.cos(t),
                       0.3 * np.cos(1.9 * t), 0.1 * np.sin(t), 0.2 * np.sin(1.9 * t)])
        # 0.05 s and, every tenth step, 0.25 s (three substeps of max_step 0.1 s).
        h = 0.25 if k % 10 == 0 else 0.05
        x = stepper.step(x, u0, u1, h)
        rows.append(np.concatenate((x, stepper.outputs(x, u1))))
        u0 = u1
    return np.array(rows)


def fused_ride(model, u: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows (state, outputs) of the inputs ``u`` (row 0 the initial input) and steps ``h``,
    through ``step``/``outputs`` and through ``advance``, as the FMU slave calls them."""
    from mscosim_slave.jit import buffer, vector

    x = model.initial_state()
    plain = []
    for k in range(1, len(u)):
        x = model.step(x, u[k - 1], u[k], h[k])
        plain.append(np.concatenate((x, model.outputs(x, u[k]))))
    x, u0 = vector(model.initial_state()), vector(u[0])
    io = (x, u0, buffer(u.shape[1]), buffer(len(x)), buffer(len(plain[0]) - len(x)))
    fused = []
    for k in range(1, len(u)):
        io[2][:] = u[k].tolist()
        kernel, ops = model.kernel(float(h[k]))
        assert np.isfinite(kernel(ops, io, float(h[k])))
        fused.append(np.concatenate((np.array(x), np.array(io[4]))))
    return np.array(plain), np.array(fused)


def fused() -> dict[str, np.ndarray]:
    import svc_fmu
    from passenger_fmu import default_params
    from passenger_fmu.core import PassengerModel
    from svc_fmu.integrator import SVCStepper
    from vehicle_fmu.params import VehicleParams
    from vehicle_fmu.tilting_seat import TiltingSeatVehicle

    t = 0.01 * np.arange(401)
    w = np.sin(2.0 * t)
    tilt = np.where((t > 1.0) & (t < 3.0), 0.05 * np.sin(3.0 * t), 0.0)  # level, then tilted
    rides = {
        "vehicle": (TiltingSeatVehicle(VehicleParams(initial_speed=20.0, tilt_axis_height=0.4)),
                    np.column_stack([0.08 * w, 40.0 * np.sin(t), -30.0 + 0 * t, 5.0 + 0 * t,
                                     np.where((t > 2.0) & (t < 2.5), -6.0, 0.0), 0 * t,
                                     0.05 * np.sin(0.5 * t), 0.03 * np.cos(t), tilt]),
                    np.full(len(t), 0.01)),
        "passenger": (PassengerModel(default_params()),
                      np.column_stack([0 * t, 0 * t, 3.0 * w, 0.2 * np.sin(5.0 * t), 0.05 * w,
                                       0.1 * np.cos(2.0 * t), -0.2 * w, 0.1 + 0 * t, np.sin(t),
                                       0.02 * np.sin(t), 0.02 * np.cos(t), -0.02 * np.sin(t)]),
                      np.full(len(t), 0.01)),
        # 0.05 s and, every tenth step, 0.25 s (the split path of advance).
        "svc": (SVCStepper(svc_fmu.IN1),
                np.column_stack([0.5 * np.sin(t), 3.0 * w, 9.81 + np.cos(t),
                                 0.3 * np.cos(2.0 * t), 0.1 * np.sin(t), 0.2 * w]),
                np.where(np.arange(len(t)) % 10 == 0, 0.25, 0.05)),
    }
    out = {}
    for name, (model, u, h) in rides.items():
        out[f"{name}_plain"], out[f"{name}_fused"] = fused_ride(model, u, h)
    return out


def main() -> None:
    from mscosim_slave import jit

    np.savez(sys.argv[1], vehicle=vehicle(), passenger=passenger(), svc=svc(),
             enabled=np.array(jit.ENABLED), **fused())


if __name__ == "__main__":
    main()
