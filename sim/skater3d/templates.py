"""Take-off states of the skating jumps, the arm drive and the what-if variations.

Jump types (API contract): ``waltz`` (½ rev), ``toe_loop``, ``salchow``, ``loop``, ``flip``, ``lutz``
(1-4 rev) and ``axel`` (1½-4½ rev: the forward take-off adds half a turn).  The simulation covers
the flight: it starts at the instant of take-off with the blades at the ice and ends when a blade is
back on it.

Typical take-off values, and where they come from:

* Flight time T grows with the number of revolutions N, from 0.48 s for a waltz jump to 0.69 s for
  a quad: T = 0.45 s + 0.06 s·N, within the 0.5-0.7 s that triples and quads take; the vertical
  take-off velocity is the ballistic one, v_y = g T / 2 (2.4-3.4 m/s, a CoM rise of 0.28-0.58 m).
* Horizontal CoM velocity 3.5 m/s (an assumed typical glide speed through a jump).
* The arms: out (abducted ~60°, slightly forward) at take-off; pulled in from 0.08 s over 0.12 s to
  a tightness that grows with N (0 for a waltz jump, 0.3 for a single … 1 for a quad); opened again
  over 0.12 s from 0.18 s before the expected landing.
* Angular momentum: the value that turns the body N times in T *if the arms followed their
  schedule exactly* (quasi-static plan): L = 2π N / ∫₀ᵀ (I(s(t))⁻¹)_yy dt, with I(s) the whole-body
  inertia tensor of the posture s.  The dynamic simulation (servo lag, centrifugal loads, coupled
  segments) is then a check of the plan: it lands within a few hundredths of a turn of N.  The
  resulting peak spin rate in the tight position (about 6 rev/s for triples, 6.8 for a triple
  axel and 7.4 for quads, for a 50 kg, 1.60 m skater) is near the 5-7 rev/s reported for them.

Variations (each optional; absent or equal to the default gives the baseline exactly):
``takeoff_vertical_velocity_m_s``, ``takeoff_angular_momentum_scale`` (× the planned L),
``approach_speed_scale`` (× horizontal velocity), ``pull_in_time_s``, ``pull_in_tightness``,
``open_time_s``, ``free_leg_angle_deg`` (the left thigh forward (+) of the body's axis in the air).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from scipy.spatial.transform import Rotation

from . import kernels as K
from .body3d import Body3D, pose, relative_rotations, segment_rotations, whole_body_inertia, world_point
from .integrate import GRAVITY_M_S2, State

JUMP_TYPES = ("waltz", "axel", "toe_loop", "salchow", "loop", "flip", "lutz")
#: (lowest, highest) number of revolutions of each jump type.
ROTATION_RANGE = {"waltz": (0.5, 0.5), "axel": (1.5, 4.5), **{t: (1.0, 4.0) for t in JUMP_TYPES[2:]}}
#: jump types taken off forwards (the others backwards); every jump lands backwards.
FORWARD_TAKEOFF = ("waltz", "axel")

HORIZONTAL_VELOCITY_M_S = 3.5
PULL_IN_TIME_S = 0.08
PULL_IN_DURATION_S = 0.12
OPEN_DURATION_S = 0.12
OPEN_BEFORE_LANDING_S = 0.18


@dataclass(frozen=True)
class Variation:
    """A what-if variation: unit, bounds and meaning (the contract's names)."""

    name: str
    low: float
    high: float
    unit: str
    meaning: str


VARIATIONS: Mapping[str, Variation] = {v.name: v for v in (
    Variation("takeoff_vertical_velocity_m_s", 0.5, 5.0, "m/s", "vertical CoM velocity at take-off"),
    Variation("takeoff_angular_momentum_scale", 0.5, 1.5, "×", "angular momentum at take-off"),
    Variation("approach_speed_scale", 0.5, 1.5, "×", "horizontal CoM velocity at take-off"),
    Variation("pull_in_time_s", 0.0, 2.0, "s", "time after take-off when the arms start to pull in"),
    Variation("pull_in_tightness", 0.0, 1.0, "", "how far the arms pull in (0 arms out … 1 tightest)"),
    Variation("open_time_s", 0.0, 2.0, "s", "time after take-off when the arms start to open"),
    Variation("free_leg_angle_deg", -45.0, 45.0, "°", "free (left) thigh forward of the body's axis"),
)}


#: What-if variations of the 2-D models that the 3-D skater has no counterpart for, with what to
#: use instead.  Its simulation starts at the take-off, so there is no take-off to vary.
PLANAR_ONLY: Mapping[str, str] = {
    "arm_stop_time_s": "the skater's arms follow their schedule (pull_in_time_s, pull_in_tightness, "
                       "open_time_s); to hold them pulled in, set open_time_s to the flight's end",
    "thrust_scale": "the 3-D skater starts in the air; vary takeoff_vertical_velocity_m_s instead",
    "takeoff_posture_deg": "the 3-D skater starts in the air; vary free_leg_angle_deg or use hominoid6/segments12",
    "takeoff_duration_scale": "the 3-D skater starts in the air; use hominoid6 or segments12",
    "timing_shift_s": "the 3-D skater's arms are timed by pull_in_time_s and open_time_s",
}


def flight_time_s(rotations: float) -> float:
    """Typical flight time (s) of a jump of ``rotations`` revolutions: 0.45 + 0.06 N."""
    return 0.45 + 0.06 * rotations


def default_tightness(jump_type: str, rotations: float) -> float:
    """How far the arms pull in by default: 0 for a waltz jump, 0.3 (single) … 1 (quad)."""
    if jump_type == "waltz":
        return 0.0
    return float(min(1.0, 0.3 + 0.7 * (rotations - 1.0) / 3.0))


def defaults(jump_type: str, rotations: float) -> dict[str, float]:
    """The template's value of every variation for a jump."""
    T = flight_time_s(rotations)
    return {"takeoff_vertical_velocity_m_s": 0.5 * GRAVITY_M_S2 * T, "takeoff_angular_momentum_scale": 1.0,
            "approach_speed_scale": 1.0, "pull_in_time_s": PULL_IN_TIME_S,
            "pull_in_tightness": default_tightness(jump_type, rotations),
            "open_time_s": T - OPEN_BEFORE_LANDING_S, "free_leg_angle_deg": 0.0}


def validate_jump(jump_type: str, rotations: float | None) -> float:
    """The number of revolutions of a jump, checked (``None``: the type's lowest)."""
    if jump_type not in JUMP_TYPES:
        raise ValueError(f"jump_type must be one of {', '.join(JUMP_TYPES)}, got {jump_type!r}")
    lo, hi = ROTATION_RANGE[jump_type]
    if rotations is None:
        return lo
    if isinstance(rotations, bool) or not isinstance(rotations, (int, float)) or not math.isfinite(rotations):
        raise ValueError(f"rotations must be a number, got {rotations!r}")
    if not lo - 1e-9 <= rotations <= hi + 1e-9:
        raise ValueError(f"rotations of a {jump_type} must be within {lo:g} to {hi:g}, got {rotations:g}")
    return float(rotations)


def validate_variations(jump_type: str, rotations: float | None,
                        variations: Mapping[str, Any] | None) -> dict[str, float]:
    """Every variation of the jump, the given ones checked and the rest at their defaults.

    Raises ValueError naming the variation and its allowed range for an unknown name, a value that
    is not a number or one out of range, and for arms that open before they pull in.
    """
    rotations = validate_jump(jump_type, rotations)
    out = defaults(jump_type, rotations)
    for name, value in (variations or {}).items():
        v = VARIATIONS.get(name)
        if name in PLANAR_ONLY:
            raise ValueError(f"variation {name!r} is not available for skater3d: {PLANAR_ONLY[name]}")
        if v is None:
            raise ValueError(f"unknown variation {name!r} for skater3d; the variations are "
                             f"{', '.join(VARIATIONS)}")
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"variation {name!r} must be a finite number, got {value!r}")
        if not v.low <= value <= v.high:
            unit = f" {v.unit}" if v.unit else ""
            raise ValueError(f"variation {name!r} = {value:g} is out of range: {v.meaning} must be within "
                             f"{v.low:g} to {v.high:g}{unit}")
        out[name] = float(value)
    if out["open_time_s"] < out["pull_in_time_s"]:
        raise ValueError(f"open_time_s ({out['open_time_s']:g} s) must not be before pull_in_time_s "
                         f"({out['pull_in_time_s']:g} s): the arms open after they pull in")
    return out


def arm_schedule_array(v: Mapping[str, float]) -> np.ndarray:
    """The kernel's arm schedule (t_pull, tau_pull, tightness, t_open, tau_open)."""
    return np.array([v["pull_in_time_s"], PULL_IN_DURATION_S, v["pull_in_tightness"], v["open_time_s"],
                     OPEN_DURATION_S])


def _unit(*v: float) -> np.ndarray:
    a = np.array(v, float)
    return a / np.linalg.norm(a)


def posture_directions(body: Body3D, arms: str, free_leg_angle_deg: float = 0.0) -> dict[str, np.ndarray]:
    """Long-axis directions (trunk coordinates) of the limbs: ``arms`` "open" or "tight".

    Open: upper arms abducted about 60° and 20° forward, elbows slightly bent.  Tight: upper arms
    along the trunk's sides, elbows bent so that the forearms cross in front of the chest.  Legs
    (the air position): straight, adducted so that the ankles meet under the hips; the free (left)
    thigh and shank rotated forward by ``free_leg_angle_deg`` about the hip.
    """
    thigh, shank = body.segments[body.index("thigh_right")], body.segments[body.index("shank_right")]
    hip = thigh.com_ref_m + thigh.axes @ thigh.points_body_m["hip_right"]
    blade = shank.com_ref_m + shank.axes @ shank.points_body_m["blade_right"]
    z_hip, leg_len = abs(hip[2]), hip[1] - blade[1]
    out: dict[str, np.ndarray] = {}
    for side, sgn in (("left", -1.0), ("right", 1.0)):
        if arms == "open":
            out[f"upper_arm_{side}"] = _unit(0.35, -0.45, sgn * 0.82)
            out[f"forearm_{side}"] = _unit(0.55, -0.35, sgn * 0.76)
        else:
            out[f"upper_arm_{side}"] = _unit(0.30, -0.95, sgn * 0.10)
            out[f"forearm_{side}"] = _unit(0.40, 0.45, -sgn * 0.80)
        leg = _unit(0.0, -leg_len, -sgn * z_hip)
        if side == "left" and free_leg_angle_deg:
            leg = Rotation.from_rotvec([0.0, 0.0, math.radians(free_leg_angle_deg)]).apply(leg)
        out[f"thigh_{side}"] = leg
        out[f"shank_{side}"] = leg
    return out


def postures(body: Body3D, free_leg_angle_deg: float = 0.0) -> tuple[list[Rotation], list[Rotation]]:
    """Joint targets (relative orientations) of the arms-out (s = 0) and tightest (s = 1) postures."""
    return tuple(relative_rotations(body, segment_rotations(body, posture_directions(body, arms,
                                                                                      free_leg_angle_deg)))
                 for arms in ("open", "tight"))


def posture_at(q_open: list[Rotation], q_tight: list[Rotation], s: float) -> list[Rotation]:
    """Joint targets at arm parameter s: q_open ⊗ exp(s log(q_open⁻¹ q_tight)) (as the kernel)."""
    return [o * Rotation.from_rotvec(s * (o.inv() * t).as_rotvec()) for o, t in zip(q_open, q_tight)]


def spin_inertia(body: Body3D, q_rel: list[Rotation]) -> float:
    """(I⁻¹)_yy⁻¹ (kg m²): the moment of inertia that relates a vertical L to the vertical spin."""
    q, p = pose(body, q_rel)
    _, inertia = whole_body_inertia(body, q, p)
    return float(1.0 / np.linalg.inv(inertia)[1, 1])


def planned_angular_momentum(body: Body3D, q_open, q_tight, sched: np.ndarray, rotations: float,
                             flight_s: float) -> float:
    """L (kg m²/s) that turns the body ``rotations`` times in ``flight_s`` along the arm schedule.

    Quasi-static: the posture follows s(t) exactly, ω_y(t) = L (I(s(t))⁻¹)_yy, so
    L = 2π N / ∫₀ᵀ (I⁻¹)_yy dt (trapezoid on 1 ms, I(s) interpolated from 21 postures).
    """
    s_grid = np.linspace(0.0, 1.0, 21)
    inv_I = np.array([1.0 / spin_inertia(body, posture_at(q_open, q_tight, s)) for s in s_grid])
    t = np.linspace(0.0, flight_s, max(2, int(flight_s / 1e-3) + 1))
    s_t = np.array([K._arm_schedule(ti, sched)[0] for ti in t])
    return float(2.0 * math.pi * rotations / np.trapezoid(np.interp(s_t, s_grid, inv_I), t))


@dataclass(frozen=True)
class Takeoff:
    """A jump's take-off: the state, the drive targets and the values it was made from."""

    state: State
    q_open: list
    q_tight: list
    sched: np.ndarray
    variations: dict[str, float]
    rotations: float
    angular_momentum_kg_m2_s: float
    velocity_m_s: np.ndarray
    heading_rad: float


def baseline_angular_momentum(body: Body3D, jump_type: str, rotations: float) -> float:
    """The planned take-off angular momentum (kg m²/s) of the baseline jump (no variations).

    Variations do not change it except through ``takeoff_angular_momentum_scale``: the skater takes
    off as in the baseline, and a different posture or timing in the air changes the turns.
    """
    q_open, q_tight = postures(body)
    nominal = defaults(jump_type, rotations)
    return planned_angular_momentum(body, q_open, q_tight, arm_schedule_array(nominal), rotations,
                                    flight_time_s(rotations))


def takeoff(body: Body3D, jump_type: str, rotations: float | None,
            variations: Mapping[str, Any] | None = None, baseline_L: float | None = None) -> Takeoff:
    """The take-off state of a jump: posture arms out, blades on the ice, whole-body spin.

    The body is posed in the arms-out air position, facing the direction of travel (+x) for a
    forward take-off and against it otherwise, its lowest blade on the ice (y = 0) and its CoM above
    the origin.  It moves with the CoM velocity (v_x, v_y, 0) and rotates rigidly with ω = I⁻¹ L,
    L = (0, L_y, 0) vertical, so that every segment has v = V + ω × (p - P) and L_i = I_i ω.
    L_y is the baseline's planned value (``baseline_L`` if given, else
    :func:`baseline_angular_momentum`) × ``takeoff_angular_momentum_scale``.
    """
    rotations = validate_jump(jump_type, rotations)
    v = validate_variations(jump_type, rotations, variations)
    q_open, q_tight = postures(body, v["free_leg_angle_deg"])
    sched = arm_schedule_array(v)
    if baseline_L is None:
        baseline_L = baseline_angular_momentum(body, jump_type, rotations)
    L_y = baseline_L * v["takeoff_angular_momentum_scale"]
    heading = 0.0 if jump_type in FORWARD_TAKEOFF else math.pi
    root = Rotation.from_rotvec([0.0, heading, 0.0])
    q, p = pose(body, q_open, root, np.zeros(3))
    blades = [world_point(body, q, p, f"shank_{side}", f"blade_{side}") for side in ("left", "right")]
    com, inertia = whole_body_inertia(body, q, p)
    p = p - np.array([com[0], min(b[1] for b in blades), com[2]])
    com = (body.masses[:, None] * p).sum(0) / body.mass_kg
    V = np.array([HORIZONTAL_VELOCITY_M_S * v["approach_speed_scale"], v["takeoff_vertical_velocity_m_s"], 0.0])
    omega = np.linalg.solve(inertia, np.array([0.0, L_y, 0.0]))
    vel = V + np.cross(omega, p - com)
    angm = np.array([qi.apply(s.moments_kg_m2 * qi.inv().apply(omega)) for qi, s in zip(q, body.segments)])
    quat = np.array([np.roll(qi.as_quat(), 1) for qi in q])
    return Takeoff(State(p, vel, quat, angm), q_open, q_tight, sched, v, rotations, float(L_y), V, heading)
