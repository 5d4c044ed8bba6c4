"""3-D distinct-element simulation of figure-skating jumps (0 to 4 revolutions).

The skating paper's method in three dimensions: every body segment its own rigid body (Euler's
equations in the principal frame, integrated by a splitting that conserves |L| exactly in free
flight), joints as spring-dashpot pairs at the segment end points with the corrected incremental
scheme, posture drives as internal couples.  From a jump type's take-off (``waltz``, ``axel``,
``toe_loop``, ``salchow``, ``loop``, ``flip``, ``lutz``) and the coach's variations it answers how
many turns the skater gets, how fast they spin and by how much they land short.

>>> from sim.skater3d import skater_jump
>>> r = skater_jump(50.0, 1.60, "female", "toe_loop", 3, {"pull_in_tightness": 1.0})
>>> r.metrics["revolutions"], r.metrics["peak_spin_rate_rev_s"], r.metrics["flight_time_s"]

Modules: :mod:`.body3d` (the segmented body and its inertia), :mod:`.kernels` (the jitted step),
:mod:`.integrate` (model arrays, stable time step, the chunked driver), :mod:`.templates` (take-off
states, arm drive, variations), :mod:`.result` (named arrays and metrics).
"""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .body3d import Body3D, build_skater
from .integrate import GRAVITY_M_S2, integrate_flight, skater_model
from .result import Skater3DResult, jump_metrics, named_points, whole_body
from .templates import (JUMP_TYPES, ROTATION_RANGE, VARIATIONS, baseline_angular_momentum, defaults, takeoff,
                        validate_jump)
from .templates import validate_variations as _validate_variations

__all__ = ["JUMP_TYPES", "ROTATION_RANGE", "VARIATIONS", "Skater3DResult", "build_skater", "simulate_jump",
           "skater_jump", "skater_jump_batch", "validate_variations", "variation_defaults"]

#: The longest flight simulated when no duration is given (s).
MAX_DURATION_S = 3.0


def validate_variations(jump_type: str, rotations: float | None = None,
                        variations: Mapping[str, Any] | None = None) -> dict[str, float]:
    """Every ``skater3d`` variation's value for a jump: the given ones checked, the rest defaults.

    Raises ValueError naming the variation and its allowed range (unknown name, not a number, out
    of range, arms opening before they pull in) or the jump type / rotations that are wrong.
    """
    return _validate_variations(jump_type, rotations, variations)


def variation_defaults(jump_type: str, rotations: float | None = None) -> dict[str, float]:
    """The template's (baseline) value of every variation of a jump."""
    return defaults(jump_type, validate_jump(jump_type, rotations))


def simulate_jump(body: Body3D, jump_type: str, rotations: float | None = None,
                  variations: Mapping[str, Any] | None = None, *, duration_s: float | None = None,
                  output_hz: float = 100.0, progress: Callable[[float], None] | None = None,
                  scheme: str = "corrected", baseline_L: float | None = None) -> Skater3DResult:
    """:func:`skater_jump` for a body already built (e.g. one of several variants of one athlete).

    scheme: the joints' increment scheme, "corrected" (default) or the skating paper's "paper".
    baseline_L: the baseline's take-off angular momentum, when already planned (batches).
    """
    rotations = validate_jump(jump_type, rotations)
    if duration_s is not None and not (0 < duration_s <= MAX_DURATION_S):
        raise ValueError(f"duration_s must be within 0 to {MAX_DURATION_S:g} s, got {duration_s}")
    to = takeoff(body, jump_type, rotations, variations, baseline_L)
    model = skater_model(body, to.q_open, to.q_tight)
    tr = integrate_flight(model, to.state, to.sched, duration_s=duration_s or MAX_DURATION_S, output_hz=output_hz,
                   scheme=scheme, progress=progress, expected_s=2.0 * to.velocity_m_s[1] / GRAVITY_M_S2)
    wb = whole_body(model, tr)
    R = wb["R"]
    segments = {s.name: {"position": tr.pos[:, i], "velocity": tr.vel[:, i], "quaternion": tr.quat[:, i],
                         "angular_velocity": wb["omega_seg"][:, i]} for i, s in enumerate(body.segments)}
    fwd = np.einsum("sab,b->sa", R[:, 0], model.fwd_body)
    heading = np.unwrap(np.arctan2(-fwd[:, 2], fwd[:, 0]))
    return Skater3DResult(
        t=tr.t, com=wb["com"], com_velocity=wb["vcom"], segments=segments, points=named_points(body, tr, R),
        joint_force_n={j.name: -tr.joint_force[:, k] for k, j in enumerate(body.joints)},
        spin_rate_rev_s=wb["spin"] / (2 * np.pi), heading_rev=(heading - heading[0]) / (2 * np.pi),
        spin_inertia_kg_m2=wb["spin_inertia"], angular_momentum=wb["L"], kinetic_energy_j=wb["ke"],
        potential_energy_j=wb["pe"], joint_spring_energy_j=wb["spring"], arm_posture=tr.arm_s,
        metrics=jump_metrics(body, tr, wb, rotations),
        takeoff={"vertical_velocity_m_s": float(to.velocity_m_s[1]),
                 "horizontal_velocity_m_s": float(to.velocity_m_s[0]),
                 "angular_momentum_kg_m2_s": to.angular_momentum_kg_m2_s,
                 "heading_deg": float(np.degrees(to.heading_rad))},
        variations=to.variations, jump_type=jump_type, rotations=rotations, dt_s=tr.dt, landed=tr.landed)


def skater_jump(mass_kg: float, height_m: float, sex: str, jump_type: str, rotations: float | None = None,
                variations: Mapping[str, Any] | None = None, *, duration_s: float | None = None,
                output_hz: float = 100.0, progress: Callable[[float], None] | None = None) -> Skater3DResult:
    """Simulate a skating jump of an athlete from take-off to landing.

    mass_kg, height_m, sex: the athlete (kg, m, "female" | "male"); the body is de Leva's.
    jump_type: one of JUMP_TYPES; rotations: its revolutions (waltz 0.5, axel 1.5-4.5, the others
    1-4; default the type's lowest).
    variations: what-if values (see VARIATIONS and :func:`validate_variations`); absent ones and
    ones equal to the template's give the baseline exactly.
    duration_s: stop earlier than the landing (default: run until a blade is back on the ice,
    at most 3 s).  output_hz: sample rate of the arrays.  progress(fraction): called after every
    chunk of the integration.
    """
    body = build_skater(mass_kg=mass_kg, height_m=height_m, sex=sex)
    return simulate_jump(body, jump_type, rotations, variations, duration_s=duration_s, output_hz=output_hz,
                         progress=progress)


def skater_jump_batch(mass_kg: float, height_m: float, sex: str, jump_type: str, rotations: float | None,
                      variations: Sequence[Mapping[str, Any] | None], *, duration_s: float | None = None,
                      output_hz: float = 100.0, workers: int = 2,
                      progress: Callable[[float], None] | None = None) -> list[Skater3DResult]:
    """Many variants of one athlete's jump, in ``workers`` threads (the kernels release the GIL).

    Every variant is checked before any runs; each result is bit-identical to :func:`skater_jump`
    of the same variant.  progress(fraction) is called as variants finish (in the caller's thread).
    """
    body = build_skater(mass_kg=mass_kg, height_m=height_m, sex=sex)
    rotations = validate_jump(jump_type, rotations)
    for i, v in enumerate(variations):
        try:
            _validate_variations(jump_type, rotations, v)
        except ValueError as e:
            raise ValueError(f"variant {i}: {e}") from None
    if not workers >= 1:
        raise ValueError(f"workers must be at least 1, got {workers}")

    baseline_L = baseline_angular_momentum(body, jump_type, rotations)

    def one(v):
        return simulate_jump(body, jump_type, rotations, v, duration_s=duration_s, output_hz=output_hz,
                             baseline_L=baseline_L)

    out: list[Skater3DResult] = []
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for r in pool.map(one, variations):
            out.append(r)
            if progress is not None:
                progress(len(out) / len(variations))
    return out
