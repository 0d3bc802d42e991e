"""The driver FMU in the master loop: stepped first each step, with the vehicle's outputs of
the previous step (the one-step lag is part of the driver's reaction delay, docs/routes.md),
its ``steer`` (and ``ax_cmd`` when the vehicle has that input) fed to the vehicle."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from orchestrator.cosim.connections import VEHICLE_TO_DRIVER, driver_links, route_climbs
from orchestrator.cosim.fmu_instance import FmuInstance
from orchestrator.errors import UserError
from orchestrator.inputs.route_scenario import CAR_PARAMETERS


def driver_path(scenario, fmu_dir: Path) -> Path:
    from orchestrator.cosim.fmu_files import resolve_fmu
    from orchestrator.cosim.port_check import check_role

    path = resolve_fmu(scenario.route.driver_fmu, fmu_dir, scenario.base_dir)
    check_role(path, "driver")
    return path


class DriverLink:
    """Wiring and stepping of a driver FMU next to the vehicle FMU."""

    def __init__(self, driver: FmuInstance, vehicle: FmuInstance, scenario,
                 vehicle_outputs: Sequence[str]) -> None:
        self.fmu = driver
        self.outputs = driver.names("output")
        links = driver_links(vehicle.names("input"), self.outputs,
                             route_climbs(scenario.route.table))
        #: The vehicle inputs the driver commands, in the order of :meth:`step`'s result.
        self.vehicle_inputs = [d for _, d in links]
        index = {n: i for i, n in enumerate(vehicle_outputs)}
        missing = [s for s, _ in VEHICLE_TO_DRIVER if s not in index]
        if missing:
            raise UserError(f"{vehicle.path.name} has no output {', '.join(missing)}, which "
                            "the driver needs")
        self._src = [index[s] for s, _ in VEHICLE_TO_DRIVER]
        out = {n: i for i, n in enumerate(self.outputs)}
        self._cmd = [out[s] for s, _ in links]
        var = driver.variables.get("route")
        if var is None or var.type != "String":
            raise UserError(f"{driver.path.name} has no String parameter 'route' for the "
                            "route table (docs/routes.md)")
        driver.raw.setString([var.valueReference], [scenario.route.table])
        # The car's geometry is filled in for the shipped driver; another driver FMU may not
        # need it (the parameters a scenario names explicitly must exist).
        driver.set_parameters({k: v for k, v in scenario.route.driver.items()
                               if k in driver.variables or k not in CAR_PARAMETERS})
        self._set = driver.real_setter(driver.vrs(d for _, d in VEHICLE_TO_DRIVER))
        self._step = driver.stepper()
        self._get = driver.real_getter(driver.vrs(self.outputs))
        self.y: list[float] = []

    def initialize(self, yv: Sequence[float], stop_time: float) -> list[float]:
        """Initialise from the vehicle's initial outputs; returns the first commands."""
        self._set([yv[i] for i in self._src])
        self.fmu.initialize(0.0, stop_time)
        self.y = self._get()
        return [self.y[i] for i in self._cmd]

    def step(self, t: float, h: float, yv: Sequence[float]) -> list[float]:
        """Step over [t, t+h] seeing the vehicle at t; returns the commands for the vehicle."""
        self._set([yv[i] for i in self._src])
        self._step(t, h)
        self.y = self._get()
        return [self.y[i] for i in self._cmd]
