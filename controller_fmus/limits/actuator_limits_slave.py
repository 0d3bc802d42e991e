"""FMU adapter of the car's actuator limits: the slave class ``ActuatorLimits``."""

from __future__ import annotations

import dataclasses

from controller_fmus.common.ports import CONTROLLER_OUTPUTS
from controller_fmus.limits.core import LimitsModel, LimitsParams
from mscosim_slave.core_slave import CoreSlave, Var

_DEFAULTS = LimitsParams()
_TEXT = {"roll_moment_max": ("N.m", "largest anti-roll moment the car accepts"),
         "seat_tilt_max": ("rad", "largest seat tilt the car accepts")}


class ActuatorLimits(CoreSlave):
    """The controller's commands clipped to the car's limits, and the time clipped."""

    author = "mscosim"
    description = "The car's actuator limits: controller commands clipped to what it takes"

    PARAMETERS = tuple(Var(f.name, *_TEXT[f.name], float(getattr(_DEFAULTS, f.name)))
                       for f in dataclasses.fields(LimitsParams))
    INPUTS = (Var("roll_moment_demand", "N.m", "the controller's roll_moment_cmd"),
              Var("seat_tilt_demand", "rad", "the controller's seat_tilt_cmd"))
    OUTPUTS = (*(Var(n, u, d + ", clipped to the car's limit")
                 for n, (u, d) in CONTROLLER_OUTPUTS.items()),
               Var("clipped_time", "s", "time during which a command was clipped"))

    # Defined here, not shared: see alt_passengers.rigid.body_slave on pythonfmu's loader.
    def make_params(self, values: dict[str, float]) -> LimitsParams:
        return LimitsParams(**values).validate()

    def make_model(self, params: LimitsParams) -> LimitsModel:
        return LimitsModel(params)
