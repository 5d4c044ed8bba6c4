"""Take-off and flight figures of a jump, under the names of the API contract.

One function, :func:`jump_metrics`, serves both the analysis of a filmed jump and the simulator,
so that a simulated and a filmed jump compare field by field.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from .phases import Phase, jump_phases, phase

G = 9.81  # m/s^2

#: Names every metrics dict carries (the contract's minimum).
CONTRACT_METRICS = (
    "takeoff_time_s", "takeoff_velocity_x_m_s", "takeoff_velocity_y_m_s", "takeoff_angle_deg",
    "takeoff_com_height_m", "contact_time_s", "flight_time_s", "jump_height_m",
    "horizontal_distance_m", "peak_joint_force_bw",
)


def _num(x) -> float | None:
    """A JSON-friendly float: ``None`` for NaN/inf/None."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _peak(values: np.ndarray) -> float | None:
    values = np.asarray(values, dtype=float)
    finite = values[np.isfinite(values)]
    return _num(finite.max()) if finite.size else None


def jump_metrics(t, com_pos, com_vel, contact, joint_forces: Mapping[str, np.ndarray],
                 body_weight_n: float, *, ground_y: float = 0.0,
                 joint_moments: Mapping[str, np.ndarray] | None = None,
                 ground_reaction: np.ndarray | None = None,
                 phases: list[Phase] | None = None) -> dict:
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
    ``peak_ground_reaction_bw``.
    """
    t = np.asarray(t, dtype=float)
    com_pos = np.asarray(com_pos, dtype=float)
    com_vel = np.asarray(com_vel, dtype=float)
    contact = np.asarray(contact, dtype=bool)
    n = t.size
    for name, a in (("com_pos", com_pos), ("com_vel", com_vel)):
        if a.shape != (n, 2):
            raise ValueError(f"{name} must have shape ({n}, 2), got {a.shape}")
    if contact.shape != (n,):
        raise ValueError(f"contact must have shape ({n},), got {contact.shape}")
    if not body_weight_n > 0:
        raise ValueError(f"body_weight_n must be positive, got {body_weight_n}")
    if phases is None:
        phases = jump_phases(t, contact)

    out: dict = {k: None for k in CONTRACT_METRICS}
    out.update(takeoff_speed_m_s=None, touchdown_velocity_x_m_s=None, landing_time_s=None,
               flight_observed=False, contact_observed=False)
    peak_bw = {}
    for j, f in joint_forces.items():
        f = np.asarray(f, dtype=float)
        peak = _peak(np.hypot(f[:, 0], f[:, 1]))
        peak_bw[j] = None if peak is None else peak / body_weight_n
    out["peak_joint_force_bw"] = peak_bw
    if joint_moments is not None:
        out["peak_joint_moment_nm"] = {j: _peak(np.abs(np.asarray(m, dtype=float)))
                                       for j, m in joint_moments.items()}
    if ground_reaction is not None:
        g = np.asarray(ground_reaction, dtype=float)
        peak = _peak(np.hypot(g[:, 0], g[:, 1]))
        out["peak_ground_reaction_bw"] = None if peak is None else peak / body_weight_n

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
        out["jump_height_m"] = _num(np.nanmax(com_pos[flight.i_start:flight.i_end, 1]) - y0)
    elif math.isfinite(vy):
        t_f = max(2.0 * vy / G, 0.0)
        out["flight_time_s"] = _num(t_f)
        out["horizontal_distance_m"] = _num(vx * t_f)
        out["jump_height_m"] = _num(max(vy, 0.0) ** 2 / (2 * G))
    return out
