"""A pythonfmu slave that exposes a physics core (see docs/architecture.md).

A subclass declares its variables as :class:`Var` tables and implements
:meth:`CoreSlave.make_params` and :meth:`CoreSlave.make_model`; this base registers the
variables, validates parameters at the end of initialisation, holds the inputs first-order
across each step (docs/architecture.md), and refuses unphysical parameters, non-finite inputs
or states with an error in the FMU log that names the variable and a discarded step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

from .host import HostLogger, fmu_binary, release_at_exit


@dataclass(frozen=True)
class Var:
    """One FMU variable: name, unit (FMI unit string), description, start value."""

    name: str
    unit: str
    description: str
    start: float = 0.0


class CoreModel(Protocol):
    """What the slave needs from a core: its state at rest, a step and the outputs."""

    def initial_state(self) -> np.ndarray: ...

    def step(self, x: np.ndarray, u0: np.ndarray, u1: np.ndarray, h: float) -> np.ndarray: ...

    def outputs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray: ...


class CoreSlave(Fmi2Slave):
    """Base of the project's FMU slaves; subclasses fill the class attributes below."""

    PARAMETERS: tuple[Var, ...] = ()
    INPUTS: tuple[Var, ...] = ()
    OUTPUTS: tuple[Var, ...] = ()

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        for var in self.PARAMETERS:
            setattr(self, var.name, float(var.start))
            self.register_variable(Real(
                var.name, causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed, description=var.description,
            ))
        for var in self.INPUTS:
            setattr(self, var.name, float(var.start))
            self.register_variable(Real(
                var.name, causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous, description=var.description,
            ))
        for var in self.OUTPUTS:
            setattr(self, var.name, float(var.start))
            self.register_variable(Real(
                var.name, causality=Fmi2Causality.output,
                variability=Fmi2Variability.continuous, description=var.description,
            ))
        self._model: CoreModel | None = None
        self._x = np.zeros(0)
        self._u_prev = np.zeros(len(self.INPUTS))
        self._failed = False
        # Every variable is a Real registered in order, so a value reference indexes this.
        self._vr_names = [v.name for v in (*self.PARAMETERS, *self.INPUTS, *self.OUTPUTS)]
        self._input_names = [v.name for v in self.INPUTS]
        self._output_names = [v.name for v in self.OUTPUTS]
        # The values the host reads and writes, by value reference: inputs and outputs are
        # slices of it, so a step moves them with one slice copy each (the attributes set
        # above give pythonfmu the start values at build time and are not updated after).
        self._values = [float(v.start) for v in (*self.PARAMETERS, *self.INPUTS,
                                                  *self.OUTPUTS)]
        self._in0 = len(self.PARAMETERS)
        self._out0 = self._in0 + len(self.INPUTS)
        # Both pythonfmu 0.7.0 workarounds (fmi_slave/host.py); never fatal to the instance.
        self._binary = None
        self._host_logger: HostLogger | None = None
        try:
            self._binary = fmu_binary(self.resources, type(self).__name__)
            self._host_logger = HostLogger.attach(kwargs.get("logger"), self.instance_name,
                                                  self._binary)
            release_at_exit(self._binary)
        except Exception:  # noqa: BLE001, S110 - a host without them still works
            pass

    # pythonfmu's get_real/set_real check types and call a lambda per value; these two
    # look the attribute up directly, which matters at 100 000s of steps.
    def get_real(self, vrs: list[int]) -> list[float]:
        values = self._values
        return [values[vr] for vr in vrs]

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        table = self._values
        for vr, value in zip(vrs, values):
            table[vr] = float(value)

    # -- to be provided by subclasses -------------------------------------------------
    def make_params(self, values: dict[str, float]) -> Any:
        """Parameter object from the FMU parameter values; raise ValueError if unphysical."""
        raise NotImplementedError

    def make_model(self, params: Any) -> CoreModel:
        """The core model for validated parameters."""
        raise NotImplementedError

    # -- FMI ----------------------------------------------------------------------------
    # Nothing here raises into pythonfmu: its C++ layer turns an exception into fmi2Fatal and,
    # in pythonfmu 0.7.0, corrupts the heap on the way (a crash at the next garbage
    # collection). A refused initialisation is logged as an error and the FMU then discards
    # every step; a refused step returns False, which pythonfmu reports as fmi2Discard.
    def _failed_step(self, message: str) -> bool:
        self._failed = True
        # pythonfmu forwards log messages only with the host's debug logging on; an error
        # must reach the host's logger regardless (FMI 2.0), so it goes there directly.
        try:
            if self._host_logger is not None and not self._host_logger.debug_logging_on():
                self._host_logger.error(message)
                return False
        except Exception:  # noqa: BLE001, S110 - fall back to pythonfmu's queue
            pass
        self.log(message, Fmi2Status.error)
        return False

    def _publish(self, y: np.ndarray) -> None:
        self._values[self._out0:] = y.tolist()

    def exit_initialization_mode(self) -> None:
        name = type(self).__name__
        values = dict(zip((v.name for v in self.PARAMETERS), self._values[:self._in0]))
        try:
            model = self.make_model(self.make_params(values))
        except ValueError as exc:
            self._failed_step(f"{name}: invalid parameter: {exc}")
            return
        except Exception as exc:  # noqa: BLE001 - nothing may raise into pythonfmu
            self._failed_step(f"{name}: initialisation failed: {type(exc).__name__}: {exc}")
            return
        u = np.array(self._values[self._in0:self._out0], dtype=float)
        if not np.all(np.isfinite(u)):
            bad = [n for n, val in zip(self._input_names, u.tolist()) if not math.isfinite(val)]
            self._failed_step(f"{name}: start value of input {', '.join(bad)} is not finite; "
                              "set a finite value before initialisation.")
            return
        self._model, self._x, self._u_prev = model, model.initial_state(), u
        try:
            release_at_exit(self._binary)  # again if the model imported more libraries
        except Exception:  # noqa: BLE001, S110
            pass
        self._publish(model.outputs(self._x, u))

    def do_step(self, current_time: float, step_size: float) -> bool:
        # A refused step returns False (fmi2Discard in pythonfmu) rather than raising (which
        # pythonfmu reports as fmi2Fatal): the outputs of the last good step stay readable.
        if self._failed or self._model is None:
            return False
        name = type(self).__name__
        if not step_size > 0.0:
            return self._failed_step(f"{name}: step size {step_size!r} must be > 0 s")
        values = self._values[self._in0:self._out0]
        u1 = np.array(values)
        # One sum for the common case; a sum that overflowed from finite inputs is fine.
        bad = "" if math.isfinite(sum(values)) else ", ".join(
            f"{n}={val}" for n, val in zip(self._input_names, values) if not math.isfinite(val))
        if bad:
            return self._failed_step(
                f"{name} at t={current_time:.6g} s: input {bad} is not finite; the upstream "
                "model diverged or the input signal has gaps. Results up to t are valid."
            )
        try:
            x = self._model.step(self._x, self._u_prev, u1, step_size)
            if not math.isfinite(sum(x.tolist())):  # overflow to inf is divergence too
                return self._failed_step(
                    f"{name}: the state became non-finite in the step from "
                    f"t={current_time:.6g} s (h={step_size:.6g} s); the input is too large "
                    "for the model or the step is too long. Results up to t are valid."
                )
            y = self._model.outputs(x, u1)
        except (FloatingPointError, ValueError) as exc:
            return self._failed_step(f"{name} at t={current_time:.6g} s: {exc}")
        except Exception as exc:  # noqa: BLE001 - nothing may raise into pythonfmu
            return self._failed_step(
                f"{name} at t={current_time:.6g} s: internal error {type(exc).__name__}: {exc}"
            )
        self._x, self._u_prev = x, u1
        self._publish(y)
        return True
