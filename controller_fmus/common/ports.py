"""The controller port (docs/controllers.md): vehicle motion in, actuator commands out.

The master feeds a controller the vehicle's outputs of the previous communication step (a
sampled controller, one step of delay) and feeds its commands to the vehicle inputs of the same
names (the anti-roll moment; the tilt of the seat the vehicle carries) for the next step.
``orchestrator.cosim.connections`` builds the controller role's port contract from these tables.
"""

from __future__ import annotations

CONTROLLER_INPUTS: dict[str, tuple[str, str]] = {
    "lat_acc": ("m/s2", "vehicle lateral acceleration at the CG, body axes, gravity excluded"),
    "long_acc": ("m/s2", "vehicle longitudinal acceleration at the CG, gravity excluded"),
    "seat_ay": ("m/s2", "seat lateral inertial acceleration, body axes, gravity excluded"),
    "seat_az": ("m/s2", "seat vertical inertial acceleration, body axes, gravity excluded"),
    "roll": ("rad", "body roll angle (positive right side down)"),
    "roll_rate": ("rad/s", "body roll rate"),
    "yaw_rate": ("rad/s", "yaw rate"),
    "speed": ("m/s", "forward speed"),
    "pitch": ("rad", "body pitch angle (positive nose down)"),
    "pitch_rate": ("rad/s", "body pitch rate"),
}
"""(unit, description) of each controller input: vehicle outputs of the same name."""

CONTROLLER_OUTPUTS: dict[str, tuple[str, str]] = {
    "roll_moment_cmd": ("N.m", "active anti-roll moment on the body about +x, reacted by the "
                               "axles"),
    "seat_tilt_cmd": ("rad", "seat roll relative to the body about the vehicle's tilt axis "
                             "(positive right side down)"),
}
"""(unit, description) of each command; a controller drives one or both, the other stays 0."""

INPUT_NAMES: tuple[str, ...] = tuple(CONTROLLER_INPUTS)
OUTPUT_NAMES: tuple[str, ...] = tuple(CONTROLLER_OUTPUTS)
