"""Take-off and flight figures of a jump, under the names of the API contract.

One function, :func:`jump_metrics`, serves both the analysis of a filmed jump and the simulator,
so that a simulated and a filmed jump compare field by field.  The phase metrics
(:func:`takeoff_peak_ground_reaction_bw`, :func:`landing_peak_ground_reaction_bw`,
:func:`takeoff_peak_joint_moment_nm_per_kg`, :func:`takeoff_peak_joint_force_bw`,
:func:`takeoff_joint_work_j`) read one phase of a record only, so that a landing's crash never
stands for the take-off's loads; :func:`long_jump_distances` splits the official distance of a
long jump as Hay, Miller & Canterna (1986, J Biomech 19:855) do.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence, SupportsFloat

import numpy as np
import numpy.typing as npt
from numba import njit

from .phases import Phase, jump_phases, phase
from .constants import G


#: Names every metrics dict carries (the contract's minimum).
CONTRACT_METRICS = (
    "takeoff_time_s",
    "takeoff_velocity_x_m_s",
    "takeoff_velocity_y_m_s",
    "takeoff_angle_deg",
    "takeoff_com_height_m",
    "contact_time_s",
    "flight_time_s",
    "jump_height_m",
    "horizontal_distance_m",
    "peak_joint_force_bw",
)


def _num(x: SupportsFloat | None) -> float | None:
    """A JSON-friendly float: ``None`` for NaN/inf/None."""
    if x is None:
        return None
    value = float(x)
    return value if math.isfinite(value) else None


def _peak(values: np.ndarray) -> float | None:
    values = np.asarray(values, dtype=float)
    finite = values[np.isfinite(values)]
    return _num(finite.max()) if finite.size else None


def _in_phase(phases: list[Phase], name: str, n: int) -> slice | None:
    p = phase(phases, name)
    if p is None or p.i_end <= p.i_start:
        return None
    return slice(max(0, p.i_start), min(n, p.i_end))


def _peak_bw_in(phases: list[Phase], name: str, ground_reaction: npt.ArrayLike, body_weight_n: float) -> float | None:
    g = np.asarray(ground_reaction, dtype=float)
    sel = _in_phase(phases, name, g.shape[0])
    if sel is None:
        return None
    peak = _peak(np.hypot(g[sel, 0], g[sel, 1]))
    return None if peak is None else peak / body_weight_n


def takeoff_peak_ground_reaction_bw(
    phases: list[Phase], ground_reaction: npt.ArrayLike, body_weight_n: float
) -> float | None:
    """Peak |ground reaction| (body weights) over the take-off contact; ``None`` without one.

    ground_reaction: (n, 2) ground force on the body (N), one row per sample of ``phases``.
    """
    return _peak_bw_in(phases, "takeoff", ground_reaction, body_weight_n)


def landing_peak_ground_reaction_bw(
    phases: list[Phase], ground_reaction: npt.ArrayLike, body_weight_n: float
) -> float | None:
    """Peak |ground reaction| (body weights) over the landing; ``None`` without one."""
    return _peak_bw_in(phases, "landing", ground_reaction, body_weight_n)


def takeoff_peak_joint_moment_nm_per_kg(
    phases: list[Phase], joint_moments: Mapping[str, np.ndarray], mass_kg: float
) -> dict[str, float | None]:
    """``{joint: max |M| / body mass}`` (N m/kg) over the take-off contact (``None`` per joint
    without a take-off or a known moment there)."""
    out: dict[str, float | None] = {}
    for j, m in joint_moments.items():
        m = np.asarray(m, dtype=float)
        sel = _in_phase(phases, "takeoff", m.shape[0])
        peak = None if sel is None else _peak(np.abs(m[sel]))
        out[j] = None if peak is None else peak / mass_kg
    return out


def takeoff_peak_joint_force_bw(
    phases: list[Phase], joint_forces: Mapping[str, np.ndarray], body_weight_n: float
) -> dict[str, float | None]:
    """``{joint: max |F| / body weight}`` over the take-off contact; joint_forces (n, 2) N."""
    out: dict[str, float | None] = {}
    for j, f in joint_forces.items():
        f = np.asarray(f, dtype=float)
        sel = _in_phase(phases, "takeoff", f.shape[0])
        peak = None if sel is None else _peak(np.hypot(f[sel, 0], f[sel, 1]))
        out[j] = None if peak is None else peak / body_weight_n
    return out


def takeoff_joint_work_j(
    t: npt.ArrayLike,
    phases: list[Phase],
    joint_moments: Mapping[str, np.ndarray],
    joint_angles: Mapping[str, np.ndarray],
) -> dict[str, dict[str, float] | None]:
    """Work of each joint's moment over the take-off contact: ``{joint: {"negative", "positive"}}`` (J).

    The joint power is ``P = M φ̇`` (W), M the moment on the distal segment (N m, counter-clockwise)
    and φ = θ_distal − θ_proximal (rad, its rate by central differences over ``t``); the negative
    work (P < 0: the muscles brake, eccentric) and the positive work (P > 0: they push) are the
    trapezoidal integrals of P's two parts.  ``None`` for a joint whose moment or angle is unknown
    somewhere in the contact, or without a take-off.
    """
    t = np.asarray(t, dtype=float)
    sel = _in_phase(phases, "takeoff", t.size)
    out: dict[str, dict[str, float] | None] = {j: None for j in joint_moments}
    both = [j for j in joint_moments if j in joint_angles]
    if sel is None or sel.stop - sel.start < 2 or not both:
        return out
    negative, positive, known = phase_work_j(
        t,
        sel,
        np.array([np.asarray(joint_moments[j], dtype=float) for j in both]),
        np.array([np.asarray(joint_angles[j], dtype=float) for j in both]),
    )  # every joint at once, a row each
    for r, j in enumerate(both):
        if known[r]:
            out[j] = {"negative": float(negative[r]), "positive": float(positive[r])}
    return out


def phase_work_j(t: np.ndarray, sel: slice, moment: np.ndarray, angle: np.ndarray) -> tuple[np.ndarray, ...]:
    """The negative and positive work (J) of moments over the samples ``sel`` (at least two), and
    whether each is known there (:func:`takeoff_joint_work_j`'s arithmetic, for many at once).

    t: (n,) s; moment (..., n) N m and angle (..., n) rad, the last axis time.  Returns
    ``(negative, positive, known)``, each (...).
    """
    rate = np.gradient(angle, t, axis=-1) if t.size > 1 else np.zeros_like(angle)
    power = moment[..., sel] * rate[..., sel]
    ts = t[sel]
    return (
        np.trapezoid(np.minimum(power, 0.0), ts, axis=-1),
        np.trapezoid(np.maximum(power, 0.0), ts, axis=-1),
        np.isfinite(power).all(axis=-1),
    )


def peaks_until(
    stop: int,
    landing_start: int,
    joint_forces: Mapping[str, np.ndarray],
    joint_moments: Mapping[str, np.ndarray],
    ground_reaction: np.ndarray,
    body_weight_n: float,
) -> dict[str, Any]:
    """The record's load peaks of :func:`jump_metrics` over its first ``stop`` samples only:
    ``peak_joint_force_bw`` ({joint: BW}), ``peak_joint_moment_nm`` ({joint: N m}),
    ``peak_ground_reaction_bw`` (BW), and ``landing_peak_ground_reaction_bw`` over the samples
    ``landing_start:stop``; the same arithmetic, so that ``stop`` at the record's end gives
    jump_metrics' figures.  joint_forces (n, 2) N, joint_moments (n,) N m, ground_reaction (n, 2) N."""
    cut = slice(0, stop)
    forces = {j: _peak(np.hypot(f[cut, 0], f[cut, 1])) for j, f in joint_forces.items()}
    ground = _peak(np.hypot(ground_reaction[cut, 0], ground_reaction[cut, 1]))
    landing = _peak(np.hypot(ground_reaction[landing_start:stop, 0], ground_reaction[landing_start:stop, 1]))
    return {
        "peak_joint_force_bw": {j: None if f is None else f / body_weight_n for j, f in forces.items()},
        "peak_joint_moment_nm": {j: _peak(np.abs(m[cut])) for j, m in joint_moments.items()},
        "peak_ground_reaction_bw": None if ground is None else ground / body_weight_n,
        "landing_peak_ground_reaction_bw": None if landing is None else landing / body_weight_n,
    }


def long_jump_distances(
    takeoff_toe_x_m: float, takeoff_com_x_m: float, touchdown_com_x_m: float, nearest_mark_x_m: float
) -> dict[str, float]:
    """The official distance of a long jump and its three parts (Hay, Miller & Canterna 1986).

    takeoff_toe_x_m: the take-off foot's toe at the instant of take-off (the board's edge for a
    jump from the line; x forward, m).  takeoff_com_x_m, touchdown_com_x_m: the CoM at take-off
    and at the first touch of the landing.  nearest_mark_x_m: the mark in the sand nearest the
    board (a heel, or a hand or the seat falling back).

    ``takeoff_distance_m`` = CoM ahead of the toe at take-off; ``flight_distance_m`` = the CoM's
    travel in the air; ``landing_distance_m`` = the nearest mark relative to the CoM at touch-down
    (negative when the body falls back behind where the CoM landed); ``official_distance_m`` their
    sum, the toe-to-mark distance that is measured.
    """
    takeoff = float(takeoff_com_x_m) - float(takeoff_toe_x_m)
    flight = float(touchdown_com_x_m) - float(takeoff_com_x_m)
    landing = float(nearest_mark_x_m) - float(touchdown_com_x_m)
    return {
        "takeoff_distance_m": takeoff,
        "flight_distance_m": flight,
        "landing_distance_m": landing,
        "official_distance_m": takeoff + flight + landing,
    }


def jump_metrics(
    t: npt.ArrayLike,
    com_pos: npt.ArrayLike,
    com_vel: npt.ArrayLike,
    contact: npt.ArrayLike,
    joint_forces: Mapping[str, np.ndarray],
    body_weight_n: float,
    *,
    ground_y: float = 0.0,
    joint_moments: Mapping[str, np.ndarray] | None = None,
    ground_reaction: np.ndarray | None = None,
    phases: list[Phase] | None = None,
    joint_angles: Mapping[str, np.ndarray] | None = None,
) -> dict[str, Any]:
    """The contract's jump metrics, plus a few more a coach reads.

    Inputs
    ------
    t: (n,) sample times (s).
    com_pos, com_vel: (n, 2) whole-body centre of mass position (m) and velocity (m/s), x forward,
        y up.  NaN where unknown.
    contact: (n,) bool, some part of the body touches the ground.
    joint_forces: joint name -> (n, 2) force (N) at that joint (any sign convention: the magnitude
        is used).
    body_weight_n: body weight (N), for ``peak_joint_force_bw``.
    ground_y: height of the ground (m), for ``takeoff_com_height_m``.
    joint_moments: optional joint name -> (n,) moment (N m) for ``peak_joint_moment_nm``.
    ground_reaction: optional (n, 2) ground force on the body (N) for ``peak_ground_reaction_bw``.
    phases: the phases if already known (else from ``contact`` by :func:`sim.phases.jump_phases`).
    joint_angles: optional joint name -> (n,) angle φ (rad, distal minus proximal segment), for
        ``takeoff_joint_work_j`` (with ``joint_moments``).

    Output (``None`` where the record does not show it)
    ------
    ``takeoff_time_s`` (first sample of flight), ``takeoff_velocity_x_m_s``,
    ``takeoff_velocity_y_m_s``, ``takeoff_angle_deg`` (of the CoM velocity above horizontal),
    ``takeoff_com_height_m`` (above ``ground_y``), ``contact_time_s`` (the take-off contact),
    ``flight_time_s``, ``jump_height_m`` (rise of the CoM above its take-off height),
    ``horizontal_distance_m`` (CoM travel over the flight), ``peak_joint_force_bw``
    ({joint: max |F| / weight}), and ``takeoff_speed_m_s``, ``touchdown_velocity_x_m_s`` (CoM at
    the start of the take-off contact), ``landing_time_s``, ``flight_observed`` (False when the
    record ends in the air: flight time, height and distance are then the ballistic values that
    bring the CoM back to its take-off height), ``contact_observed`` (False when the record starts
    in the take-off contact, so ``contact_time_s`` is a lower bound), ``peak_joint_moment_nm``,
    ``peak_ground_reaction_bw`` (these ``peak_*`` over the whole record, landing included), and by
    phase: ``takeoff_peak_joint_force_bw`` ({joint: BW}), with ``joint_moments``
    ``takeoff_peak_joint_moment_nm_per_kg`` ({joint: N m/kg}) and, with ``joint_angles`` too,
    ``takeoff_joint_work_j`` ({joint: {negative, positive}} J); with ``ground_reaction``
    ``takeoff_peak_ground_reaction_bw`` and ``landing_peak_ground_reaction_bw``.
    """
    t = np.asarray(t, dtype=float)
    com_pos = np.asarray(com_pos, dtype=float)
    com_vel = np.asarray(com_vel, dtype=float)
    contact = np.asarray(contact, dtype=bool)
    _check_shapes(t, com_pos, com_vel, contact, body_weight_n)
    if phases is None:
        phases = jump_phases(t, contact)
    out: dict[str, Any] = {k: None for k in CONTRACT_METRICS}
    out.update(
        takeoff_speed_m_s=None,
        touchdown_velocity_x_m_s=None,
        landing_time_s=None,
        flight_observed=False,
        contact_observed=False,
    )
    out.update(_load_metrics(t, phases, joint_forces, body_weight_n, joint_moments, joint_angles, ground_reaction))
    out.update(_takeoff_and_flight(t, com_pos, com_vel, phases, ground_y))
    return out


def _check_shapes(t: np.ndarray, com_pos: np.ndarray, com_vel: np.ndarray, contact: np.ndarray, weight: float) -> None:
    """Raise ValueError unless the CoM's position and velocity are (n, 2), the contact (n,) and the weight positive."""
    n = t.size
    for name, a in (("com_pos", com_pos), ("com_vel", com_vel)):
        if a.shape != (n, 2):
            raise ValueError(f"{name} must have shape ({n}, 2), got {a.shape}")
    if contact.shape != (n,):
        raise ValueError(f"contact must have shape ({n},), got {contact.shape}")
    if not weight > 0:
        raise ValueError(f"body_weight_n must be positive, got {weight}")


def _load_metrics(
    t: np.ndarray,
    phases: list[Phase],
    joint_forces: Mapping[str, np.ndarray],
    body_weight_n: float,
    joint_moments: Mapping[str, np.ndarray] | None,
    joint_angles: Mapping[str, np.ndarray] | None,
    ground_reaction: np.ndarray | None,
) -> dict[str, Any]:
    """The load metrics of :func:`jump_metrics`: the peaks over the record and by phase, and with
    moments and angles the take-off's joint work (inputs and outputs as there)."""
    peak_bw = {}
    for j, f in joint_forces.items():
        f = np.asarray(f, dtype=float)
        peak = _peak(np.hypot(f[:, 0], f[:, 1]))
        peak_bw[j] = None if peak is None else peak / body_weight_n
    out: dict[str, Any] = {
        "peak_joint_force_bw": peak_bw,
        "takeoff_peak_joint_force_bw": takeoff_peak_joint_force_bw(phases, joint_forces, body_weight_n),
    }
    if joint_moments is not None:
        out["peak_joint_moment_nm"] = {j: _peak(np.abs(np.asarray(m, dtype=float))) for j, m in joint_moments.items()}
        out["takeoff_peak_joint_moment_nm_per_kg"] = takeoff_peak_joint_moment_nm_per_kg(
            phases, joint_moments, body_weight_n / G
        )
        if joint_angles is not None:
            out["takeoff_joint_work_j"] = takeoff_joint_work_j(t, phases, joint_moments, joint_angles)
    if ground_reaction is not None:
        g = np.asarray(ground_reaction, dtype=float)
        peak = _peak(np.hypot(g[:, 0], g[:, 1]))
        out["peak_ground_reaction_bw"] = None if peak is None else peak / body_weight_n
        out["takeoff_peak_ground_reaction_bw"] = takeoff_peak_ground_reaction_bw(phases, g, body_weight_n)
        out["landing_peak_ground_reaction_bw"] = landing_peak_ground_reaction_bw(phases, g, body_weight_n)
    return out


def _takeoff_and_flight(
    t: np.ndarray, com_pos: np.ndarray, com_vel: np.ndarray, phases: list[Phase], ground_y: float
) -> dict[str, Any]:
    """The take-off contact's, the take-off's and the flight's figures of :func:`jump_metrics` that
    the phases show (without a landing the flight is the ballistic one back to the take-off height:
    t = 2 v_y / g, h = v_y² / 2 g)."""
    out: dict[str, Any] = {}
    takeoff, flight, landing = phase(phases, "takeoff"), phase(phases, "flight"), phase(phases, "landing")
    if takeoff is not None:
        out["contact_time_s"] = _num(takeoff.duration_s)
        out["contact_observed"] = takeoff.i_start > 0
        out["touchdown_velocity_x_m_s"] = _num(com_vel[takeoff.i_start, 0])
    if flight is None or takeoff is None:
        return out
    i = flight.i_start
    vx, vy = com_vel[i]
    y0 = com_pos[i, 1]
    out["takeoff_time_s"] = _num(t[i])
    out["takeoff_velocity_x_m_s"] = _num(vx)
    out["takeoff_velocity_y_m_s"] = _num(vy)
    out["takeoff_speed_m_s"] = _num(math.hypot(vx, vy))
    out["takeoff_angle_deg"] = _num(math.degrees(math.atan2(vy, vx)))
    out["takeoff_com_height_m"] = _num(y0 - ground_y)
    if landing is not None:
        out["flight_observed"] = True
        out["landing_time_s"] = _num(landing.t_start)
        out["flight_time_s"] = _num(flight.duration_s)
        out["horizontal_distance_m"] = _num(com_pos[landing.i_start, 0] - com_pos[i, 0])
        out["jump_height_m"] = _num(np.nanmax(com_pos[flight.i_start : flight.i_end, 1]) - y0)
    elif math.isfinite(vy):
        t_f = max(2.0 * vy / G, 0.0)
        out["flight_time_s"] = _num(t_f)
        out["horizontal_distance_m"] = _num(vx * t_f)
        out["jump_height_m"] = _num(max(vy, 0.0) ** 2 / (2 * G))
    return out


@njit(cache=True, nogil=True)
def _largest_sizes(values: npt.NDArray[np.float64], start: int, stop: int) -> npt.NDArray[np.float64]:
    """The largest size |v| (the vector's length over the last axis) over the samples start:stop of
    values (k, n, m, c), for each draw and item (k, m); NaN where a draw has no known value there
    (:func:`_peak` of ``np.hypot`` for c = 2 or ``np.abs`` for c = 1, draw by draw)."""
    k, n, m, c = values.shape
    out = np.full((k, m), np.nan)
    for d in range(k):
        for i in range(m):
            top = -1.0
            for f in range(start, stop):
                s = 0.0
                for q in range(c):
                    s += values[d, f, i, q] * values[d, f, i, q]
                if top < s < np.inf:  # never NaN or infinite (np.isfinite in _peak)
                    top = s
            if top >= 0.0:
                out[d, i] = np.sqrt(top)
    return out


def _draw_loads(
    phases: list[Phase],
    joint_force: np.ndarray,
    joint_moment: np.ndarray,
    names: Sequence[str],
    ground_reaction: np.ndarray,
    weight: float,
) -> dict[str, Any]:
    """The load metrics of :func:`jump_metrics` for k draws at once (:func:`jump_metrics_of_draws`):
    peaks over the record and over the take-off and the landing (NaN for a phase the record lacks).
    joint_force (k, n, J, 2) N, joint_moment (k, n, J) N m, ground_reaction (k, n, 2) N."""
    k, n = ground_reaction.shape[:2]
    takeoff, landing = _in_phase(phases, "takeoff", n), _in_phase(phases, "landing", n)
    sized = {"force": joint_force, "moment": joint_moment[..., None], "ground": ground_reaction[:, :, None]}

    def peaks(what: str, sel: slice | None, scale: float) -> np.ndarray:
        v = sized[what]
        if sel is None:
            return np.full((k, v.shape[2]), np.nan)
        return _largest_sizes(np.ascontiguousarray(v, dtype=float), sel.start, sel.stop) / scale

    every = slice(0, n)
    force, moment = peaks("force", every, weight), peaks("moment", every, 1.0)
    force_t, moment_t = peaks("force", takeoff, weight), peaks("moment", takeoff, weight / G)
    return {
        "peak_joint_force_bw": {j: force[:, i] for i, j in enumerate(names)},
        "takeoff_peak_joint_force_bw": {j: force_t[:, i] for i, j in enumerate(names)},
        "peak_joint_moment_nm": {j: moment[:, i] for i, j in enumerate(names)},
        "takeoff_peak_joint_moment_nm_per_kg": {j: moment_t[:, i] for i, j in enumerate(names)},
        "peak_ground_reaction_bw": peaks("ground", every, weight)[:, 0],
        "takeoff_peak_ground_reaction_bw": peaks("ground", takeoff, weight)[:, 0],
        "landing_peak_ground_reaction_bw": peaks("ground", landing, weight)[:, 0],
    }


def jump_metrics_of_draws(
    t: np.ndarray,
    com_pos: np.ndarray,
    com_vel: np.ndarray,
    joint_force: np.ndarray,
    joint_moment: np.ndarray,
    names: Sequence[str],
    body_weight_n: float,
    *,
    ground_y: float,
    ground_reaction: np.ndarray,
    phases: list[Phase],
) -> dict[str, Any]:
    """:func:`jump_metrics` of k records with the same times and phases (the uncertainty draws), all at once.

    com_pos, com_vel (k, n, 2); joint_force (k, n, J, 2) N and joint_moment (k, n, J) N m of the joints
    ``names``; ground_reaction (k, n, 2) N.  Returns jump_metrics' numeric metrics (not
    ``flight_observed``, ``contact_observed``) nested alike, each a (k,) array, NaN where jump_metrics
    gives ``None``; the same arithmetic but for the peaks' sizes, √(x² + y²) for ``np.hypot``
    (tests/analysis/test_uncertainty.py compares them draw by draw).
    """
    k, n = com_pos.shape[:2]
    nan = np.full(k, np.nan)
    out = {name: nan for name in CONTRACT_METRICS}
    out.update(takeoff_speed_m_s=nan, touchdown_velocity_x_m_s=nan, landing_time_s=nan)
    out.update(_draw_loads(phases, joint_force, joint_moment, names, ground_reaction, body_weight_n))
    takeoff, flight, landing = phase(phases, "takeoff"), phase(phases, "flight"), phase(phases, "landing")
    if takeoff is not None:
        out["contact_time_s"] = np.full(k, takeoff.duration_s)
        out["touchdown_velocity_x_m_s"] = com_vel[:, takeoff.i_start, 0]
    if flight is None or takeoff is None:
        return out
    i = flight.i_start
    vx, vy = com_vel[:, i, 0], com_vel[:, i, 1]
    y0 = com_pos[:, i, 1]
    out.update(
        takeoff_time_s=np.full(k, t[i]),
        takeoff_velocity_x_m_s=vx,
        takeoff_velocity_y_m_s=vy,
        takeoff_speed_m_s=np.hypot(vx, vy),
        takeoff_angle_deg=np.degrees(np.arctan2(vy, vx)),
        takeoff_com_height_m=y0 - ground_y,
    )
    if landing is not None:
        out["landing_time_s"] = np.full(k, landing.t_start)
        out["flight_time_s"] = np.full(k, flight.duration_s)
        out["horizontal_distance_m"] = com_pos[:, landing.i_start, 0] - com_pos[:, i, 0]
        rise = np.where(
            np.isfinite(com_pos[:, flight.i_start : flight.i_end, 1]),
            com_pos[:, flight.i_start : flight.i_end, 1],
            -np.inf,
        ).max(axis=1, initial=-np.inf)
        out["jump_height_m"] = np.where(np.isfinite(rise), rise, np.nan) - y0
    else:
        t_f = np.where(np.isfinite(vy), np.maximum(2.0 * vy / G, 0.0), np.nan)
        out.update(
            flight_time_s=t_f,
            horizontal_distance_m=vx * t_f,
            jump_height_m=np.where(np.isfinite(vy), np.maximum(vy, 0.0) ** 2 / (2 * G), np.nan),
        )
    return out
