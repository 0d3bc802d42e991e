"""FMU adapter of the SVC core: the slave class ``SVC`` that ``mscosim build`` packages.

Ports follow the port tables of ``docs/fmus.md``: inputs ``f_x, f_y, f_z`` (head specific
force, m/s^2, head axes) and ``omega_x, omega_y, omega_z`` (head angular velocity, rad/s);
outputs ``msi`` (%) and ``conflict`` (m/s^2) and the sensed and estimated verticals.

The first input. The SVC starts at the rest equilibrium of an upright head (f = (0, 0, g)).
Masters that start every connection at 0 (FMPy's ``simulate_ssp``, whose connectors hold 0
until the first step has been taken) hand the SVC f = 0 for its first step: free fall, which
no seated head is in, and a jump from g to 0 that the model would read as a conflict (+6.7 %
MSI on a 60 s ride). So until the first input with a specific force arrives, an all-zero input
is taken as no input yet: the step holds the rest input. A master that sets the inputs before
initialisation (the orchestrator's, libcosim) never shows it an all-zero input.
"""

from __future__ import annotations

import dataclasses

from mscosim_slave.core_slave import CoreSlave, Var
from svc_fmu.integrator import MAX_STEP, SVCStepper
from svc_fmu.params import GRAVITY, IN1, SVCParams

_PARAM_DOC = {
    "K_a": ("1", "internal-model gain on the true acceleration"),
    "K_omega": ("1", "internal-model gain on the angular velocity"),
    "K_omegac": ("1", "canal-conflict feedback gain"),
    "K_vc": ("1/s", "integrated vertical-conflict feedback gain"),
    "K_ac": ("1", "sensed-acceleration conflict feedback gain"),
    "tau_d": ("s", "semicircular-canal time constant"),
    "tau_a": ("s", "canal adaptation time constant"),
    "tau": ("s", "low-pass time constant of the vertical estimate"),
    "P": ("%", "asymptotic MSI of a saturated conflict"),
    "tau_I": ("s", "time constant of each MSI accumulation lag"),
    "b": ("m/s2", "conflict at which the Hill function is one half"),
    "n": ("1", "Hill-function exponent"),
    "g0": ("m/s2", "magnitude of gravity"),
}


class SVC(CoreSlave):
    """6-DOF subjective-vertical-conflict motion-sickness model (IN1 parameters)."""

    author = "mscosim"
    description = (
        "6-DOF subjective vertical conflict model (Inoue, Liu & Wada 2023, IN1 parameters): "
        "head specific force and angular velocity in, motion sickness incidence out"
    )

    PARAMETERS = tuple(
        Var(f.name, _PARAM_DOC[f.name][0],
            f"{_PARAM_DOC[f.name][1]} (default: IN1 set)", getattr(IN1, f.name))
        for f in dataclasses.fields(SVCParams)
    ) + (Var("max_step", "s", "longest internal integration step", MAX_STEP),)
    INPUTS = (
        Var("f_x", "m/s2", "head specific force, x (forward), head axes"),
        Var("f_y", "m/s2", "head specific force, y (left), head axes"),
        Var("f_z", "m/s2", "head specific force, z (up), head axes; 9.81 upright at rest",
            GRAVITY),
        Var("omega_x", "rad/s", "head angular velocity about x (roll), head axes"),
        Var("omega_y", "rad/s", "head angular velocity about y (pitch), head axes"),
        Var("omega_z", "rad/s", "head angular velocity about z (yaw), head axes"),
    )
    OUTPUTS = (
        Var("msi", "%", "motion sickness incidence"),
        Var("conflict", "m/s2", "magnitude of the vertical conflict |v_s - v_hat|"),
        Var("hill", "1", "Hill function of the conflict"),
        Var("v_s_x", "m/s2", "sensed vertical, x"),
        Var("v_s_y", "m/s2", "sensed vertical, y"),
        Var("v_s_z", "m/s2", "sensed vertical, z", GRAVITY),
        Var("v_hat_x", "m/s2", "internal-model (estimated) vertical, x"),
        Var("v_hat_y", "m/s2", "internal-model (estimated) vertical, y"),
        Var("v_hat_z", "m/s2", "internal-model (estimated) vertical, z", GRAVITY),
        # The true gravity in head axes lets a host remove gravity from the head specific
        # force exactly (a = f - g), e.g. for the ISO 2631-1 dose value (docs/iso2631.md).
        Var("g_x", "m/s2", "true gravity in head axes (from the head angular velocity), x"),
        Var("g_y", "m/s2", "true gravity in head axes (from the head angular velocity), y"),
        Var("g_z", "m/s2", "true gravity in head axes (from the head angular velocity), z; "
            "9.81 upright", GRAVITY),
    )

    def exit_initialization_mode(self) -> None:
        super().exit_initialization_mode()
        step = self._fused  # None only when initialisation was refused
        if step is None:
            return
        values, in0, out0, rest = self._values, self._in0, self._out0, list(self._u_prev)

        def first_input(current_time: float, step_size: float) -> bool:
            # Until an input arrives (module docstring): hold the rest input. Then the fused
            # step takes over, so the check costs nothing on the steps of the ride.
            if any(values[in0:out0]):
                self._fused = step
            else:
                values[in0:out0] = rest
            return step(current_time, step_size)

        self._fused = first_input

    def make_params(self, values: dict[str, float]) -> SVCParams:
        values = dict(values)
        self._max_step = values.pop("max_step")
        return SVCParams(**values).validate()

    def make_model(self, params: SVCParams) -> SVCStepper:
        return SVCStepper(params, self._max_step)
