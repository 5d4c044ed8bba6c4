"""Jitted kernels of the 3-D distinct-element skater (plain float64 arrays only).

Each segment is a rigid body with CoM position p, velocity v, orientation quaternion q = (w, x, y, z)
(body→world, body = principal axes) and angular momentum about its CoM ``L`` in *world* axes.
Equations of motion (the skating paper's eqs 1-2 in 3-D):

    m dv/dt = Σ F + m g,        dL/dt = Σ (c - p) × F + Σ M,        ω = R I⁻¹ Rᵀ L

One step (``dt``) is a kick-drift-kick splitting:

1. half kick with the forces of the previous evaluation: v += dt/2 (F/m + g), L += dt/2 τ;
2. drift: p += dt v; the orientation follows the torque-free rigid body with L fixed, by the
   symplectic splitting of Dullweber, Leimkuhler & McLachlan (1997, J. Chem. Phys. 107:5840): exact
   rotations about the body axes 1, 2, 3, 2, 1 for dt/2, dt/2, dt, dt/2, dt/2.  L is not touched,
   so |L| is conserved exactly in torque-free motion and the scheme is second order and symplectic;
3. joint forces at the new positions (velocities at mid-step for the dashpots); half kick.

Joints (eqs 3-11) are weightless spring-dashpot pairs between the end points a (parent) and b
(child).  Two increment schemes:

* ``SCHEME_CORRECTED`` (default): the spring force grows by k × the actual change of the gap
  g = x_b - x_a over the step, so it stays k·g (parallel to the gap); the dashpot b·U acts on the
  relative end-point velocity U; both act at the joint's midpoint c = (x_a + x_b)/2 on the two
  segments.  Equal and opposite forces at one point: the joints exert no net force and no net
  moment on the body, so total momentum changes only by gravity and angular momentum about the
  CoM is conserved to round-off.
* ``SCHEME_PAPER``: the paper's literally, dF = k U dt (eqs 3-6), the dashpot b U (eq 7), each
  force at its segment's end point (eqs 8-11).  The spring force drifts off the gap direction and
  the pair of forces at two different points has a moment: angular momentum drifts (first order in
  dt).  Kept to reproduce the paper and to show the difference.

Drives: at each joint an internal couple (equal and opposite on child and parent) tracks a target
orientation of the child relative to the parent (PD, gains as 3x3 matrices in the child's body
frame).  The target is q_rel(s) = q_open ⊗ exp(s φ), s(t) the arm schedule (pull-in and opening,
:func:`_arm_schedule`); joints whose target does not move have φ = 0.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..dem.jit import FASTMATH

SCHEME_CORRECTED = 0
SCHEME_PAPER = 1

#: indices into the diagnostics array ``diag``
D_TIME, D_HEADING, D_TURNS, D_PEAK_SPIN, D_LANDED, D_BLADE_PREV, D_BLADE_NOW = range(7)
N_DIAG = 7

_JIT = dict(cache=True, nogil=True, fastmath=FASTMATH)


@njit(**_JIT)
def _quat_mul(a0, a1, a2, a3, b0, b1, b2, b3):
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


@njit(**_JIT)
def _quat_to_matrix(q, R):
    """Rotation matrix (body→world) of a unit quaternion (w, x, y, z), written into R."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(**_JIT)
def _quat_exp(phi0, phi1, phi2):
    """Unit quaternion of the rotation vector φ (rad)."""
    a = math.sqrt(phi0 * phi0 + phi1 * phi1 + phi2 * phi2)
    if a < 1e-300:
        return 1.0, 0.0, 0.0, 0.0
    s = math.sin(0.5 * a) / a
    return math.cos(0.5 * a), s * phi0, s * phi1, s * phi2


@njit(**_JIT)
def _quat_log(w, x, y, z):
    """Rotation vector (rad) of a unit quaternion, the short way round (|angle| ≤ π)."""
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-300:
        return 0.0, 0.0, 0.0
    k = 2.0 * math.atan2(s, w) / s
    return k * x, k * y, k * z


@njit(**_JIT)
def _arm_schedule(t, sched):
    """Arm posture parameter s(t) and its rate ds/dt (1/s).

    sched = (t_pull, tau_pull, tightness, t_open, tau_open): from t_pull the arms move in over
    tau_pull to ``tightness`` (0 arms out … 1 tightest) along a smoothstep u²(3 - 2u); from t_open
    they open again over tau_open, from wherever they are then, back to s = 0.
    """
    t_pull, tau_pull, tight, t_open, tau_open = sched[0], sched[1], sched[2], sched[3], sched[4]
    if t < t_pull:
        return 0.0, 0.0
    if t < t_open:
        u = (t - t_pull) / tau_pull
        if u >= 1.0:
            return tight, 0.0
        return tight * u * u * (3.0 - 2.0 * u), tight * 6.0 * u * (1.0 - u) / tau_pull
    u0 = min((t_open - t_pull) / tau_pull, 1.0)
    s0 = tight * u0 * u0 * (3.0 - 2.0 * u0)
    u = (t - t_open) / tau_open
    if u >= 1.0:
        return 0.0, 0.0
    return s0 * (1.0 - u * u * (3.0 - 2.0 * u)), -s0 * 6.0 * u * (1.0 - u) / tau_open


@njit(**_JIT)
def _body_component(q, v, axis):
    """Component ``axis`` of the world vector v in the body frame: (Rᵀ v)[axis]."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    if axis == 0:
        return (1.0 - 2.0 * (y * y + z * z)) * v[0] + 2.0 * (x * y + w * z) * v[1] + 2.0 * (x * z - w * y) * v[2]
    if axis == 1:
        return 2.0 * (x * y - w * z) * v[0] + (1.0 - 2.0 * (x * x + z * z)) * v[1] + 2.0 * (y * z + w * x) * v[2]
    return 2.0 * (x * z + w * y) * v[0] + 2.0 * (y * z - w * x) * v[1] + (1.0 - 2.0 * (x * x + y * y)) * v[2]


@njit(**_JIT)
def _drift_rotation(q, Lw, inertia, dt):
    """Torque-free rotation of one body over dt with world angular momentum Lw fixed (DLM split).

    Sub-steps about body axes 0, 1, 2, 1, 0 for dt/2, dt/2, dt, dt/2, dt/2; each an exact rotation
    by θ = h π_i / I_i with π = Rᵀ L the body angular momentum.  q is updated in place.
    """
    for k in range(5):
        axis = (0, 1, 2, 1, 0)[k]
        h = dt if k == 2 else 0.5 * dt
        pi = _body_component(q, Lw, axis)
        half = 0.5 * h * pi / inertia[axis]
        c, s = math.cos(half), math.sin(half)
        e0 = s if axis == 0 else 0.0
        e1 = s if axis == 1 else 0.0
        e2 = s if axis == 2 else 0.0
        q[0], q[1], q[2], q[3] = _quat_mul(q[0], q[1], q[2], q[3], c, e0, e1, e2)
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    for i in range(4):
        q[i] /= n


@njit(**_JIT)
def _omega(R, Lw, inertia, out):
    """World angular velocity ω = R I⁻¹ Rᵀ L."""
    for a in range(3):
        pi = (R[0, a] * Lw[0] + R[1, a] * Lw[1] + R[2, a] * Lw[2]) / inertia[a]
        for r in range(3):
            if a == 0:
                out[r] = R[r, a] * pi
            else:
                out[r] += R[r, a] * pi


@njit(**_JIT)
def _joint_forces(pos, vel, quat, angm, inertia, jp, jc, ap, ac, k, b, fs, gprev, q_open, phi,
                 Kb, Db, s, sdot, scheme, dt_increment, force, torque, fjoint, rot, omega, work):
    """Joint forces and drive couples on every segment (N, N m; world axes), eqs 3-11.

    Updates the spring forces ``fs`` (nj, 3) by the chosen increment scheme (``dt_increment`` is
    the step of the paper's increment, 0 for an evaluation that must not add one) and the gaps
    ``gprev``; writes the net force and moment about each CoM into ``force``/``torque`` (n, 3) and
    each joint's total force (spring + dashpot, on the parent) into ``fjoint`` (nj, 3).
    ``rot`` (n, 3, 3), ``omega`` (n, 3) and ``work`` (12, 3) are scratch arrays (filled here).
    """
    n = pos.shape[0]
    for i in range(n):
        _quat_to_matrix(quat[i], rot[i])
        _omega(rot[i], angm[i], inertia[i], omega[i])
        for r in range(3):
            force[i, r] = 0.0
            torque[i, r] = 0.0
    ra, rb, U, F, la, lb, e, w, tb = work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7], work[8]
    Rd = work[9:12]
    for j in range(jp.shape[0]):
        ia, ib = jp[j], jc[j]
        for r in range(3):
            ra[r] = rot[ia, r, 0] * ap[j, 0] + rot[ia, r, 1] * ap[j, 1] + rot[ia, r, 2] * ap[j, 2]
            rb[r] = rot[ib, r, 0] * ac[j, 0] + rot[ib, r, 1] * ac[j, 1] + rot[ib, r, 2] * ac[j, 2]
        oa, ob = omega[ia], omega[ib]
        U[0] = (vel[ib, 0] + ob[1] * rb[2] - ob[2] * rb[1]) - (vel[ia, 0] + oa[1] * ra[2] - oa[2] * ra[1])
        U[1] = (vel[ib, 1] + ob[2] * rb[0] - ob[0] * rb[2]) - (vel[ia, 1] + oa[2] * ra[0] - oa[0] * ra[2])
        U[2] = (vel[ib, 2] + ob[0] * rb[1] - ob[1] * rb[0]) - (vel[ia, 2] + oa[0] * ra[1] - oa[1] * ra[0])
        for r in range(3):
            g = (pos[ib, r] + rb[r]) - (pos[ia, r] + ra[r])
            if scheme == SCHEME_CORRECTED:
                fs[j, r] += k[j] * (g - gprev[j, r])
                # lever arms to the joint's midpoint c = (x_a + x_b)/2
                la[r] = ra[r] + 0.5 * g
                lb[r] = rb[r] - 0.5 * g
            else:
                fs[j, r] += k[j] * U[r] * dt_increment
                la[r] = ra[r]
                lb[r] = rb[r]
            gprev[j, r] = g
            F[r] = fs[j, r] + b[j] * U[r]  # on the parent (towards the child's end); -F on the child
            fjoint[j, r] = F[r]
            force[ia, r] += F[r]
            force[ib, r] -= F[r]
        torque[ia, 0] += la[1] * F[2] - la[2] * F[1]
        torque[ia, 1] += la[2] * F[0] - la[0] * F[2]
        torque[ia, 2] += la[0] * F[1] - la[1] * F[0]
        torque[ib, 0] -= lb[1] * F[2] - lb[2] * F[1]
        torque[ib, 1] -= lb[2] * F[0] - lb[0] * F[2]
        torque[ib, 2] -= lb[0] * F[1] - lb[1] * F[0]
        # drive couple: child towards q_des = q_parent ⊗ q_open ⊗ exp(s φ)
        x0, x1, x2, x3 = _quat_exp(s * phi[j, 0], s * phi[j, 1], s * phi[j, 2])
        o0, o1, o2, o3 = _quat_mul(q_open[j, 0], q_open[j, 1], q_open[j, 2], q_open[j, 3], x0, x1, x2, x3)
        qa = quat[ia]
        p0, p1, p2, p3 = _quat_mul(qa[0], qa[1], qa[2], qa[3], o0, o1, o2, o3)
        qb = quat[ib]
        # q_err = q_b ⊗ conj(q_des): the rotation (world) from the desired to the actual child
        d0, d1, d2, d3 = _quat_mul(qb[0], qb[1], qb[2], qb[3], p0, -p1, -p2, -p3)
        e[0], e[1], e[2] = _quat_log(d0, d1, d2, d3)
        _quat_to_matrix((p0, p1, p2, p3), Rd)
        for r in range(3):
            w[r] = (ob[r] - oa[r]) - sdot * (Rd[r, 0] * phi[j, 0] + Rd[r, 1] * phi[j, 1] + Rd[r, 2] * phi[j, 2])
        Rb = rot[ib]
        for c in range(3):  # into the child's body frame
            lb[c] = Rb[0, c] * e[0] + Rb[1, c] * e[1] + Rb[2, c] * e[2]
            la[c] = Rb[0, c] * w[0] + Rb[1, c] * w[1] + Rb[2, c] * w[2]
        for c in range(3):
            tb[c] = -(Kb[j, c, 0] * lb[0] + Kb[j, c, 1] * lb[1] + Kb[j, c, 2] * lb[2]) \
                    - (Db[j, c, 0] * la[0] + Db[j, c, 1] * la[1] + Db[j, c, 2] * la[2])
        for r in range(3):
            m = Rb[r, 0] * tb[0] + Rb[r, 1] * tb[1] + Rb[r, 2] * tb[2]
            torque[ib, r] += m
            torque[ia, r] -= m


@njit(**_JIT)
def _heading(q, fwd):
    """Heading (rad) of a segment's forward axis ``fwd`` (body coordinates) about the vertical."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    fx = (1.0 - 2.0 * (y * y + z * z)) * fwd[0] + 2.0 * (x * y - w * z) * fwd[1] + 2.0 * (x * z + w * y) * fwd[2]
    fz = 2.0 * (x * z - w * y) * fwd[0] + 2.0 * (y * z + w * x) * fwd[1] + (1.0 - 2.0 * (x * x + y * y)) * fwd[2]
    return math.atan2(-fz, fx)


@njit(**_JIT)
def _whole_body_spin(mass, inertia, pos, vel, rot, angm):
    """Whole-body angular velocity about the vertical, (I_tot⁻¹ L_cm)_y (rad/s); NaN if singular."""
    n = pos.shape[0]
    mt = c0 = c1 = c2 = v0 = v1 = v2 = 0.0
    for i in range(n):
        mt += mass[i]
        c0 += mass[i] * pos[i, 0]
        c1 += mass[i] * pos[i, 1]
        c2 += mass[i] * pos[i, 2]
        v0 += mass[i] * vel[i, 0]
        v1 += mass[i] * vel[i, 1]
        v2 += mass[i] * vel[i, 2]
    c0, c1, c2, v0, v1, v2 = c0 / mt, c1 / mt, c2 / mt, v0 / mt, v1 / mt, v2 / mt
    a00 = a01 = a02 = a11 = a12 = a22 = L0 = L1 = L2 = 0.0
    for i in range(n):
        d0, d1, d2 = pos[i, 0] - c0, pos[i, 1] - c1, pos[i, 2] - c2
        u0, u1, u2 = vel[i, 0] - v0, vel[i, 1] - v1, vel[i, 2] - v2
        m = mass[i]
        L0 += angm[i, 0] + m * (d1 * u2 - d2 * u1)
        L1 += angm[i, 1] + m * (d2 * u0 - d0 * u2)
        L2 += angm[i, 2] + m * (d0 * u1 - d1 * u0)
        R = rot[i]
        J = inertia[i]
        a00 += J[0] * R[0, 0] * R[0, 0] + J[1] * R[0, 1] * R[0, 1] + J[2] * R[0, 2] * R[0, 2] + m * (d1 * d1 + d2 * d2)
        a11 += J[0] * R[1, 0] * R[1, 0] + J[1] * R[1, 1] * R[1, 1] + J[2] * R[1, 2] * R[1, 2] + m * (d0 * d0 + d2 * d2)
        a22 += J[0] * R[2, 0] * R[2, 0] + J[1] * R[2, 1] * R[2, 1] + J[2] * R[2, 2] * R[2, 2] + m * (d0 * d0 + d1 * d1)
        a01 += J[0] * R[0, 0] * R[1, 0] + J[1] * R[0, 1] * R[1, 1] + J[2] * R[0, 2] * R[1, 2] - m * d0 * d1
        a02 += J[0] * R[0, 0] * R[2, 0] + J[1] * R[0, 1] * R[2, 1] + J[2] * R[0, 2] * R[2, 2] - m * d0 * d2
        a12 += J[0] * R[1, 0] * R[2, 0] + J[1] * R[1, 1] * R[2, 1] + J[2] * R[1, 2] * R[2, 2] - m * d1 * d2
    # Cramer's rule for the y component of I⁻¹ L (I symmetric)
    det = a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) + a02 * (a01 * a12 - a11 * a02)
    num = a00 * (L1 * a22 - a12 * L2) - L0 * (a01 * a22 - a12 * a02) + a02 * (a01 * L2 - L1 * a02)
    return num / det if det != 0.0 else math.nan


@njit(**_JIT)
def _advance(n_steps, out_every, dt, scheme, gravity, stop_at_landing,
            pos, vel, quat, angm, force, torque, fs, gprev, fjoint, diag, peak_joint_force,
            mass, inertia, jp, jc, ap, ac, k, b, q_open, phi, Kb, Db, sched,
            blade_seg, blade_pt, fwd_body,
            out_t, out_pos, out_vel, out_quat, out_angm, out_fs, out_fjoint, out_s):
    """Advance the skater ``n_steps`` steps of ``dt`` (s), recording every ``out_every``-th state.

    State (updated in place): pos, vel, quat, angm (n segments), the cached force/torque of the
    last evaluation, the joints' spring forces ``fs``, gaps ``gprev`` and total forces ``fjoint``;
    ``diag`` = (time, trunk heading, accumulated turns (rad), peak whole-body spin (rad/s), landed,
    previous and current lowest blade height); ``peak_joint_force`` (nj) the running peak |F| (N).
    With ``stop_at_landing`` the run stops at the first step where a blade point is below the ice
    (y = 0) while falling, after recording that state.  Returns the number of records written.
    """
    n = pos.shape[0]
    rot = np.empty((n, 3, 3))
    omega = np.empty((n, 3))
    work = np.empty((12, 3))
    nrec = 0
    for step in range(1, n_steps + 1):
        for i in range(n):
            for r in range(3):
                vel[i, r] += 0.5 * dt * (force[i, r] / mass[i] + gravity[r])
                angm[i, r] += 0.5 * dt * torque[i, r]
                pos[i, r] += dt * vel[i, r]
            _drift_rotation(quat[i], angm[i], inertia[i], dt)
        t = diag[D_TIME] + dt
        diag[D_TIME] = t
        s, sdot = _arm_schedule(t, sched)
        _joint_forces(pos, vel, quat, angm, inertia, jp, jc, ap, ac, k, b, fs, gprev, q_open, phi,
                     Kb, Db, s, sdot, scheme, dt, force, torque, fjoint, rot, omega, work)
        for i in range(n):
            for r in range(3):
                vel[i, r] += 0.5 * dt * (force[i, r] / mass[i] + gravity[r])
                angm[i, r] += 0.5 * dt * torque[i, r]
        for j in range(fjoint.shape[0]):
            fm = math.sqrt(fjoint[j, 0] ** 2 + fjoint[j, 1] ** 2 + fjoint[j, 2] ** 2)
            if fm > peak_joint_force[j] or not fm == fm:
                peak_joint_force[j] = fm
        h = _heading(quat[0], fwd_body)
        dh = h - diag[D_HEADING]
        if dh > math.pi:
            dh -= 2.0 * math.pi
        elif dh < -math.pi:
            dh += 2.0 * math.pi
        diag[D_TURNS] += dh
        diag[D_HEADING] = h
        for i in range(n):
            _quat_to_matrix(quat[i], rot[i])
        spin = _whole_body_spin(mass, inertia, pos, vel, rot, angm)
        if abs(spin) > abs(diag[D_PEAK_SPIN]) or not spin == spin:
            diag[D_PEAK_SPIN] = spin
        low = math.inf
        vy_low = 0.0
        for c in range(blade_seg.shape[0]):
            i = blade_seg[c]
            y = pos[i, 1] + rot[i, 1, 0] * blade_pt[c, 0] + rot[i, 1, 1] * blade_pt[c, 1] \
                + rot[i, 1, 2] * blade_pt[c, 2]
            if y < low:
                low = y
                vy_low = vel[i, 1]
        diag[D_BLADE_PREV] = diag[D_BLADE_NOW]
        diag[D_BLADE_NOW] = low
        landed = stop_at_landing and low < 0.0 and vy_low < 0.0
        if step % out_every == 0 or landed:
            out_t[nrec] = t
            out_s[nrec] = s
            for i in range(n):
                for r in range(3):
                    out_pos[nrec, i, r] = pos[i, r]
                    out_vel[nrec, i, r] = vel[i, r]
                    out_angm[nrec, i, r] = angm[i, r]
                for r in range(4):
                    out_quat[nrec, i, r] = quat[i, r]
            for j in range(fs.shape[0]):
                for r in range(3):
                    out_fs[nrec, j, r] = fs[j, r]
                    out_fjoint[nrec, j, r] = fjoint[j, r]
            nrec += 1
        if landed:
            diag[D_LANDED] = 1.0
            break
    return nrec
