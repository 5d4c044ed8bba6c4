"""The Python driver of the 3-D skater: model arrays, the stable time step, chunked integration.

:func:`skater_model` turns a :class:`~sim.skater3d.body3d.Body3D` and two postures (arms out and
tightest) into the plain arrays the kernels read; :func:`stable_time_step` finds the explicit
integrator's limit from the linearised joint network (not guessed); :func:`integrate_flight` runs the
kernel in chunks with a progress callback (its cancellation point) and checks every chunk for an
exploding state.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.linalg import eigh
from scipy.spatial.transform import Rotation

from . import kernels as K
from .body3d import Body3D, pose

GRAVITY_M_S2 = 9.81
#: Joint springs: the gap under a load of 8 body weights (a hard landing) stays under this.
MAX_GAP_AT_8BW_M = 0.5e-3
#: Damping ratio of each joint's spring-dashpot pair (on the pair's reduced mass).
JOINT_DAMPING_RATIO = 0.3
#: Posture drives: natural frequency (rad/s) and damping ratio of the joint-angle tracking, on the
#: inertia of the distal chain about the joint.  Stiff enough to hold the arms against the
#: centrifugal load of a 7 rev/s spin ((ω/ω_n)² ≈ 0.1).
DRIVE_NATURAL_FREQUENCY_RAD_S = 300.0
DRIVE_DAMPING_RATIO = 1.0
#: Fraction of the stability limit used as the time step.
TIME_STEP_SAFETY = 0.5
#: A gap this large means the simulation has blown up.
EXPLODED_GAP_M = 0.02

SCHEMES = {"corrected": K.SCHEME_CORRECTED, "paper": K.SCHEME_PAPER}


@dataclass(frozen=True)
class SkaterModel:
    """Everything constant during a run, as the kernels read it (SI units, body frames)."""

    body: Body3D
    mass: np.ndarray  # (n,)
    inertia: np.ndarray  # (n, 3) principal moments
    jp: np.ndarray  # (nj,) parent index
    jc: np.ndarray  # (nj,) child index
    ap: np.ndarray  # (nj, 3) joint centre, parent body frame
    ac: np.ndarray  # (nj, 3) joint centre, child body frame
    k: np.ndarray  # (nj,) spring stiffness, N/m
    b: np.ndarray  # (nj,) dashpot, N s/m
    q_open: np.ndarray  # (nj, 4) target relative orientation at s = 0 (w, x, y, z)
    phi: np.ndarray  # (nj, 3) rotation vector from the s = 0 to the s = 1 target (child frame)
    Kb: np.ndarray  # (nj, 3, 3) drive stiffness, N m/rad, child body frame
    Db: np.ndarray  # (nj, 3, 3) drive damping, N m s/rad
    blade_seg: np.ndarray  # (2,) segments carrying the blades
    blade_pt: np.ndarray  # (2, 3) blade points, body frames
    fwd_body: np.ndarray  # (3,) the trunk's forward axis in its body frame


def _wxyz(r: Rotation) -> np.ndarray:
    x, y, z, w = r.as_quat()
    return np.array([w, x, y, z])


def _subtree(body: Body3D, root: int) -> list[int]:
    out, stack = [], [root]
    while stack:
        i = stack.pop()
        out.append(i)
        stack += [j.child for j in body.joints if j.parent == i]
    return out


def skater_model(body: Body3D, q_rel_open: list[Rotation], q_rel_tight: list[Rotation]) -> SkaterModel:
    """Kernel arrays for a body whose drives track ``q_rel_open`` (s = 0) … ``q_rel_tight`` (s = 1).

    Joint springs: k = 8 W / MAX_GAP_AT_8BW_M, dashpots b = 2 ζ √(k m_red) with m_red the pair's
    reduced mass.  Drive gains: K = ω_n² I_sub, D = 2 ζ_d ω_n I_sub, with I_sub the inertia tensor
    of the distal chain about the joint centre in the tight posture (child body frame): with the
    elbows bent it holds the forearms' offset from the upper arms' axes, so the humeral rotation
    is held as firmly as the rest against the centrifugal load of the spin.
    """
    segs, joints = body.segments, body.joints
    nj = len(joints)
    mass = body.masses
    k = np.full(nj, 8.0 * body.weight_n / MAX_GAP_AT_8BW_M)
    m_red = np.array([1.0 / (1.0 / mass[j.parent] + 1.0 / mass[j.child]) for j in joints])
    b = 2.0 * JOINT_DAMPING_RATIO * np.sqrt(k * m_red)
    Kb, Db = np.zeros((nj, 3, 3)), np.zeros((nj, 3, 3))
    wn, zeta = DRIVE_NATURAL_FREQUENCY_RAD_S, DRIVE_DAMPING_RATIO
    q, p = pose(body, q_rel_tight)
    for jj, j in enumerate(joints):
        R = q[j.child].as_matrix()
        centre = p[j.child] + R @ j.child_point_m
        I_sub = np.zeros((3, 3))
        for i in _subtree(body, j.child):
            Ri, d = q[i].as_matrix(), p[i] - centre
            I_sub += Ri @ np.diag(segs[i].moments_kg_m2) @ Ri.T + segs[i].mass_kg * (d @ d * np.eye(3) - np.outer(d, d))
        I_b = R.T @ I_sub @ R
        Kb[jj], Db[jj] = wn ** 2 * I_b, 2.0 * zeta * wn * I_b
    q_open = np.array([_wxyz(r) for r in q_rel_open])
    phi = np.array([(o.inv() * t).as_rotvec() for o, t in zip(q_rel_open, q_rel_tight)])
    blades = [(body.index(f"shank_{side}"), f"blade_{side}") for side in ("left", "right")]
    trunk = segs[0]
    return SkaterModel(body, mass, body.moments.copy(), np.array([j.parent for j in joints], np.int64),
                       np.array([j.child for j in joints], np.int64),
                       np.array([j.parent_point_m for j in joints]), np.array([j.child_point_m for j in joints]),
                       k, b, q_open, phi, Kb, Db, np.array([i for i, _ in blades], np.int64),
                       np.array([segs[i].points_body_m[p] for i, p in blades]), trunk.axes.T @ np.array([1.0, 0, 0]))


def stable_time_step(model: SkaterModel, quat: np.ndarray) -> float:
    """The explicit integrator's stability limit (s) for the posture ``quat`` (n, 4).

    Linearises the joint network: gap g_j = p_b + R_b a_b - p_a - R_a a_a gives the Jacobian
    J_j = [.. -I, [r_a]× .. I, -[r_b]× ..] on the velocities (v, ω) of all segments; stiffness
    K = Σ k Jᵀ J + drive stiffnesses, damping C likewise, mass M = diag(m 1, I_world).  With
    ω_max² the largest eigenvalue of (K, M) and ζ = c_max / (2 ω_max) from the largest of (C, M),
    the leapfrog step is stable for dt < 2 (√(1 + ζ²) - ζ) / ω_max.
    """
    n = len(model.mass)
    if len(model.k) == 0:
        return math.inf  # free rigid bodies: the rotation splitting is exact, no explicit limit
    Mm = np.zeros((6 * n, 6 * n))
    R = [Rotation.from_quat(np.roll(q, -1)).as_matrix() for q in quat]
    for i in range(n):
        Mm[6 * i:6 * i + 3, 6 * i:6 * i + 3] = model.mass[i] * np.eye(3)
        Mm[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6] = R[i] @ np.diag(model.inertia[i]) @ R[i].T
    Kk, Cc = np.zeros_like(Mm), np.zeros_like(Mm)

    def skew(v):
        return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])

    for j in range(len(model.k)):
        a, c = model.jp[j], model.jc[j]
        J = np.zeros((3, 6 * n))
        J[:, 6 * a:6 * a + 3] = -np.eye(3)
        J[:, 6 * a + 3:6 * a + 6] = skew(R[a] @ model.ap[j])
        J[:, 6 * c:6 * c + 3] = np.eye(3)
        J[:, 6 * c + 3:6 * c + 6] = -skew(R[c] @ model.ac[j])
        Kk += model.k[j] * J.T @ J
        Cc += model.b[j] * J.T @ J
        S = np.zeros((3, 6 * n))
        S[:, 6 * a + 3:6 * a + 6] = -np.eye(3)
        S[:, 6 * c + 3:6 * c + 6] = np.eye(3)
        Kk += S.T @ (R[c] @ model.Kb[j] @ R[c].T) @ S
        Cc += S.T @ (R[c] @ model.Db[j] @ R[c].T) @ S
    w_max = math.sqrt(eigh(Kk, Mm, eigvals_only=True)[-1])
    c_max = eigh(Cc, Mm, eigvals_only=True)[-1]
    zeta = c_max / (2.0 * w_max)
    return 2.0 * (math.sqrt(1.0 + zeta ** 2) - zeta) / w_max


@dataclass
class State:
    """The skater's state (SI, world axes): CoM positions and velocities, body→world quaternions
    (w, x, y, z) and angular momenta about each segment's CoM."""

    pos: np.ndarray
    vel: np.ndarray
    quat: np.ndarray
    angm: np.ndarray

    def copy(self) -> "State":
        return State(self.pos.copy(), self.vel.copy(), self.quat.copy(), self.angm.copy())


@dataclass(frozen=True)
class Trajectory:
    """Recorded states (first axis: samples) and run diagnostics."""

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    quat: np.ndarray
    angm: np.ndarray
    spring_force: np.ndarray  # (m, nj, 3) N
    joint_force: np.ndarray  # (m, nj, 3) N, spring + dashpot, on the parent
    arm_s: np.ndarray  # (m,) arm schedule parameter
    dt: float
    landed: bool
    landing_time_s: float | None  # blade crossing the ice, interpolated within the step
    turns_rad: float  # trunk heading change, unwrapped every step
    peak_spin_rad_s: float  # whole-body spin about the vertical, checked every step
    peak_joint_force_n: np.ndarray  # (nj,)


def integrate_flight(model: SkaterModel, state0: State, sched: np.ndarray, *, duration_s: float,
              output_hz: float = 100.0, dt: float | None = None, scheme: str = "corrected",
              stop_at_landing: bool = True, progress: Callable[[float], None] | None = None,
              expected_s: float | None = None, chunk_s: float = 0.05) -> Trajectory:
    """Integrate from ``state0`` (t = 0) for ``duration_s`` or until a blade reaches the ice.

    sched: the arm schedule (t_pull, tau_pull, tightness, t_open, tau_open), see
    :func:`kernels._arm_schedule`.  output_hz: recording rate; dt defaults to the stability limit
    × TIME_STEP_SAFETY, rounded down to a whole fraction of the output interval; a given dt above
    the limit is refused.  progress(fraction) is called after every chunk of ``chunk_s`` with the
    simulated time over ``expected_s`` (default duration_s; below 1 until the run ends) and with 1
    at the end.
    """
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {sorted(SCHEMES)}, got {scheme!r}")
    if not (duration_s > 0 and math.isfinite(duration_s)):
        raise ValueError(f"duration_s must be a positive number of seconds, got {duration_s}")
    if not (1.0 <= output_hz <= 10000.0):
        raise ValueError(f"output_hz must be between 1 and 10000, got {output_hz}")
    limit = stable_time_step(model, state0.quat)
    out_dt = 1.0 / output_hz
    if dt is None:
        dt = out_dt / math.ceil(out_dt / (TIME_STEP_SAFETY * limit))
    elif not dt <= limit:
        raise ValueError(f"dt = {dt:g} s is above the stability limit {limit:.3g} s of this body; "
                         f"use dt <= {limit:.3g} s (or leave it out)")
    out_every = max(1, round(out_dt / dt))
    n_total = int(math.ceil(duration_s / dt - 1e-9))
    s = state0.copy()
    n, nj = len(model.mass), len(model.k)
    fs, gprev, fjoint = np.zeros((nj, 3)), np.zeros((nj, 3)), np.zeros((nj, 3))
    force, torque = np.zeros((n, 3)), np.zeros((n, 3))
    peak = np.zeros(nj)
    grav = np.array([0.0, -GRAVITY_M_S2, 0.0])
    code = SCHEMES[scheme]
    s0, sdot0 = K._arm_schedule(0.0, sched)
    rot, omega = np.empty((n, 3, 3)), np.empty((n, 3))
    K._joint_forces(s.pos, s.vel, s.quat, s.angm, model.inertia, model.jp, model.jc, model.ap, model.ac,
                   model.k, model.b, fs, gprev, model.q_open, model.phi, model.Kb, model.Db, s0, sdot0,
                   code, 0.0, force, torque, fjoint, rot, omega, np.empty((12, 3)))
    fs[:] = 0.0  # the springs start relaxed at the posed gaps (gprev holds them)
    diag = np.zeros(K.N_DIAG)
    diag[K.D_HEADING] = K._heading(s.quat[0], model.fwd_body)
    diag[K.D_BLADE_NOW] = np.inf
    rec = {key: [arr] for key, arr in (("t", np.zeros(1)), ("pos", s.pos[None].copy()), ("vel", s.vel[None].copy()),
                                      ("quat", s.quat[None].copy()), ("angm", s.angm[None].copy()),
                                      ("fs", fs[None].copy()), ("fj", fjoint[None].copy()),
                                      ("s", np.array([s0])))}
    chunk_steps = out_every * max(1, round(chunk_s / (out_every * dt)))
    done = 0
    while done < n_total and not diag[K.D_LANDED]:
        steps = min(chunk_steps, n_total - done)
        m = steps // out_every + 1
        buf = dict(t=np.empty(m), pos=np.empty((m, n, 3)), vel=np.empty((m, n, 3)), quat=np.empty((m, n, 4)),
                   angm=np.empty((m, n, 3)), fs=np.empty((m, nj, 3)), fj=np.empty((m, nj, 3)), s=np.empty(m))
        t_before = diag[K.D_TIME]
        nrec = K._advance(steps, out_every, dt, code, grav, stop_at_landing, s.pos, s.vel, s.quat, s.angm,
                         force, torque, fs, gprev, fjoint, diag, peak, model.mass, model.inertia, model.jp,
                         model.jc, model.ap, model.ac, model.k, model.b, model.q_open, model.phi, model.Kb,
                         model.Db, sched, model.blade_seg, model.blade_pt, model.fwd_body,
                         buf["t"], buf["pos"], buf["vel"], buf["quat"], buf["angm"], buf["fs"], buf["fj"],
                         buf["s"])
        done += int(round((diag[K.D_TIME] - t_before) / dt))
        _check_finite(model, s, gprev, diag[K.D_TIME])
        for key in rec:
            rec[key].append(buf[key][:nrec])
        if progress is not None:
            progress(min(diag[K.D_TIME] / (expected_s or duration_s), 0.99))
    if progress is not None:
        progress(1.0)
    landed = bool(diag[K.D_LANDED])
    t_land = None
    if landed:
        y0, y1 = diag[K.D_BLADE_PREV], diag[K.D_BLADE_NOW]
        t1 = diag[K.D_TIME]
        t_land = float(t1 - dt * y1 / (y1 - y0)) if y1 != y0 else float(t1)
    cat = {key: np.concatenate(v) for key, v in rec.items()}
    return Trajectory(cat["t"], cat["pos"], cat["vel"], cat["quat"], cat["angm"], cat["fs"], cat["fj"], cat["s"],
                      float(dt), landed, t_land, float(diag[K.D_TURNS]), float(diag[K.D_PEAK_SPIN]), peak)


def _check_finite(model: SkaterModel, s: State, gaps: np.ndarray, t: float) -> None:
    """Stop a run whose state is not finite or whose joints have come apart, naming the joint."""
    g = np.linalg.norm(gaps, axis=1)
    finite = all(np.isfinite(a).all() for a in (s.pos, s.vel, s.quat, s.angm)) and np.isfinite(g).all()
    if finite and (g.size == 0 or g.max() < EXPLODED_GAP_M):
        return
    j = int(np.nanargmax(np.where(np.isfinite(g), g, np.inf)))
    raise FloatingPointError(f"skater3d: the simulation became unstable at t = {t:.4f} s: joint "
                             f"{model.body.joints[j].name!r} gap {g[j]:.3g} m; reduce dt or the loads")
