"""A pythonfmu slave that exposes a physics core (see docs/architecture.md).

A subclass declares its variables as :class:`Var` tables and implements
:meth:`CoreSlave.make_params` and :meth:`CoreSlave.make_model`; this base registers the
variables, validates parameters at the end of initialisation, holds the inputs first-order
across each step (docs/architecture.md), and refuses non-finite inputs or states with an FMI
error and a log message that names the variable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status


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


class ModelError(Exception):
    """A failure the FMU reports as fmi2Error with a message for the user."""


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

    # -- to be provided by subclasses -------------------------------------------------
    def make_params(self, values: dict[str, float]) -> Any:
        """Parameter object from the FMU parameter values; raise ValueError if unphysical."""
        raise NotImplementedError

    def make_model(self, params: Any) -> CoreModel:
        """The core model for validated parameters."""
        raise NotImplementedError

    # -- FMI ----------------------------------------------------------------------------
    def _fail(self, message: str) -> None:
        # During initialisation pythonfmu turns the exception into fmi2Fatal; the log message
        # is what names the problem.
        self._failed = True
        self.log(message, Fmi2Status.error)
        raise ModelError(message)

    def _failed_step(self, message: str) -> bool:
        self._failed = True
        self.log(message, Fmi2Status.error)
        return False

    def _start_inputs(self) -> np.ndarray:
        u = np.array([getattr(self, v.name) for v in self.INPUTS], dtype=float)
        if not np.all(np.isfinite(u)):
            bad = [v.name for v, val in zip(self.INPUTS, u.tolist()) if not math.isfinite(val)]
            self._fail(f"{type(self).__name__}: start value of input {', '.join(bad)} is not "
                       "finite; set a finite value before initialisation.")
        return u

    def _publish(self, y: np.ndarray) -> None:
        for var, value in zip(self.OUTPUTS, y.tolist()):
            setattr(self, var.name, value)

    def exit_initialization_mode(self) -> None:
        values = {v.name: float(getattr(self, v.name)) for v in self.PARAMETERS}
        try:
            params = self.make_params(values)
            self._model = self.make_model(params)
        except ValueError as exc:
            self._fail(f"{type(self).__name__}: invalid parameter: {exc}")
        self._x = self._model.initial_state()
        self._u_prev = self._start_inputs()
        self._publish(self._model.outputs(self._x, self._u_prev))

    def do_step(self, current_time: float, step_size: float) -> bool:
        # A refused step returns False (fmi2Discard in pythonfmu) rather than raising (which
        # pythonfmu reports as fmi2Fatal): the outputs of the last good step stay readable.
        if self._failed or self._model is None:
            return False
        name = type(self).__name__
        if not step_size > 0.0:
            return self._failed_step(f"{name}: step size {step_size!r} must be > 0 s")
        u1 = np.array([getattr(self, v.name) for v in self.INPUTS], dtype=float)
        if not np.all(np.isfinite(u1)):
            bad = ", ".join(
                f"{v.name}={val}" for v, val in zip(self.INPUTS, u1.tolist())
                if not math.isfinite(val)
            )
            return self._failed_step(
                f"{name} at t={current_time:.6g} s: input {bad} is not finite; the upstream "
                "model diverged or the input signal has gaps. Results up to t are valid."
            )
        try:
            x = self._model.step(self._x, self._u_prev, u1, step_size)
        except (FloatingPointError, ValueError) as exc:
            return self._failed_step(f"{name} at t={current_time:.6g} s: {exc}")
        if not np.all(np.isfinite(x)):
            return self._failed_step(
                f"{name}: the state became non-finite in the step from t={current_time:.6g} s "
                f"(h={step_size:.6g} s); the input is too large for the model or the step is "
                "too long. Results up to t are valid."
            )
        self._x, self._u_prev = x, u1
        self._publish(self._model.outputs(x, u1))
        return True
