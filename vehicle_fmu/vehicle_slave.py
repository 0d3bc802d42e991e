"""FMU adapter of the vehicle core: the slave class ``Vehicle`` that ``mscosim build`` packages.

Ports follow the port tables of ``docs/fmus.md``: input ``steer`` (front road-wheel angle, rad)
and the passenger's reaction on the seat (``ext_force_y``, ``ext_force_z``, ``ext_moment_x``;
zero for the one-way "active bond"); outputs the seat port and the body motion, plus extras.

The tilting seat: input ``seat_tilt_cmd`` (rad, the seat's roll relative to the body about
an axis ``tilt_axis_height`` above the seat point), outputs ``seat_tilt``, ``seat_tilt_rate``,
``seat_tilt_acc`` and the seat port in the tilted seat's axes, ``tilted_<name>`` for each
name of the seat port (vehicle_fmu.seat.tilted_seat_port); the body outputs keep their
meaning. The tilt's rate is the slope of the input's first-order hold over the step (the
FMU's input convention, docs/architecture.md), (cmd(t + h) - cmd(t)) / h, and its
acceleration the change of that slope from the step before over h: the tilt the vehicle
applies is the piecewise-linear command, so a controller's rate limit holds exactly.
"""

from __future__ import annotations

import dataclasses

from mscosim_slave.core_slave import CoreSlave, Var
from vehicle_fmu.dynamics import OUTPUT_NAMES
from vehicle_fmu.params import VehicleParams
from vehicle_fmu.seat import SEAT_PORT
from vehicle_fmu.tilting_seat import TILT_OUTPUTS, TILTED, TiltingSeatVehicle

__all__ = ["TILT_OUTPUTS", "TILTED", "TiltingSeatVehicle", "Vehicle"]

_DEFAULTS = VehicleParams()

_PARAMS = {
    "initial_speed": ("m/s", "forward speed U at t = 0"),
    "mu": ("1", "tyre-road friction coefficient at zero slip velocity"),
    "seat_x": ("m", "seat point ahead of the CG"),
    "seat_y": ("m", "seat point left of the CG (negative: right-hand seat)"),
    "seat_z": ("m", "seat point above the CG"),
    "tilt_axis_height": ("m", "height of the tilting seat's roll axis above the seat point"),
    "m_total": ("kg", "total vehicle mass"),
    "m_sprung": ("kg", "sprung mass"),
    "j_z": ("kg.m2", "yaw moment of inertia about the CG"),
    "j_x": ("kg.m2", "roll moment of inertia of the sprung mass about its CG"),
    "a": ("m", "CG to front axle"),
    "b": ("m", "CG to rear axle"),
    "track": ("m", "track width (corners at +-track/2)"),
    "h_cg": ("m", "CG height above the ground"),
    "h_rc": ("m", "roll-axis height above the ground"),
    "wheel_radius": ("m", "wheel radius (height of the unsprung masses)"),
    "c_f": ("N/rad", "cornering stiffness of one front tyre"),
    "c_r": ("N/rad", "cornering stiffness of one rear tyre"),
    "c_x": ("N", "longitudinal slip stiffness of one tyre (not used: forces are imposed)"),
    "a_s": ("s/m", "Dugoff friction reduction with slip velocity"),
    "k_susp_f": ("N/m", "front wheel rate"),
    "k_susp_r": ("N/m", "rear wheel rate"),
    "c_susp_f": ("N.s/m", "front damper rate at the wheel"),
    "c_susp_r": ("N.s/m", "rear damper rate at the wheel"),
    "k_arb_f": ("N.m/rad", "front anti-roll bar stiffness"),
    "k_arb_r": ("N.m/rad", "rear anti-roll bar stiffness"),
    "j_y": ("kg.m2", "pitch moment of inertia of the sprung mass about its CG"),
    "h_pc": ("m", "pitch-axis height (anti-dive/anti-squat geometry)"),
    "drag_area": ("m2", "aerodynamic drag area Cd*A"),
    "air_density": ("kg/m3", "air density"),
    "f_roll": ("1", "rolling-resistance coefficient"),
    "tau_ax": ("s", "lag of the longitudinal actuators behind ax_cmd"),
    "drive_power": ("W", "largest drive power at the wheels"),
    "drive_front_share": ("1", "share of the drive force on the front axle"),
    "road_load_feedforward": ("1", "1: ax_cmd is the net acceleration (0 holds the speed); "
                              "0: m_total*ax_cmd is the wheel force"),
    "speed_hold_at_cg": ("1", "1: road loads balanced at the CG (seed's constant speed); "
                         "0: through the tyres"),
    "u_low": ("m/s", "speed below which the tyres' lateral forces fade to zero at rest"),
    "gravity": ("m/s2", "gravitational acceleration"),
}

_OUTPUTS = {
    "seat_vy": ("m/s", "seat lateral velocity, vehicle axes"),
    "seat_vz": ("m/s", "seat vertical velocity, vehicle axes"),
    "seat_ay": ("m/s2", "seat lateral inertial acceleration, vehicle axes, gravity excluded"),
    "seat_az": ("m/s2", "seat vertical inertial acceleration, vehicle axes, gravity excluded"),
    "roll": ("rad", "body roll angle to the gravity vertical: suspension roll + road bank "
             "(positive right side down)"),
    "roll_rate": ("rad/s", "body roll rate"),
    "roll_acc": ("rad/s2", "body roll acceleration"),
    "yaw_rate": ("rad/s", "body yaw rate (positive counter-clockwise from above)"),
    "lat_acc": ("m/s2", "CG lateral acceleration dV/dt + U yaw_rate"),
    "lat_vel": ("m/s", "CG lateral velocity V"),
    "yaw_acc": ("rad/s2", "yaw acceleration"),
    "heave": ("m", "heave displacement from static equilibrium"),
    "heave_vel": ("m/s", "heave velocity W"),
    "heave_acc": ("m/s2", "heave acceleration dW/dt"),
    "yaw": ("rad", "yaw angle"),
    "x": ("m", "path, earth X"),
    "y": ("m", "path, earth Y"),
    "seat_vx": ("m/s", "seat longitudinal velocity, vehicle axes"),
    "seat_ax": ("m/s2", "seat longitudinal inertial acceleration, vehicle axes"),
    **{f"fz_{c}": ("N", f"normal load, {c} tyre") for c in ("fl", "fr", "rl", "rr")},
    **{f"fy_{c}": ("N", f"lateral force, {c} tyre, wheel axes") for c in ("fl", "fr", "rl", "rr")},
    "alpha_f": ("rad", "front slip angle at the axle centre"),
    "alpha_r": ("rad", "rear slip angle at the axle centre"),
    "speed": ("m/s", "forward speed U"),
    "long_acc": ("m/s2", "CG longitudinal inertial acceleration dU/dt - V yaw_rate"),
    "pitch": ("rad", "body pitch angle to the level: suspension pitch - road grade (positive "
              "nose down)"),
    "pitch_rate": ("rad/s", "body pitch rate"),
    "pitch_acc": ("rad/s2", "body pitch acceleration"),
    **{f"fx_{c}": ("N", f"longitudinal force, {c} tyre, wheel axes")
       for c in ("fl", "fr", "rl", "rr")},
    "ax_act": ("m/s2", "acceleration the actuators ask for (ax_cmd through the lag tau_ax)"),
    "seat_tilt": ("rad", "seat roll relative to the body (positive right side down)"),
    "seat_tilt_rate": ("rad/s", "seat tilt rate (slope of seat_tilt_cmd over the step)"),
    "seat_tilt_acc": ("rad/s2", "seat tilt acceleration (change of the slope over the step)"),
}
_TILTED_OUTPUTS = {f"tilted_{n}": (_OUTPUTS[n][0], f"tilted seat, its axes: {_OUTPUTS[n][1]}")
                   for n in SEAT_PORT}


class Vehicle(CoreSlave):
    """Four-wheel vehicle with Dugoff tyres, speed and pitch states (mid-size sedan)."""

    author = "mscosim"
    description = (
        "Four-wheel vehicle model with Dugoff tyres (longitudinal, lateral, yaw, roll, pitch, "
        "heave), CarSim D-class sedan; seat port by rigid-body transfer from the CG"
    )

    PARAMETERS = tuple(
        Var(f.name, *_PARAMS[f.name], getattr(_DEFAULTS, f.name))
        for f in dataclasses.fields(VehicleParams)
    )
    INPUTS = (
        Var("steer", "rad", "front road-wheel steering angle (positive left)"),
        Var("ext_force_y", "N", "lateral force the passenger puts on the seat, vehicle axes"),
        Var("ext_force_z", "N", "vertical force the passenger puts on the seat, vehicle axes"),
        Var("ext_moment_x", "N.m", "roll moment the passenger puts on the seat"),
        Var("ax_cmd", "m/s2", "commanded longitudinal acceleration (0 holds the speed)"),
        Var("roll_moment_cmd", "N.m", "active anti-roll moment on the body about x (both "
            "axles, reacted by the wheels)"),
        Var("road_grade", "rad", "road grade under the car (positive uphill; 0: level)"),
        Var("road_bank", "rad", "road bank under the car (positive right side down; 0: level)"),
        Var("seat_tilt_cmd", "rad", "seat roll relative to the body about the tilt axis "
            "(positive right side down)"),
    )
    OUTPUTS = (*(Var(name, *_OUTPUTS[name]) for name in (*OUTPUT_NAMES, *TILT_OUTPUTS)),
               *(Var(name, *_TILTED_OUTPUTS[name]) for name in TILTED))

    def make_params(self, values: dict[str, float]) -> VehicleParams:
        return VehicleParams(**values).validate()

    def make_model(self, params: VehicleParams) -> TiltingSeatVehicle:
        return TiltingSeatVehicle(params)
