"""Parameters of the four-wheel vehicle model (mid-size sedan).

All values are SI. Every field states its unit and where its default comes from; "chosen" means
the value is not taken from a data sheet but picked to meet a stated target (roll gradient, ride
frequency, damping ratio), with the calculation given next to it so it can be redone.

Vehicle data: CarSim "D-Class Sedan" as quoted in docs/vehicle.md.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any

__all__ = ["VehicleParams"]


@dataclass(frozen=True)
class VehicleParams:
    """Parameters of :mod:`vehicle_fmu.dynamics` (SI units, angles in rad).

    ``initial_speed``, ``mu``, ``seat_x``, ``seat_y`` and ``seat_z`` are the FMU parameter
    names of the vehicle role (docs/fmus.md); ``speed`` is the output of the same name.
    """

    # --- operating point -----------------------------------------------------------------
    initial_speed: float = 50.0 / 3.6
    """m/s. Forward speed U at t = 0, held constant without a longitudinal command. Default
    50 km/h, the base case of the seed's Table 1."""

    mu: float = 0.9
    """-. Tyre-road friction coefficient at zero slip velocity (Dugoff's mu0). 0.9 is the upper
    end of the 0.8-0.9 peak range for dry asphalt/concrete (Wong, Theory of Ground Vehicles,
    Table 1.3)."""

    # --- seat point relative to the CG, vehicle axes (x forward, y left, z up) ---------------
    seat_x: float = 0.1
    """m. Seat reference point ahead of the CG. Assumption: in a front-engined sedan the front
    seats' hip points lie within a few decimetres of the CG longitudinally; 0.1 m is a nominal
    value. Its only effect is the yaw-acceleration term seat_x * yaw_acc in seat_ay."""

    seat_y: float = -0.37
    """m. Seat lateral offset, y positive to the left. -0.37 m is the right-hand front passenger
    seat of a left-hand-drive car: the seat centre-line of a D-class car lies about 0.35-0.40 m
    from the car's centre-line (about a quarter of the ~1.5 m cabin width)."""

    seat_z: float = 0.0
    """m. Seat-cushion height above the CG. A sedan's front-seat hip point is about 0.5-0.6 m
    above the ground, i.e. at the height of the CG (h_cg = 0.54 m), hence 0."""

    tilt_axis_height: float = 0.0
    """m. Height of a tilting seat's roll axis (parallel to x) above the seat point; the seat
    tilts about it by the input seat_tilt_cmd (vehicle_fmu.seat.tilted_seat_port). 0 puts the
    axis through the seat point: the seat turns about the passenger's hip point (a cradle under
    the cushion) and the point itself does not move, the geometry the tilting-seat results of
    docs/controllers.md were computed with. > 0 is a pendulum seat (the seat point swings out
    by tilt_axis_height sin(tilt), the tilt adds tangential and centripetal acceleration),
    < 0 a seat pivoted below the cushion. No effect while the seat is not tilted."""

    # --- masses and inertias ----------------------------------------------------------------
    m_total: float = 1530.0
    """kg. Total vehicle mass m_T (CarSim D-Class Sedan)."""

    m_sprung: float = 1370.0
    """kg. Sprung mass m_s (CarSim D-Class Sedan). The unsprung rest, 160 kg, is split between
    the axles in the ratio of the static axle loads so that it shares the CG's x position."""

    j_z: float = 4192.0
    """kg m^2. Yaw moment of inertia of the whole vehicle about the CG (CarSim D-Class Sedan)."""

    j_x: float = 606.1
    """kg m^2. Roll moment of inertia of the sprung mass about a longitudinal axis through its
    own CG (CarSim D-Class Sedan)."""

    # --- geometry ---------------------------------------------------------------------------
    a: float = 1.11
    """m. CG to front axle (CarSim D-Class Sedan)."""

    b: float = 1.67
    """m. CG to rear axle (CarSim D-Class Sedan)."""

    track: float = 1.55
    """m. Track width, front and rear (CarSim D-Class Sedan). The corners sit at +-track/2."""

    h_cg: float = 0.54
    """m. Height of the (sprung-mass) CG above the ground (CarSim D-Class Sedan)."""

    h_rc: float = 0.10
    """m. Height of the roll axis above the ground, one value for both axles as in the seed.
    Chosen: typical sedan roll centres are ~0.05-0.10 m (MacPherson front) and ~0.10-0.15 m
    (multi-link rear). Gives the roll arm h_cg - h_rc = 0.44 m."""

    wheel_radius: float = 0.33
    """m. Wheel radius (CarSim D-Class Sedan); used as the height of the unsprung masses' CG,
    which enters the lateral load transfer."""

    # --- tyres (Dugoff) ---------------------------------------------------------------------
    c_f: float = 80_000.0
    """N/rad. Cornering stiffness of one front tyre (Rajamani, Vehicle Dynamics and Control,
    example values: 80 kN/rad per tyre)."""

    c_r: float = 90_000.0
    """N/rad. Cornering stiffness of one rear tyre. Chosen 12.5 % above the front to stand for
    the front axle's steering compliance; with c_r * b > c_f * a the car understeers mildly
    (K_us ~ 1.3 deg/g, characteristic speed ~ 125 km/h)."""

    c_x: float = 100_000.0
    """N (per unit slip). Longitudinal slip stiffness of one tyre, the usual order for a
    passenger-car tyre (~20 x its 4.5 kN static load). It enters Dugoff's formula but has no
    effect in the vehicle model, which imposes the longitudinal forces of the drive and brakes
    (quasi-static wheel slip) instead of integrating wheel spin; it is kept for Dugoff's full
    combined-slip law in :func:`vehicle_fmu.dugoff.tyre_forces`."""

    a_s: float = 0.0115
    """s/m. Dugoff friction reduction with slip velocity, mu = mu0 (1 - a_s V_s)
    (docs/vehicle.md, after Dugoff, Fancher & Segel 1970)."""

    # --- suspension, rates at the wheel (per corner) ------------------------------------------
    k_susp_f: float = 23_400.0
    """N/m. Front wheel rate. Chosen for a 1.20 Hz front ride frequency on the 411.5 kg front
    corner sprung mass: 411.5 * (2 pi 1.20)^2 = 23.4 kN/m (comfort sedans: 1.0-1.5 Hz)."""

    k_susp_r: float = 19_700.0
    """N/m. Rear wheel rate. Chosen for a 1.35 Hz rear ride frequency (rear ~10 % above front,
    the usual flat-ride practice) on the 273.5 kg rear corner sprung mass: 19.7 kN/m."""

    c_susp_f: float = 2_800.0
    """N s/m. Front damper rate at the wheel. Chosen for a corner damping ratio of
    0.45 = 2800 / (2 sqrt(23400 * 411.5)); gives the heave and roll modes zeta ~0.4-0.45."""

    c_susp_r: float = 2_100.0
    """N s/m. Rear damper rate at the wheel, corner damping ratio 0.45 as at the front."""

    k_arb_f: float = 15_000.0
    """N m/rad. Front anti-roll bar stiffness (roll moment per roll angle). Chosen with the rear
    bar so that the total roll stiffness, springs (k_f + k_r) track^2 / 2 = 51.8 kN m/rad plus
    bars 22 kN m/rad = 73.8 kN m/rad, gives a roll gradient of 5.0 deg/g:
    m_s g (h_cg - h_rc) / (K_phi - m_s g (h_cg - h_rc)) = 0.0871 rad/g. Front share of the roll
    stiffness 58 %, close to the 60 % front weight share, as usual for a front-heavy sedan."""

    k_arb_r: float = 7_000.0
    """N m/rad. Rear anti-roll bar stiffness (see k_arb_f)."""

    # --- pitch -------------------------------------------------------------------------------
    j_y: float = 3980.0
    """kg m^2. Pitch moment of inertia of the sprung mass about a lateral axis through its own
    CG. Assumption: the data set gives none; for sedans the pitch inertia is close to the yaw
    inertia (about 0.9-1.0 of it in measured passenger-car inertia sets), so 0.95 j_z."""

    h_pc: float = 0.22
    """m. Height of the pitch axis above the ground: where the tyres' longitudinal forces reach
    the sprung mass through the suspension linkage, the side-view counterpart of h_rc. It
    stands for the anti-dive/anti-squat geometry (h_pc / h_cg = 41 %, within the 20-50 % usual
    for sedans, Gillespie 1992 ch. 8). Chosen so that the pitch gradient in steady braking is
    1.5 deg/g, the middle of the typical 1-2 deg/g; with h_pc = 0 (no anti-dive) it would be
    2.6 deg/g."""

    # --- longitudinal: road loads and actuators -----------------------------------------------
    drag_area: float = 0.65
    """m^2. Aerodynamic drag area C_d A; a D-class sedan has 0.6-0.7 m^2 (C_d ~0.28-0.30 on a
    frontal area of ~2.2-2.3 m^2; Gillespie 1992, ch. 4)."""

    air_density: float = 1.2
    """kg/m^3. Air density at sea level and about 20 deg C."""

    f_roll: float = 0.012
    """-. Rolling-resistance coefficient, F = f_roll m g; passenger-car tyres on asphalt are
    0.010-0.015 (Gillespie 1992, ch. 4)."""

    tau_ax: float = 0.2
    """s. First-order lag between the commanded longitudinal acceleration ax_cmd and the
    acceleration the drive and brake actuators ask of the tyres. Brake pressure builds up in
    ~0.1-0.2 s and a powertrain answers in ~0.2-0.5 s; 0.2 s is a typical single value for a
    car's longitudinal actuators in ACC studies (Rajamani 2012, ch. 5)."""

    drive_power: float = 150_000.0
    """W. Largest drive power at the wheels; bounds the drive force by drive_power / U. A
    mid-range D-class sedan engine (~150 kW); it only matters in hard acceleration."""

    drive_front_share: float = 0.0
    """-. Share of the drive force on the front axle (0 rear-wheel drive, 1 front-wheel
    drive). Chosen 0: with the drive on the unsteered axle the speed-hold force adds no lateral
    or yaw component, so the constant-speed cases keep the lateral motion of the seed's model.
    Braking is shared in proportion to the normal loads (electronic brake-force distribution:
    every wheel uses the same share of its grip)."""

    road_load_feedforward: float = 1.0
    """-. 1: the longitudinal controller adds the road loads (drag, rolling resistance, the
    steered tyres' drag, -m V r) to the drive/brake force, so ax_cmd is the car's longitudinal
    acceleration as long as the tyres can give it and ax_cmd = 0 holds the speed (speed hold,
    the seed's constant-speed cases). 0: the wheel force is m_total ax_cmd alone (coast-down
    with ax_cmd = 0). Values are 0 or 1."""

    speed_hold_at_cg: float = 1.0
    """-. With road_load_feedforward = 1: 1 balances the road loads by an ideal force at the
    CG (the seed's constant-speed assumption: an implied drive force that no tyre carries), so
    only m_total ax_cmd passes through the tyres; 0 sends the whole drive/brake force through
    the tyres (the drive then uses some of the driven tyres' grip even at constant speed,
    which moves the seed's saturated cases by up to 2 %). Values are 0 or 1."""

    u_low: float = 1.0
    """m/s. Below this speed the tyres' lateral forces fade linearly to zero at standstill and
    the slip angles use u_low in their quotient: slip angles are undefined at rest, and a
    stopped car must not be pushed sideways by a steered wheel. 1 m/s keeps the fastest tyre
    mode at 0.25 of its rate at 50 km/h x 14."""

    # --- environment ------------------------------------------------------------------------
    gravity: float = 9.81
    """m/s^2. Gravitational acceleration."""

    # ------------------------------------------------------------------------------------------
    @property
    def wheelbase(self) -> float:
        """m. a + b."""
        return self.a + self.b

    @property
    def m_unsprung(self) -> float:
        """kg. m_total - m_sprung."""
        return self.m_total - self.m_sprung

    @property
    def roll_arm(self) -> float:
        """m. Height of the sprung CG above the roll axis, h_cg - h_rc."""
        return self.h_cg - self.h_rc

    @property
    def pitch_arm(self) -> float:
        """m. Height of the sprung CG above the pitch axis, h_cg - h_pc."""
        return self.h_cg - self.h_pc

    @property
    def pitch_stiffness(self) -> float:
        """N m/rad. Pitch stiffness of the four wheel rates about the CG (heave held)."""
        return 2.0 * (self.k_susp_f * self.a**2 + self.k_susp_r * self.b**2)

    @property
    def roll_stiffness(self) -> float:
        """N m/rad. Total roll stiffness of springs and anti-roll bars."""
        return (self.k_susp_f + self.k_susp_r) * self.track**2 / 2.0 + self.k_arb_f + self.k_arb_r

    @property
    def roll_damping(self) -> float:
        """N m s/rad. Total roll damping of the dampers."""
        return (self.c_susp_f + self.c_susp_r) * self.track**2 / 2.0

    @property
    def heave_stiffness(self) -> float:
        """N/m. Total vertical stiffness of the four wheel rates."""
        return 2.0 * (self.k_susp_f + self.k_susp_r)

    def validate(self) -> VehicleParams:
        """Raise ``ValueError`` naming the offending field and the fix; return ``self``."""
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(
                    f"VehicleParams.{f.name} = {value!r}: must be a real number (SI units)"
                )
            if not math.isfinite(value):
                raise ValueError(f"VehicleParams.{f.name} = {value!r}: must be finite")
        for name in _POSITIVE:
            value = getattr(self, name)
            if value <= 0.0:
                raise ValueError(
                    f"VehicleParams.{name} = {value!r}: must be > 0 ({_POSITIVE[name]})"
                )
        for name in _NON_NEGATIVE:
            value = getattr(self, name)
            if value < 0.0:
                raise ValueError(
                    f"VehicleParams.{name} = {value!r}: must be >= 0 ({_NON_NEGATIVE[name]})"
                )
        for name, (lo, hi, what) in _PLAUSIBLE.items():
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ValueError(f"VehicleParams.{name} = {value!r} is outside {lo:g} to {hi:g} "
                                 f"({what}); no road vehicle has it: check the unit")
        if not 1.0 <= self.a + self.b <= 6.0:
            raise ValueError(f"VehicleParams.a + b = {self.a + self.b!r} m is not a wheelbase "
                             "(1 to 6 m, a city car to a long van); check a and b")
        if self.m_sprung > self.m_total:
            raise ValueError(
                f"VehicleParams.m_sprung = {self.m_sprung!r} exceeds m_total = {self.m_total!r}: "
                "the sprung mass is part of the total mass; lower m_sprung or raise m_total"
            )
        if not 0.0 <= self.drive_front_share <= 1.0:
            raise ValueError(
                f"VehicleParams.drive_front_share = {self.drive_front_share!r}: must be in "
                "[0, 1] (0 rear-wheel drive, 1 front-wheel drive)"
            )
        if self.road_load_feedforward not in (0.0, 1.0):
            raise ValueError(
                f"VehicleParams.road_load_feedforward = {self.road_load_feedforward!r}: must be "
                "1 (ax_cmd is the net acceleration, speed hold at 0) or 0 (ax_cmd is the wheel "
                "force per unit mass)"
            )
        if self.speed_hold_at_cg not in (0.0, 1.0):
            raise ValueError(
                f"VehicleParams.speed_hold_at_cg = {self.speed_hold_at_cg!r}: must be 1 (road "
                "loads balanced at the CG) or 0 (through the tyres)"
            )
        if self.h_pc > self.h_cg:
            raise ValueError(
                f"VehicleParams.h_pc = {self.h_pc!r} is above h_cg = {self.h_cg!r}: the model "
                "assumes the sprung CG above (or on) the pitch axis; lower h_pc"
            )
        if self.h_rc > self.h_cg:
            raise ValueError(
                f"VehicleParams.h_rc = {self.h_rc!r} is above h_cg = {self.h_cg!r}: the model "
                "assumes the sprung CG above (or on) the roll axis; lower h_rc"
            )
        gravity_moment = self.m_sprung * self.gravity * self.roll_arm
        if self.roll_stiffness <= gravity_moment:
            raise ValueError(
                f"roll stiffness {self.roll_stiffness:.0f} N m/rad (k_susp_f, k_susp_r, k_arb_f, "
                f"k_arb_r, track) does not exceed the gravity moment m_sprung*gravity*(h_cg-h_rc)"
                f" = {gravity_moment:.0f} N m/rad: the body would roll over under its own "
                "weight; stiffen the suspension or anti-roll bars or lower h_cg - h_rc"
            )
        return self

    def replace(self, **changes: Any) -> VehicleParams:
        """Return a validated copy with ``changes`` applied (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes).validate()


#: Ranges outside which a value describes no road vehicle (a typo or a unit mistake: km/h for
#: m/s, g for m/s^2, mm for m). Generous: a microcar to a heavy van, ice to racing slicks.
_PLAUSIBLE: dict[str, tuple[float, float, str]] = {
    "m_total": (200.0, 10_000.0, "total mass in kg, a microcar to a heavy van"),
    "initial_speed": (0.0, 100.0, "start speed in m/s, 360 km/h at most"),
    "mu": (0.02, 2.0, "road friction: ice about 0.1, dry asphalt 0.9, racing slicks 1.8"),
    "track": (0.8, 3.0, "track width in m"),
    "h_cg": (0.1, 2.5, "centre of gravity height in m"),
    "wheel_radius": (0.15, 0.8, "wheel radius in m"),
    "gravity": (9.7, 9.9, "gravity in m/s^2 on the Earth's surface, 9.78 to 9.83"),
    "air_density": (0.5, 1.5, "air density in kg/m^3, sea level 1.2"),
    "drive_power": (1.0, 2.0e6, "drive power at the wheels in W"),
}

# Fields that must be strictly positive, with the hint printed on failure.
_POSITIVE: dict[str, str] = {
    "j_y": "pitch inertia of the sprung mass in kg m^2",
    "air_density": "air density in kg/m^3",
    "tau_ax": "longitudinal actuator lag in s",
    "drive_power": "largest drive power at the wheels in W",
    "u_low": "low-speed tyre fade speed in m/s",
    "mu": "give the road friction coefficient, e.g. 0.9 dry asphalt, 0.5 wet, 0.1 ice",
    "m_total": "total vehicle mass in kg",
    "m_sprung": "sprung mass in kg",
    "j_z": "yaw inertia in kg m^2",
    "j_x": "roll inertia of the sprung mass in kg m^2",
    "a": "CG-to-front-axle distance in m",
    "b": "CG-to-rear-axle distance in m",
    "track": "track width in m",
    "h_cg": "CG height above the ground in m",
    "wheel_radius": "wheel radius in m",
    "c_f": "front tyre cornering stiffness in N/rad",
    "c_r": "rear tyre cornering stiffness in N/rad",
    "c_x": "tyre longitudinal stiffness in N per unit slip",
    "k_susp_f": "front wheel rate in N/m; the heave mode needs springs",
    "k_susp_r": "rear wheel rate in N/m; the heave mode needs springs",
    "gravity": "gravitational acceleration in m/s^2",
}

# Fields for which zero is legal (no effect) but a negative value is not.
_NON_NEGATIVE: dict[str, str] = {
    "initial_speed": "the forward speed at t = 0 in m/s (0: the car starts at rest)",
    "a_s": "friction reduction per slip velocity in s/m; 0 switches it off",
    "h_pc": "pitch-axis height above the ground in m; 0 means no anti-dive/anti-squat",
    "drag_area": "drag area C_d A in m^2; 0 switches drag off",
    "f_roll": "rolling-resistance coefficient; 0 switches it off",
    "c_susp_f": "front damper rate in N s/m; 0 means undamped",
    "c_susp_r": "rear damper rate in N s/m; 0 means undamped",
    "k_arb_f": "front anti-roll bar stiffness in N m/rad; 0 means no bar",
    "k_arb_r": "rear anti-roll bar stiffness in N m/rad; 0 means no bar",
}
