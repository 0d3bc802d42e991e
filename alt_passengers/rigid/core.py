r"""Physics core of the rigid passenger: the head moves with the seat (no body dynamics).

Knows nothing about FMI (see docs/architecture.md for the contract). The baseline that shows
what the 12-DOF passenger's body adds.

Model
-----
The passenger is one rigid body fixed to the vehicle body at the seat point: mass ``mass``,
centre of mass at ``cg_height`` above the seat point, roll inertia ``roll_inertia`` about its
centre of mass; the head (the vestibular organs) sits at ``head_height`` above the seat point.
Axes are the vehicle body axes (ISO 8855: x forward, y left, z up, roll positive right side
down); the head axes coincide with them.

The seat's specific force in body axes (gravity tilts with the body roll phi and pitch
theta; ``passenger_fmu.seat_motion``) is

    f_seat = (seat_ax - g sin(theta), seat_ay + g cos(theta) sin(phi),
              seat_az + g cos(theta) cos(phi)).

A point at height z above the seat point adds the tangential acceleration of the roll and
pitch accelerations, alpha x r = (pitch_acc z, -roll_acc z, 0), and in x the centripetal
term roll_rate yaw_rate z of omega x (omega x r). The other centripetal terms, (0,
pitch_rate yaw_rate z, -(roll_rate^2 + pitch_rate^2) z), about 0.01 m/s^2 here, are dropped,
as in the 12-DOF passenger, so the two models differ only by the body dynamics. Hence

    head_f = (f_x + pitch_acc head_height + roll_rate yaw_rate head_height,
              f_y - roll_acc head_height, f_z),
    head_w = (roll_rate, pitch_rate, yaw_rate),  head_roll = phi,  head_pitch = theta,
    head_roll_rel = 0,  head_y_rel = 0.

Seat reactions (what the passenger exerts on the seat, body axes, moment about the seat
point): with the specific force at the centre of mass f_cg = (., f_y - roll_acc z_cg, f_z),

    seat_force_y = -m f_cg_y,   seat_force_z = -m f_z   (-m g at rest),
    seat_moment_x = m z_cg f_cg_y - I_cg roll_acc.

The model has no state: ``step`` returns the empty state, any step size is exact.

Shared with the passengers whose body is this rigid passenger (``alt_passengers.headroll``,
``alt_passengers.driver``): the port names and units, the body parameters (:class:`RigidParams`,
which their parameter classes extend), the body-axes head force and seat reactions
(:func:`body_terms`), the outputs of a head rolled (and pitched) about its centre
(:func:`rolled_head_outputs`). The module-level functions of the contract come from
:func:`passenger_fmu.core.contract_functions`, as for every passenger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from passenger_fmu.core import contract_functions
from passenger_fmu.seat_motion import (
    SEAT_PORT,
    U_PITCH,
    U_PITCH_RATE,
    U_ROLL,
    U_ROLL_ACC,
    U_ROLL_RATE,
    U_YAW_RATE,
    fore_aft_transfer,
    head_axes,
    seat_specific_force,
)

Array = NDArray[np.float64]

INPUT_NAMES: tuple[str, ...] = SEAT_PORT
"""Seat port (all declared; seat_vy and seat_vz are not used)."""

OUTPUT_NAMES: tuple[str, ...] = (
    "head_fx", "head_fy", "head_fz", "head_wx", "head_wy", "head_wz",
    "head_roll", "head_pitch", "head_roll_rel", "head_y_rel",
    "seat_force_y", "seat_force_z", "seat_moment_x",
)
"""Head port and seat reactions."""

OUTPUT_UNITS: dict[str, str] = {
    "head_fx": "m/s2", "head_fy": "m/s2", "head_fz": "m/s2",
    "head_wx": "rad/s", "head_wy": "rad/s", "head_wz": "rad/s",
    "head_roll": "rad", "head_pitch": "rad", "head_roll_rel": "rad", "head_y_rel": "m",
    "seat_force_y": "N", "seat_force_z": "N", "seat_moment_x": "N.m",
}

STATE_NAMES: tuple[str, ...] = ()
"""No state: the passenger is rigid."""

ParamsT = TypeVar("ParamsT", bound="RigidParams")


def parameter(default: float, unit: str, doc: str) -> Any:
    """A parameter field: default, SI unit and description (the FMU variable's)."""
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True)
class RigidParams:
    """Parameters of the rigid passenger (SI units).

    Defaults: the 12-DOF passenger's default occupant (75 kg, the four seated modules)
    lumped into one rigid body, computed by ``alt_passengers.rigid.defaults_from_12dof`` and
    checked by tests/test_passengers_alt.py.

    A passenger built on this body extends it: its own fields in a frozen dataclass listed
    after this one among the bases (``class XParams(RigidParams, _XFields)``: dataclass fields
    follow the bases in reverse, so its own come first and the FMU parameters keep their
    order), its positive fields ahead of the body's in ``POSITIVE``, its other checks in
    ``check_model``.
    """

    POSITIVE: ClassVar[tuple[str, ...]] = ("mass", "gravity")
    """Fields that must be > 0, checked in this order."""
    NON_NEGATIVE: ClassVar[tuple[str, ...]] = ("cg_height", "roll_inertia", "head_height")
    """Fields that must be >= 0, checked after ``POSITIVE``."""

    mass: float = parameter(55.83, "kg", "mass the seat carries (12-DOF default supported mass)")
    cg_height: float = parameter(0.3817468296614724, "m",
                                 "centre-of-mass height above the seat point (12-DOF default)")
    roll_inertia: float = parameter(
        3.8942044364128052, "kg.m2",
        "roll moment of inertia about the centre of mass (12-DOF default)")
    head_height: float = parameter(
        0.80475, "m", "head (vestibular) height above the seat point (12-DOF head centre)")
    gravity: float = parameter(9.81, "m/s2", "magnitude of gravity")

    def validate(self: ParamsT) -> ParamsT:
        """Return self; raise ValueError naming the first unphysical field."""
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"{f.name}={value!r} must be a finite number "
                                 f"({f.metadata['unit']})")
        for name in self.POSITIVE:
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0 "
                                 f"({self.unit(name)})")
        for name in self.NON_NEGATIVE:
            if getattr(self, name) < 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0 "
                                 f"({self.unit(name)})")
        self.check_model()
        return self

    def check_model(self) -> None:
        """The checks of a passenger built on this body, after those of the fields' signs."""

    def unit(self, name: str) -> str:
        return next(f.metadata["unit"] for f in fields(self) if f.name == name)


def body_terms(u: ArrayLike, p: RigidParams) -> tuple[float, ...]:
    """(f_bx, f_by, f_bz, seat_force_y, seat_force_z, seat_moment_x): the specific force at the
    head height in body axes and the seat reactions of the rigid body."""
    fx, fy, fz = seat_specific_force(u, p.gravity)
    alpha = float(u[U_ROLL_ACC])
    f_cg_y = fy - alpha * p.cg_height
    return (fx + fore_aft_transfer(u, p.head_height), fy - alpha * p.head_height, fz,
            -p.mass * f_cg_y, -p.mass * fz, p.mass * p.cg_height * f_cg_y - p.roll_inertia * alpha)


def body_rates(u: ArrayLike) -> tuple[float, float, float]:
    """The body's angular velocity in body axes: (roll_rate, pitch_rate, yaw_rate), rad/s."""
    return float(u[U_ROLL_RATE]), float(u[U_PITCH_RATE]), float(u[U_YAW_RATE])


def rolled_head_outputs(u: ArrayLike, p: RigidParams, theta: float, theta_dot: float,
                        beta: float = 0.0, beta_dot: float = 0.0) -> Array:
    """Outputs (order of OUTPUT_NAMES) of the rigid passenger whose head rolls about its own
    centre by ``theta`` relative to the body at the rate ``theta_dot`` (and pitches by ``beta``
    at ``beta_dot``, nose down positive): head axes are body axes pitched by beta, then rolled
    by theta; head_y_rel = 0, the seat reactions are the rigid body's."""
    fx, fby, fz, *reactions = body_terms(u, p)
    return np.array([
        *head_axes((fx, fby, fz), body_rates(u), theta, theta_dot, beta, beta_dot),
        float(u[U_ROLL]) + theta, float(u[U_PITCH]) + beta, theta, 0.0,
        *reactions,
    ])


class RigidModel:
    """The rigid passenger for one validated parameter set."""

    def __init__(self, p: RigidParams) -> None:
        self.params = p.validate()

    def initial_state(self) -> Array:
        return np.zeros(0)

    def derivatives(self, x: ArrayLike, u: ArrayLike) -> Array:
        return np.zeros(0)

    def step(self, x: ArrayLike, u0: ArrayLike, u1: ArrayLike, h: float) -> Array:
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f"passenger step size h={h!r} s must be finite and > 0")
        return np.zeros(0)

    def outputs(self, x: ArrayLike, u: ArrayLike) -> Array:
        u = np.asarray(u, dtype=float)
        fx, fby, fz, *reactions = body_terms(u, self.params)
        return np.array([
            fx, fby, fz, *body_rates(u),
            float(u[U_ROLL]), float(u[U_PITCH]), 0.0, 0.0,
            *reactions,
        ])


# -- module-level functions of the contract (docs/architecture.md) -----------------------
model_for, initial_state, derivatives, outputs, step = contract_functions(RigidModel)


def defaults_from_12dof() -> dict[str, float]:
    """The lumped rigid body of the 12-DOF default passenger (needs ``passenger_fmu``)."""
    from passenger_fmu import default_params, model_for

    q = default_params()
    z = model_for(q).matrices.centres
    m = np.array(q.module_masses)
    total = float(m.sum())
    zcg = float((m * z).sum() / total)
    inertia = float((np.array(q.roll_inertias) + m * (z - zcg) ** 2).sum())
    return {"mass": total, "cg_height": zcg, "roll_inertia": inertia,
            "head_height": float(z[-1]), "gravity": float(q.gravity)}
