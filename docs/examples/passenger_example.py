"""A minimal passenger FMU: the worked example of docs/fmus.md ("How to write a new passenger").

The passenger is rigid and fixed to the seat; its head rolls relative to the body by a
first-order lag of the seat's lateral specific force f_y = seat_ay + g sin(roll):

    tau theta' + theta = K f_y          (K > 0: the head leans out of the turn)

It shows the three parts every passenger FMU of the project has:

1. a pure core (``ExampleCore``): ``initial_state()``, ``step(x, u0, u1, h)`` with the input
   linear from u0 to u1 across the step (first-order hold, docs/architecture.md) and
   ``outputs(x, u)``, in the order of ``INPUT_NAMES`` / ``OUTPUT_NAMES``;
2. the passenger port of docs/fmus.md: all 12 seat-port inputs declared (even those not
   used), the 13 head-port and seat-reaction outputs, with the units of
   ``orchestrator.cosim.connections.ROLE_PORTS["passenger"]``;
3. a thin slave (``PassengerExample``) deriving from ``mscosim_slave.core_slave.CoreSlave``: tables
   of ``Var`` (name, unit, description, start) and ``make_params`` / ``make_model``. The base
   registers the variables, validates the parameters at the end of initialisation, holds the
   inputs first-order, refuses non-finite inputs and never raises into pythonfmu.

Build and check (from the checkout's root):

    python -m orchestrator.build.script_build docs/examples/passenger_example.py --out fmus
    fmpy validate fmus/PassengerExample.fmu
    mscosim check-fmu fmus/PassengerExample.fmu --role passenger
    mscosim run scenarios/zamzuri.toml --passenger fmus/PassengerExample.fmu

Plain pythonfmu also builds it (``pythonfmu build -f docs/examples/passenger_example.py
mscosim_slave``), and that FMU runs in any FMI host, but pythonfmu writes no units and no
InitialUnknowns: ``fmpy validate`` and ``mscosim check-fmu`` then report the missing units,
and ``mscosim run`` refuses it. The project's pipeline adds them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mscosim_slave.core_slave import CoreSlave, Var

INPUT_NAMES = ("seat_vy", "seat_vz", "seat_ay", "seat_az", "roll", "roll_rate", "roll_acc",
               "yaw_rate", "seat_ax", "pitch", "pitch_rate", "pitch_acc")
OUTPUT_NAMES = ("head_fx", "head_fy", "head_fz", "head_wx", "head_wy", "head_wz", "head_roll",
                "head_pitch", "head_roll_rel", "head_y_rel", "seat_force_y", "seat_force_z",
                "seat_moment_x")


@dataclass(frozen=True)
class ExampleParams:
    K: float = 0.07          # rad per m/s^2: static head roll per lateral specific force
    tau: float = 0.3         # s: time constant of the head-roll lag
    mass: float = 55.8       # kg: mass the seat carries
    head_height: float = 0.8  # m: head height above the seat point
    gravity: float = 9.81    # m/s^2

    def validate(self) -> ExampleParams:
        for name in ("K", "tau", "mass", "head_height", "gravity"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name}={getattr(self, name)!r} must be finite")
        for name in ("tau", "mass", "gravity"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0")
        return self


class ExampleCore:
    """State x = (theta,): head roll relative to the body, rad."""

    def __init__(self, p: ExampleParams) -> None:
        self.p = p

    def _target(self, u: np.ndarray) -> float:
        # u in the order of INPUT_NAMES: u[2] = seat_ay, u[4] = roll, u[9] = pitch.
        return self.p.K * (u[2] + self.p.gravity * math.cos(u[9]) * math.sin(u[4]))

    def initial_state(self) -> np.ndarray:
        return np.zeros(1)

    def step(self, x: np.ndarray, u0: np.ndarray, u1: np.ndarray, h: float) -> np.ndarray:
        # Exact for a target linear across the step (first-order hold), stable for any h.
        a = -math.expm1(-h / self.p.tau)          # 1 - exp(-h/tau)
        g1 = 1.0 - self.p.tau * a / h
        return np.array([(1.0 - a) * x[0] + (a - g1) * self._target(u0)
                         + g1 * self._target(u1)])

    def outputs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        p = self.p
        _, _, ay, az, roll, roll_rate, roll_acc, yaw, ax, pitch, pitch_rate, pitch_acc = (
            float(v) for v in u)
        th = float(x[0])
        th_dot = (self._target(u) - th) / p.tau
        gc = p.gravity * math.cos(pitch)              # gravity tilts with pitch and roll
        fx = ax - p.gravity * math.sin(pitch)         # seat specific force, body axes
        fy = ay + gc * math.sin(roll)
        fz = az + gc * math.cos(roll)
        # At the head height: the body's roll and pitch accelerations and, fore and aft, the
        # centripetal roll_rate * yaw_rate term carry the seat's motion rigidly up there.
        fbx = fx + (pitch_acc + roll_rate * yaw) * p.head_height
        fby = fy - roll_acc * p.head_height
        c, s = math.cos(th), math.sin(th)             # head axes: body axes rolled by theta
        return np.array([fbx, c * fby + s * fz, -s * fby + c * fz,
                         roll_rate + th_dot, c * pitch_rate + s * yaw,
                         -s * pitch_rate + c * yaw,
                         roll + th, pitch, th, 0.0,
                         -p.mass * fy, -p.mass * fz, 0.5 * p.head_height * p.mass * fy])


_UNITS = {"seat_vy": "m/s", "seat_vz": "m/s", "seat_ay": "m/s2", "seat_az": "m/s2",
          "roll": "rad", "roll_rate": "rad/s", "roll_acc": "rad/s2", "yaw_rate": "rad/s",
          "seat_ax": "m/s2", "pitch": "rad", "pitch_rate": "rad/s", "pitch_acc": "rad/s2",
          "head_fx": "m/s2", "head_fy": "m/s2", "head_fz": "m/s2", "head_wx": "rad/s",
          "head_wy": "rad/s", "head_wz": "rad/s", "head_roll": "rad", "head_pitch": "rad",
          "head_roll_rel": "rad", "head_y_rel": "m", "seat_force_y": "N", "seat_force_z": "N",
          "seat_moment_x": "N.m"}


class PassengerExample(CoreSlave):
    """Example passenger: rigid body, head roll a first-order lag of the lateral force."""

    author = "mscosim example"
    description = "Example passenger: head roll relative to the body = K f_y / (1 + tau s)"

    PARAMETERS = (
        Var("K", "rad.s2/m", "static head roll per unit lateral specific force", 0.07),
        Var("tau", "s", "time constant of the head-roll lag", 0.3),
        Var("mass", "kg", "mass the seat carries", 55.8),
        Var("head_height", "m", "head height above the seat point", 0.8),
        Var("gravity", "m/s2", "magnitude of gravity", 9.81),
    )
    INPUTS = tuple(Var(n, _UNITS[n], f"seat port input {n} (docs/fmus.md)")
                   for n in INPUT_NAMES)
    OUTPUTS = tuple(Var(n, _UNITS[n], f"passenger port output {n} (docs/fmus.md)",
                        9.81 if n == "head_fz" else 0.0) for n in OUTPUT_NAMES)

    def make_params(self, values: dict[str, float]) -> ExampleParams:
        return ExampleParams(**values).validate()

    def make_model(self, params: ExampleParams) -> ExampleCore:
        return ExampleCore(params)
