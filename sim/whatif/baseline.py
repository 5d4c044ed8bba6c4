"""The baseline of a what-if: the initial state and joint drive that reproduce a jump.

From a jump's analysis (contract shape: ``t``, ``com``, ``segments.<s>.angle``,
``joints.<j>.moment``, ``phases``, ``metrics``) the baseline takes, at ``t_start`` (default the
start of the take-off contact):

* the **initial state**: segment angles and angular velocities, whole-body CoM position and
  velocity, assembled with closed joints (:func:`sim.simulation.initial_state`);
* the **joint drive**: the analysis's net joint moments as muscle torques (the skating paper's
  "equivalent centre of mass torques", eq 2), plus PD **tracking** of the filmed joint angles so
  that the body follows the film where the torques alone would drift.

Without a film, a **template** (``long_jump``, ``skating_jump``) plays the film's part: a standard
take-off driven by joint-angle programs is simulated once, and the baseline is built from that
simulated jump exactly as from an analysis.  :func:`reproduction` measures how closely a baseline
run follows its source (the issue's tolerances: CoM within 2 cm, joint angles within 3° RMS).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from sim.body import Body, standing_angles
from sim.simulation import AngleTracking, Ground, SimulationResult, TorqueDrive, initial_state, joint_angles

from .engine import Setup, simulate
from .posture import point_paths

#: Natural frequency (Hz) and damping ratio of the tracking of the filmed joint angles: stiff
#: enough to hold the film's shape, soft enough that changed torques change the jump.
TRACKING_HZ = 8.0
TRACKING_DAMPING = 1.0
#: Reproduction tolerances of the issue: CoM path (m) and joint angles (deg RMS).
COM_TOLERANCE_M = 0.02
ANGLE_TOLERANCE_DEG = 3.0
TEMPLATES = ("long_jump", "skating_jump")


class BaselineError(ValueError):
    """An analysis the baseline cannot start from (no such time, missing segments …)."""


@dataclass(frozen=True, eq=False)
class Baseline:
    """A ready-to-vary baseline.

    setup: what the simulator runs.  t_start (s): the start.  takeoff_s: (start, end) of the
    source's take-off contact (s), for ``takeoff_duration_scale``.  stance: the suffix of the
    support leg (``""`` camera side, ``"_far"``); free_leg: the other leg's suffix, or ``None`` for a
    body with one (bilateral) leg.  reference: the source's ``t`` (s), ``com`` (n, 2) m and
    ``joint_angles`` (n, m) rad from ``t_start`` on, for :func:`reproduction`.
    """

    setup: Setup
    t_start: float
    takeoff_s: tuple[float, float]
    stance: str
    free_leg: str | None
    source: str
    reference: Mapping[str, np.ndarray]
    flight_end_s: float | None

    @property
    def body(self) -> Body:
        return self.setup.body


def _series(values, what: str) -> np.ndarray:
    a = np.array([np.nan if v is None else v for v in values], dtype=float)
    ok = np.isfinite(a)
    if ok.sum() < 2:
        raise BaselineError(f"the analysis has too few values of {what} to start a simulation from")
    return a


def _filled(t: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Gaps (NaN) filled by linear interpolation over the finite samples."""
    ok = np.isfinite(a)
    return a if ok.all() else np.interp(t, t[ok], a[ok])


def _phase(analysis: Mapping, name: str) -> Mapping | None:
    return next((p for p in analysis.get("phases") or [] if p.get("name") == name), None)


def stance_suffix(body: Body, angles: np.ndarray, com: np.ndarray) -> str:
    """The support leg at one instant: the side whose heel or toe is lowest."""
    if "foot_far" not in body.segment_names:
        return ""
    p = point_paths(body, angles[None, :], com[None, :])
    low = {sfx: min(p["heel" + sfx][0, 1], p["toe" + sfx][0, 1]) for sfx in ("", "_far")}
    return min(low, key=low.get)


def _lowest_contact_point(body: Body, angles: np.ndarray, com: np.ndarray) -> float:
    """Height (m) of the lowest heel or toe at one instant."""
    p = point_paths(body, angles[None, :], com[None, :])
    return min(float(v[0, 1]) for k, v in p.items() if k.startswith(("heel", "toe")))


def from_analysis(body: Body, analysis: Mapping[str, Any], *, t_start: float | None = None,
                  surface: str = "track", tracking_hz: float = TRACKING_HZ, source: str = "jump") -> Baseline:
    """The baseline that starts at ``t_start`` of an analysed jump and is driven by its moments.

    body: the athlete's body of the analysis's model.  surface: ``track`` (μ 0.8) or ``ice`` (μ 0.01).
    Raises BaselineError naming what is missing or out of range.
    """
    try:
        t = np.asarray(analysis["t"], float)
        com_src = analysis["com"]
        segs, joints = analysis["segments"], analysis.get("joints") or {}
    except (KeyError, TypeError) as e:
        raise BaselineError(f"the analysis lacks {e}: it needs t, com and segments") from None
    missing = [s for s in body.segment_names if s not in segs]
    if missing:
        raise BaselineError(f"the analysis has no angles for segment(s) {', '.join(missing)} of {body.model}; "
                            f"analyse the jump with model {body.model}")
    if t.size < 4 or np.any(np.diff(t) <= 0):
        raise BaselineError("the analysis needs at least 4 samples at increasing times")
    takeoff = _phase(analysis, "takeoff")
    if t_start is None:
        t_start = float(takeoff["t_start"]) if takeoff else float(t[0])
    if not (t[0] <= t_start <= t[-3]):
        raise BaselineError(f"t_start = {t_start:g} s is outside the analysed record ({t[0]:g} to {t[-3]:g} s)")
    ang = np.stack([_filled(t, _series(segs[s]["angle"], f"the {s} angle")) for s in body.segment_names], 1)
    ang = np.unwrap(ang, axis=0)
    com = np.stack([_filled(t, _series(com_src[k], f"com.{k}")) for k in ("x", "y")], 1)
    if "vx" in com_src and "vy" in com_src:
        com_vel = np.stack([_filled(t, _series(com_src[k], f"com.{k}")) for k in ("vx", "vy")], 1)
    else:
        com_vel = np.gradient(com, t, axis=0, edge_order=2)
    omega = np.gradient(ang, t, axis=0, edge_order=2)
    for k, name in enumerate(body.segment_names):       # a simulation's result carries them exactly
        if segs[name].get("omega") is not None:
            omega[:, k] = _filled(t, _series(segs[name]["omega"], f"the {name} angular velocity"))

    def at(a: np.ndarray) -> np.ndarray:
        return np.array([np.interp(t_start, t, a[:, k]) for k in range(a.shape[1])])

    state = initial_state(body, at(ang), at(omega), com_position=at(com), com_velocity=at(com_vel), time_s=t_start)
    keep = t >= t_start - 1e-12
    i0 = max(0, int(np.argmax(keep)) - 1)          # one sample before the start: no gap in the drive
    phi = joint_angles(body, ang)
    moments = {}
    for k, j in enumerate(body.joint_names):
        if j in joints and joints[j].get("moment") is not None:
            moments[j] = _filled(t, _series(joints[j]["moment"], f"the {j} moment"))[i0:]
    torque = TorqueDrive(t[i0:], moments) if moments else None
    tracking = AngleTracking(t[i0:], {j: phi[i0:, k] for k, j in enumerate(body.joint_names)},
                             natural_hz=tracking_hz, damping_ratio=TRACKING_DAMPING)
    metrics = analysis.get("metrics") or {}
    ground_y = 0.0
    if takeoff is not None and isinstance(metrics.get("takeoff_com_height_m"), (int, float)) \
            and isinstance(metrics.get("takeoff_time_s"), (int, float)):
        ground_y = float(np.interp(metrics["takeoff_time_s"], t, com[:, 1]) - metrics["takeoff_com_height_m"])
    lowest = _lowest_contact_point(body, at(ang), at(com))
    ground_y = min(ground_y, lowest)   # a film whose foot starts below the estimated floor lowers the floor
    ground = Ground.ice(ground_y) if surface == "ice" else Ground.track(ground_y)
    stance = stance_suffix(body, at(ang), at(com))
    free = None if "foot_far" not in body.segment_names else ("_far" if stance == "" else "")
    to = (float(takeoff["t_start"]), float(takeoff["t_end"])) if takeoff else (t_start, t_start)
    landing = _phase(analysis, "landing")
    sel = t >= t_start - 1e-12
    return Baseline(Setup(body, state, torque, tracking, ground), float(t_start), to, stance, free, source,
                    {"t": t[sel], "com": com[sel], "joint_angles": phi[sel]},
                    float(landing["t_start"]) if landing else None)


def reproduction(baseline: Baseline, run: SimulationResult) -> dict[str, Any]:
    """How closely a run of the baseline follows its source through take-off and flight.

    Returns the CoM path error (max and RMS, m), each joint's angle error (RMS, deg), the
    interval compared (s) and whether the issue's tolerances hold.
    """
    ref = baseline.reference
    t_end = min(run.t[-1], ref["t"][-1], baseline.flight_end_s if baseline.flight_end_s else np.inf)
    sel = ref["t"] <= t_end + 1e-12
    t = ref["t"][sel]
    com = np.stack([np.interp(t, run.t, run.com[:, k]) for k in range(2)], 1)
    err = np.hypot(*(com - ref["com"][sel]).T)
    phi = joint_angles(run.body, run.angles)
    rms = {}
    for k, j in enumerate(run.body.joint_names):
        d = np.interp(t, run.t, phi[:, k]) - ref["joint_angles"][sel, k]
        rms[j] = math.degrees(math.sqrt(float(np.mean(d ** 2))))
    worst = max(rms.values()) if rms else 0.0
    return {"interval_s": [float(t[0]), float(t[-1])], "com_max_error_m": float(err.max()),
            "com_rms_error_m": float(np.sqrt(np.mean(err ** 2))), "joint_angle_rms_deg": rms,
            "worst_joint_angle_rms_deg": worst,
            "within_tolerance": bool(err.max() <= COM_TOLERANCE_M and worst <= ANGLE_TOLERANCE_DEG),
            "tolerance": {"com_m": COM_TOLERANCE_M, "joint_angle_rms_deg": ANGLE_TOLERANCE_DEG}}


# --------------------------------------------------------------------------------------------
# Templates: a standard take-off without a film


def _pose(body: Body, deg: Mapping[str, float], stand: np.ndarray) -> dict[str, float]:
    """Segment angles (rad) from a few named ones (deg); the far side and head follow the near side
    unless named; feet are offset from their standing angle (a foot at its shank's angle − 90° of
    offset holds the ankle at its standing angle)."""
    out = {}
    for i, s in enumerate(body.segments):
        base = s.name.removesuffix("_far")
        key = s.name if s.name in deg else base
        if s.name == "head":
            key = "trunk"
        if base == "foot":
            out[s.name] = stand[i] + math.radians(deg.get(key, 0.0))
        else:
            out[s.name] = math.radians(deg[key])
    return out


#: Long jump touch-down (deg): the support leg planted ahead, trunk upright, free leg trailing.
LONG_JUMP_POSE = {"trunk": 95.0, "thigh": 120.0, "shank": 115.0, "foot": 10.0, "upper_arm": 70.0,
                  "forearm": 120.0, "thigh_far": 60.0, "shank_far": -20.0, "foot_far": -110.0,
                  "upper_arm_far": 120.0, "forearm_far": 150.0}
#: Skating take-off (deg): a deep knee bend on the skating leg, arms back, free leg behind.
SKATING_POSE = {"trunk": 70.0, "thigh": 135.0, "shank": 65.0, "foot": 0.0, "upper_arm": 120.0,
                "forearm": 140.0, "thigh_far": 60.0, "shank_far": -10.0, "foot_far": -100.0,
                "upper_arm_far": 120.0, "forearm_far": 140.0}


@dataclass(frozen=True)
class TemplateSpec:
    """A template take-off: the touch-down pose, CoM velocity (m/s), the support leg's angular
    velocity (rad/s), the joint-angle program (deg at fractions of the take-off time), surface."""

    pose: Mapping[str, float]
    com_velocity: tuple[float, float]
    leg_angular_velocity: float
    takeoff_s: float
    program: Mapping[str, tuple[float, ...]]
    surface: str
    tracking_hz: float


#: Program sample times as fractions of the take-off time; the last one holds into the flight.
PROGRAM_FRACTIONS = (0.0, 0.45, 1.0, 2.2)
TEMPLATE_SPECS = {
    "long_jump": TemplateSpec(LONG_JUMP_POSE, (9.0, -0.3), -6.0, 0.12,
                              {"hip": (None, 5.0, -20.0, -10.0), "knee": (None, -20.0, -3.0, -20.0),
                               "ankle": (None, 10.0, -30.0, 0.0), "shoulder": (None, 20.0, 60.0, 60.0),
                               "elbow": (None, 60.0, 40.0, 40.0), "hip_far": (None, 40.0, 80.0, 60.0),
                               "knee_far": (None, -90.0, -70.0, -40.0), "shoulder_far": (None, -20.0, -40.0, -30.0),
                               "elbow_far": (None, 30.0, 30.0, 30.0), "ankle_far": (None, 0.0, 0.0, 0.0),
                               "neck": (None, 0.0, 0.0, 0.0)}, "track", 15.0),
    "skating_jump": TemplateSpec(SKATING_POSE, (4.0, 0.0), 0.0, 0.15,
                                 {"hip": (None, 20.0, 0.0, 10.0), "knee": (None, -40.0, -3.0, -10.0),
                                  "ankle": (None, 5.0, -25.0, 0.0), "shoulder": (None, 60.0, 150.0, 150.0),
                                  "elbow": (None, 20.0, 30.0, 30.0), "hip_far": (None, 40.0, 90.0, 60.0),
                                  "knee_far": (None, -100.0, -100.0, -60.0), "shoulder_far": (None, 60.0, 150.0, 150.0),
                                  "elbow_far": (None, 20.0, 30.0, 30.0), "ankle_far": (None, 0.0, 0.0, 0.0),
                                  "neck": (None, 0.0, 0.0, 0.0)}, "ice", 15.0),
}


def template_setup(body: Body, name: str) -> tuple[Setup, TemplateSpec]:
    """The template's own setup: its touch-down state and joint-angle program (no film)."""
    if name not in TEMPLATE_SPECS:
        raise BaselineError(f"unknown template {name!r}; templates: {', '.join(TEMPLATES)}")
    spec = TEMPLATE_SPECS[name]
    stand = standing_angles(body)
    pose = _pose(body, spec.pose, stand)
    w = spec.leg_angular_velocity
    omega = {s: (w if s in ("thigh", "shank") else w / 2) for s in ("thigh", "shank", "foot")}
    state = initial_state(body, pose, omega, com_velocity=spec.com_velocity, clearance_m=0.0)
    phi0 = joint_angles(body, state.angles)
    stand_phi = joint_angles(body, stand)
    t = np.array(PROGRAM_FRACTIONS) * spec.takeoff_s
    program = {}
    for k, j in enumerate(body.joint_names):
        values = spec.program.get(j, spec.program.get(j.removesuffix("_far")))
        deg = [math.degrees(phi0[k])] + [v + (math.degrees(stand_phi[k]) if j.startswith("ankle") else 0.0)
                                         for v in values[1:]]
        program[j] = np.radians(deg)
    tracking = AngleTracking(t, program, natural_hz=spec.tracking_hz)
    ground = Ground.ice() if spec.surface == "ice" else Ground.track()
    return Setup(body, state, None, tracking, ground), spec


#: Sample rate (Hz) of a template's own simulated jump, whatever rate the result has: fine enough
#: that its joint moments carry the take-off's impulse (the baseline then follows it within a few
#: millimetres; at a camera's 500 Hz the brief contact blurs and the error reaches 2-3 cm).
TEMPLATE_FILM_HZ = 2000.0


def from_template(body: Body, name: str, *, duration_s: float,
                  tracking_hz: float = TRACKING_HZ) -> tuple[Baseline, SimulationResult]:
    """The baseline of a template, and the template's own simulated jump (its "film").

    The template is simulated at least 1.2 s, so that its take-off, flight and landing are on
    record, at :data:`TEMPLATE_FILM_HZ`.
    """
    setup, spec = template_setup(body, name)
    film = simulate(setup, duration_s=max(duration_s, 1.2), output_hz=TEMPLATE_FILM_HZ)
    return from_analysis(body, film.to_contract(), t_start=0.0, surface=spec.surface,
                         tracking_hz=tracking_hz, source=f"template {name}"), film
