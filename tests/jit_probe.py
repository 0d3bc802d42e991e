"""Run each compiled core over a short ride and save its states and outputs (tests/test_jit.py).

``python tests/jit_probe.py OUT.npz`` writes one array per core; run once with numba and
once with NUMBA_DISABLE_JIT=1, the two files must agree. The rides exercise every branch the
kernels have on a real drive: steering, braking and driving (the friction ellipse), substeps,
the passenger's pitch port and the SVC's multi-substep path.
"""

from __future__ import annotations

import sys

import numpy as np


def vehicle() -> np.ndarray:
    from vehicle_fmu.dynamics import VehicleModel
    from vehicle_fmu.params import VehicleParams

    model = VehicleModel(VehicleParams(initial_speed=20.0))
    x = model.initial_state()
    rows, u0 = [], np.zeros(6)
    for k in range(1, 601):
        t = 0.01 * k
        # Sine steering, then a brake pulse and a drive pulse (combined slip), passenger loads.
        ax = -6.0 if 2.0 < t < 3.0 else (2.0 if 4.0 < t < 5.0 else 0.0)
        u1 = np.array([0.08 * np.sin(2.0 * t), 40.0 * np.sin(t), -30.0, 5.0, ax, 0.0])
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


def main() -> None:
    from fmi_slave import jit

    np.savez(sys.argv[1], vehicle=vehicle(), passenger=passenger(), svc=svc(),
             enabled=np.array(jit.ENABLED))


if __name__ == "__main__":
    main()
