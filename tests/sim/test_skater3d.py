"""The 3-D distinct-element skater: body, kernels against NumPy, conservation laws, known solutions."""
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from sim import anthropometry as anth
from sim.skater3d import (VARIATIONS, build_skater, skater_jump, skater_jump_batch, validate_variations,
                          variation_defaults)
from sim.skater3d import integrate as integ
from sim.skater3d import kernels as K
from sim.skater3d import templates as T
from sim.skater3d.body3d import (Body3D, DE_LEVA_RADII_3D, Segment3D, pose, relative_rotations,
                                 segment_rotations, whole_body_inertia)
from sim.skater3d.integrate import (GRAVITY_M_S2, MAX_GAP_AT_8BW_M, SkaterModel, State, integrate_flight,
                                    skater_model, stable_time_step)
from sim.skater3d.result import whole_body

ATHLETE = dict(mass_kg=50.0, height_m=1.60, sex="female")


@pytest.fixture(scope="module")
def body():
    return build_skater(**ATHLETE)


@pytest.fixture(scope="module")
def triple(body):
    """A triple toe loop's take-off and model (arms tight from 0.08 s, open at 0.45 s)."""
    to = T.takeoff(body, "toe_loop", 3)
    return to, skater_model(body, to.q_open, to.q_tight)


def _py(f):
    """The plain-Python function behind a jitted kernel (itself where NUMBA_DISABLE_JIT=1)."""
    return getattr(f, "py_func", f)


def _rot(quat):
    return Rotation.from_quat(np.asarray(quat)[..., [1, 2, 3, 0]])


# ---------------------------------------------------------------------------------------------
# Body


@pytest.mark.parametrize("sex", anth.SEXES)
def test_3d_radii_share_the_transverse_column_with_the_planar_table(sex):
    for seg, (_, r_trans, _) in DE_LEVA_RADII_3D[sex].items():
        assert r_trans == anth.DE_LEVA_1996[sex][seg].r_gyration, seg


@pytest.mark.parametrize("sex", anth.SEXES)
def test_segments_carry_the_mass_and_physical_inertia_tensors(sex):
    b = build_skater(mass_kg=61.0, height_m=1.70, sex=sex)
    assert b.masses.sum() == pytest.approx(61.0, rel=1e-12)
    assert len(b.segments) == 9 and len(b.joints) == 8
    for s in b.segments:
        I1, I2, I3 = s.moments_kg_m2
        assert 0 < I1 <= I2 <= I3 and I1 + I2 >= I3 * (1 - 1e-12), s.name  # triangle inequality
        assert np.allclose(s.axes.T @ s.axes, np.eye(3)) and np.linalg.det(s.axes) == pytest.approx(1.0)


def test_posed_joints_coincide_and_standing_inertia_is_a_slender_body(body):
    for q_rel in T.postures(body):
        q, p = pose(body, q_rel)
        for j in body.joints:
            a = p[j.parent] + q[j.parent].apply(j.parent_point_m)
            c = p[j.child] + q[j.child].apply(j.child_point_m)
            assert np.linalg.norm(a - c) < 1e-12, j.name
    standing = relative_rotations(body, segment_rotations(body, {}))
    com, I_stand = whole_body_inertia(body, *pose(body, standing))
    assert com[1] == pytest.approx(0.55 * ATHLETE["height_m"], rel=0.05)  # CoM at ~55 % of stature
    # about the long axis an upright body has far less inertia than about the horizontal axes
    assert I_stand[1, 1] < 0.15 * min(I_stand[0, 0], I_stand[2, 2])


# ---------------------------------------------------------------------------------------------
# Kernels against a plain NumPy/SciPy reference step


def _reference_forces(model, pos, vel, quat, angm, fs, gprev, s, sdot, scheme, dt):
    R = _rot(quat).as_matrix()
    omega = np.einsum("nab,nb->na", R, np.einsum("nba,nb->na", R, angm) / model.inertia)
    force, torque = np.zeros_like(pos), np.zeros_like(pos)
    fs, gprev = fs.copy(), gprev.copy()
    for j in range(len(model.k)):
        a, c = model.jp[j], model.jc[j]
        ra, rc = R[a] @ model.ap[j], R[c] @ model.ac[j]
        g = pos[c] + rc - pos[a] - ra
        U = vel[c] + np.cross(omega[c], rc) - vel[a] - np.cross(omega[a], ra)
        if scheme == K.SCHEME_CORRECTED:
            fs[j] += model.k[j] * (g - gprev[j])
            la, lc = ra + g / 2, rc - g / 2
        else:
            fs[j] += model.k[j] * U * dt
            la, lc = ra, rc
        gprev[j] = g
        F = fs[j] + model.b[j] * U
        force[a] += F
        force[c] -= F
        torque[a] += np.cross(la, F)
        torque[c] -= np.cross(lc, F)
        q_des = _rot(quat[a]) * _rot(model.q_open[j]) * Rotation.from_rotvec(s * model.phi[j])
        e = (_rot(quat[c]) * q_des.inv()).as_rotvec()
        w = omega[c] - omega[a] - sdot * q_des.apply(model.phi[j])
        tau = -R[c] @ (model.Kb[j] @ (R[c].T @ e)) - R[c] @ (model.Db[j] @ (R[c].T @ w))
        torque[c] += tau
        torque[a] -= tau
    return force, torque, fs, gprev


def _reference_step(model, st, f, tau, fs, gprev, t, sched, dt, scheme):
    g = np.array([0.0, -GRAVITY_M_S2, 0.0])
    vel = st["vel"] + 0.5 * dt * (f / model.mass[:, None] + g)
    angm = st["angm"] + 0.5 * dt * tau
    pos = st["pos"] + dt * vel
    rots = []
    for i in range(len(model.mass)):
        r = _rot(st["quat"][i])
        for axis, h in ((0, dt / 2), (1, dt / 2), (2, dt), (1, dt / 2), (0, dt / 2)):
            pi = r.inv().apply(angm[i])
            r = r * Rotation.from_rotvec(h * pi[axis] / model.inertia[i, axis] * np.eye(3)[axis])
        rots.append(r)
    quat = np.array([np.roll(r.as_quat(), 1) for r in rots])
    quat *= np.sign(quat[:, :1] * st["quat"][:, :1] + (quat[:, 1:] * st["quat"][:, 1:]).sum(1, keepdims=True))
    s, sdot = _py(K._arm_schedule)(t + dt, sched)
    f, tau, fs, gprev = _reference_forces(model, pos, vel, quat, angm, fs, gprev, s, sdot, scheme, dt)
    vel = vel + 0.5 * dt * (f / model.mass[:, None] + g)
    angm = angm + 0.5 * dt * tau
    return dict(pos=pos, vel=vel, quat=quat, angm=angm, f=f, tau=tau, fs=fs)


def _random_state(body, model, rng):
    q, p = pose(body, T.postures(body)[0])
    quat = np.array([np.roll((Rotation.from_rotvec(rng.normal(0, 0.2, 3)) * qi).as_quat(), 1) for qi in q])
    return dict(pos=p + rng.normal(0, 1e-3, p.shape), vel=rng.normal(0, 1.0, p.shape), quat=quat,
                angm=rng.normal(0, 0.3, p.shape))


@pytest.mark.parametrize("scheme", [K.SCHEME_CORRECTED, K.SCHEME_PAPER])
def test_kernel_step_matches_numpy_reference_on_random_states(body, triple, scheme):
    _, model = triple
    rng = np.random.default_rng(7 + scheme)
    n, nj = len(model.mass), len(model.k)
    sched = np.array([0.0, 0.12, 0.8, 0.3, 0.12])  # arms moving in at t = 0.05 s
    dt, t0 = 4e-5, 0.05
    for _ in range(3):
        st = _random_state(body, model, rng)
        fs, gprev = rng.normal(0, 200.0, (nj, 3)), rng.normal(0, 1e-4, (nj, 3))
        f, tau = rng.normal(0, 50.0, (n, 3)), rng.normal(0, 5.0, (n, 3))
        ref = _reference_step(model, st, f, tau, fs, gprev, t0, sched, dt, scheme)
        pos, vel, quat, angm = (st[k].copy() for k in ("pos", "vel", "quat", "angm"))
        kf, ktau, kfs, kg, fj = f.copy(), tau.copy(), fs.copy(), gprev.copy(), np.zeros((nj, 3))
        diag = np.zeros(K.N_DIAG)
        diag[K.D_TIME] = t0
        outs = [np.zeros(1), np.zeros((1, n, 3)), np.zeros((1, n, 3)), np.zeros((1, n, 4)), np.zeros((1, n, 3)),
                np.zeros((1, nj, 3)), np.zeros((1, nj, 3)), np.zeros(1)]
        K._advance(1, 1, dt, scheme, np.array([0.0, -GRAVITY_M_S2, 0.0]), False, pos, vel, quat, angm, kf, ktau,
                  kfs, kg, fj, diag, np.zeros(nj), model.mass, model.inertia, model.jp, model.jc, model.ap,
                  model.ac, model.k, model.b, model.q_open, model.phi, model.Kb, model.Db, sched, model.blade_seg,
                  model.blade_pt, model.fwd_body, *outs)
        np.testing.assert_allclose(pos, ref["pos"], rtol=0, atol=1e-13)
        np.testing.assert_allclose(quat, ref["quat"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(vel, ref["vel"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(angm, ref["angm"], rtol=0, atol=1e-10)
        np.testing.assert_allclose(kfs, ref["fs"], rtol=1e-11, atol=1e-7)
        np.testing.assert_allclose(kf, ref["f"], rtol=1e-10, atol=1e-6)


@pytest.mark.parametrize("scheme", [K.SCHEME_CORRECTED, K.SCHEME_PAPER])
def test_joint_forces_have_no_net_force_and_only_the_paper_scheme_a_net_moment(body, triple, scheme):
    _, model = triple
    rng = np.random.default_rng(3)
    n, nj = len(model.mass), len(model.k)
    st = _random_state(body, model, rng)
    fs, gprev = rng.normal(0, 200.0, (nj, 3)), rng.normal(0, 1e-4, (nj, 3))
    f, tau, fj = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((nj, 3))
    K._joint_forces(st["pos"], st["vel"], st["quat"], st["angm"], model.inertia, model.jp, model.jc, model.ap,
                    model.ac, model.k, model.b, fs, gprev, model.q_open, model.phi, model.Kb, model.Db, 0.4, 2.0,
                    scheme, 4e-5, f, tau, fj, np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((12, 3)))
    scale = np.abs(f).max()
    assert scale > 100.0
    np.testing.assert_allclose(f.sum(0), 0.0, atol=1e-12 * scale)
    moment = (tau + np.cross(st["pos"], f)).sum(0)  # about the origin
    if scheme == K.SCHEME_CORRECTED:
        np.testing.assert_allclose(moment, 0.0, atol=1e-12 * scale)
    else:
        assert np.abs(moment).max() > 1e-3 * scale  # spring force off the gap, forces at two points


def test_arm_schedule_jitted_equals_python_and_is_continuous():
    sched = np.array([0.1, 0.12, 0.7, 0.2, 0.1])  # opens before the pull-in is complete
    t = np.linspace(0, 0.5, 2001)
    jit = np.array([K._arm_schedule(x, sched) for x in t])
    py = np.array([_py(K._arm_schedule)(x, sched) for x in t])
    np.testing.assert_allclose(jit, py, rtol=1e-14, atol=1e-15)
    assert np.abs(np.diff(jit[:, 0])).max() < 0.01 and jit[-1, 0] == 0.0 and jit[:, 0].max() < 0.7
    # ds/dt is the derivative of s (except at the instant opening interrupts the pull-in: a kink)
    away = np.abs(t - sched[3]) > 1e-3
    np.testing.assert_allclose(np.gradient(jit[:, 0], t)[away], jit[away, 1], atol=0.05)


# ---------------------------------------------------------------------------------------------
# Conservation in free flight


def _flight(triple, scheme="corrected", duration=0.7, dt=None):
    to, model = triple
    sched = np.array([0.08, 0.12, 1.0, 0.45, 0.12])  # pull in tight, open again: limbs move throughout
    return to, model, integrate_flight(model, to.state, sched, duration_s=duration, output_hz=200, dt=dt,
                                scheme=scheme, stop_at_landing=False)


def test_torque_free_flight_conserves_angular_momentum_and_flies_a_parabola(triple):
    to, model, tr = _flight(triple)
    wb = whole_body(model, tr)
    L = wb["L"]
    assert abs(L[0, 1]) > 15.0 and tr.arm_s.max() == pytest.approx(1.0)
    assert np.abs(L - L[0]).max() / np.linalg.norm(L[0]) < 1e-9
    t = tr.t[:, None]
    g = np.array([0.0, -GRAVITY_M_S2, 0.0])
    v0, c0 = wb["vcom"][0], wb["com"][0]
    assert np.abs(wb["vcom"] - (v0 + g * t)).max() / np.linalg.norm(v0) < 1e-10
    assert np.abs(wb["com"] - (c0 + v0 * t + 0.5 * g * t ** 2)).max() < 1e-10
    # the arms really moved the inertia about the spin axis
    assert wb["spin_inertia"].max() / wb["spin_inertia"].min() > 1.8


def test_paper_increment_scheme_drifts_angular_momentum(triple):
    to, model, tr = _flight(triple, scheme="paper")
    L = whole_body(model, tr)["L"]
    drift = np.abs(L - L[0]).max() / np.linalg.norm(L[0])
    assert drift > 1e-3  # the paper's eq 5 increment, end-point forces: first-order drift (0.8 %)


def test_joint_gaps_stay_under_a_millimetre_through_a_quad(body):
    to = T.takeoff(body, "lutz", 4)
    model = skater_model(body, to.q_open, to.q_tight)
    tr = integrate_flight(model, to.state, to.sched, duration_s=1.0)
    assert tr.landed
    gaps = np.linalg.norm(tr.spring_force, axis=-1) / model.k
    assert gaps.max() < 1e-3
    assert model.k[0] * MAX_GAP_AT_8BW_M == pytest.approx(8 * body.weight_n)


def test_free_flight_with_a_held_posture_keeps_its_energy(body):
    r = skater_jump(**ATHLETE, jump_type="waltz", rotations=0.5)
    e = r.kinetic_energy_j + r.potential_energy_j + r.joint_spring_energy_j
    assert np.abs(e - e[0]).max() / e[0] < 1e-4


# ---------------------------------------------------------------------------------------------
# Rigid-body rotation: the tennis-racket theorem against Euler's equations


def _rigid_body(moments):
    seg = Segment3D("box", 1.0, np.asarray(moments, float), np.eye(3), np.zeros(3), {})
    b = Body3D((seg,), (), 1.0, 1.0, "female")
    z3, zi = np.zeros((0, 3)), np.zeros(0, np.int64)
    return SkaterModel(b, np.array([1.0]), np.asarray(moments, float)[None], zi, zi, z3, z3, np.zeros(0), np.zeros(0),
                       np.zeros((0, 4)), z3, np.zeros((0, 3, 3)), np.zeros((0, 3, 3)), zi, z3, np.array([1.0, 0, 0]))


def _euler_rhs(_, w, I):
    return [(I[1] - I[2]) * w[1] * w[2] / I[0], (I[2] - I[0]) * w[2] * w[0] / I[1],
            (I[0] - I[1]) * w[0] * w[1] / I[2]]


@pytest.mark.parametrize("axis,stable", [(0, True), (1, False), (2, True)])
def test_rotation_about_the_intermediate_axis_is_unstable(axis, stable):
    I = np.array([0.2, 0.5, 0.9])
    w0 = np.full(3, 0.01)
    w0[axis] = 6.0
    model = _rigid_body(I)
    st = State(np.zeros((1, 3)), np.zeros((1, 3)), np.array([[1.0, 0, 0, 0]]), (I * w0)[None])
    tr = integrate_flight(model, st, np.array([9.0, 0.1, 0.0, 9.0, 0.1]), duration_s=6.0, output_hz=100, dt=2e-4,
                   stop_at_landing=False)
    R = _rot(tr.quat[:, 0]).as_matrix()
    w = np.einsum("sba,sb->sa", R, tr.angm[:, 0]) / I
    ref = solve_ivp(_euler_rhs, (0, tr.t[-1]), w0, t_eval=tr.t, args=(I,), rtol=1e-10, atol=1e-12, method="DOP853")
    np.testing.assert_allclose(w, ref.y.T, rtol=0, atol=2e-5 * np.linalg.norm(w0))
    # |L| in space is exact; the spin axis component tells stable from unstable
    np.testing.assert_allclose(np.linalg.norm(tr.angm[:, 0], axis=1), np.linalg.norm(I * w0), rtol=1e-13)
    if stable:
        assert np.abs(w[:, axis]).min() > 0.99 * w0[axis]
    else:
        assert w[:, axis].min() < -0.9 * w0[axis]  # it flips over


# ---------------------------------------------------------------------------------------------
# Spin physics of the jump


def test_pulling_the_arms_in_raises_the_spin_by_the_inertia_ratio(body, triple):
    to, model = triple
    sched = np.array([0.15, 0.12, 1.0, 5.0, 0.12])
    tr = integrate_flight(model, to.state, sched, duration_s=0.6, output_hz=200, stop_at_landing=False)
    wb = whole_body(model, tr)
    trunk_spin = wb["omega_seg"][:, 0, 1]
    before, after = (tr.t > 0.02) & (tr.t < 0.12), (tr.t > 0.45)
    L = wb["L"][0, 1]
    # rigid rotation in each held posture: ω = L / I about the spin axis, I from the simulated posture
    for sel in (before, after):
        np.testing.assert_allclose(trunk_spin[sel], L / wb["spin_inertia"][sel], rtol=1e-3)
    # and the ratio is that of the planned postures' inertia (arms out / tightest)
    ratio = trunk_spin[after].mean() / trunk_spin[before].mean()
    planned = T.spin_inertia(body, to.q_open) / T.spin_inertia(body, to.q_tight)
    assert planned > 2.0
    assert ratio == pytest.approx(planned, rel=0.02)


def _revs(jump_type, rotations, **variations):
    return skater_jump(**ATHLETE, jump_type=jump_type, rotations=rotations, variations=variations).metrics


def test_more_takeoff_angular_momentum_gives_more_revolutions():
    revs = [_revs("salchow", 2, takeoff_angular_momentum_scale=k)["revolutions"] for k in (0.8, 1.0, 1.2)]
    assert revs[0] < revs[1] < revs[2]
    assert revs[2] / revs[0] == pytest.approx(1.5, rel=0.02)  # same flight and postures: N ∝ L


def test_a_tighter_pull_in_gives_more_revolutions():
    m = [_revs("loop", 3, pull_in_tightness=x) for x in (0.3, 0.6, 1.0)]
    revs = [x["revolutions"] for x in m]
    assert revs[0] < revs[1] < revs[2]
    peaks = [x["peak_spin_rate_rev_s"] for x in m]
    assert peaks[0] < peaks[1] < peaks[2]


def test_a_free_leg_held_out_slows_the_spin_at_the_same_takeoff():
    base, leg = _revs("flip", 3), _revs("flip", 3, free_leg_angle_deg=40.0)
    assert leg["takeoff_angular_momentum_kg_m2_s"] == pytest.approx(base["takeoff_angular_momentum_kg_m2_s"], rel=1e-12)
    assert leg["min_spin_inertia_kg_m2"] > base["min_spin_inertia_kg_m2"]
    assert leg["revolutions"] < base["revolutions"] - 0.05


def test_higher_takeoff_gives_longer_flight_and_more_revolutions():
    lo, hi = (_revs("flip", 2, takeoff_vertical_velocity_m_s=v) for v in (2.5, 3.0))
    assert hi["flight_time_s"] > lo["flight_time_s"] and hi["revolutions"] > lo["revolutions"]
    # flight ends when the blade is back on the ice: the CoM is back at its take-off height
    assert hi["flight_time_s"] == pytest.approx(2 * 3.0 / GRAVITY_M_S2, abs=0.01)
    assert hi["jump_height_m"] == pytest.approx(3.0 ** 2 / (2 * GRAVITY_M_S2), rel=1e-9)


@pytest.mark.parametrize("athlete", [ATHLETE, dict(mass_kg=70.0, height_m=1.78, sex="male")])
def test_typical_waltz_jump_and_axel_land_their_nominal_turns(athlete):
    w, a = (skater_jump(**athlete, jump_type=j, rotations=n).metrics for j, n in (("waltz", 0.5), ("axel", 1.5)))
    assert w["revolutions"] == pytest.approx(0.5, abs=0.02)
    assert a["revolutions"] == pytest.approx(1.5, abs=0.05)
    assert 0.45 < w["flight_time_s"] < 0.55 and 0.5 < a["flight_time_s"] < 0.6
    assert a["landing_underrotation_deg"] < 90.0  # not "under-rotated" by the ISU's quarter turn


def test_a_triple_spins_at_a_typical_rate():
    m = _revs("lutz", 3)
    assert 5.0 < m["peak_spin_rate_rev_s"] < 7.0
    assert m["revolutions"] == pytest.approx(3.0, abs=0.1)
    assert 0.55 < m["flight_time_s"] < 0.7


# ---------------------------------------------------------------------------------------------
# API: validation, baseline identity, batches, progress


@pytest.mark.parametrize("variations,match", [
    ({"pull_in_tightness": 1.5}, r"pull_in_tightness.*0 to 1"),
    ({"takeoff_angular_momentum_scale": 3}, r"0.5 to 1.5"),
    ({"takeoff_vertical_velocity_m_s": -1}, r"0.5 to 5 m/s"),
    ({"spin_harder": 1}, r"unknown variation 'spin_harder'.*pull_in_tightness"),
    ({"pull_in_time_s": "soon"}, r"must be a finite number"),
    ({"pull_in_time_s": 0.4, "open_time_s": 0.2}, r"open_time_s.*must not be before"),
])
def test_bad_variations_are_refused_naming_the_range(variations, match):
    with pytest.raises(ValueError, match=match):
        validate_variations("toe_loop", 2, variations)


@pytest.mark.parametrize("jump_type,rotations,match", [
    ("triple_lindy", 3, "jump_type must be one of"), ("axel", 1.0, r"axel must be within 1.5 to 4.5"),
    ("lutz", 5, "within 1 to 4"), ("waltz", 1.5, "within 0.5 to 0.5")])
def test_bad_jumps_are_refused(jump_type, rotations, match):
    with pytest.raises(ValueError, match=match):
        validate_variations(jump_type, rotations, {})


def test_a_short_duration_stops_before_landing_without_landing_metrics():
    r = skater_jump(**ATHLETE, jump_type="loop", rotations=2, duration_s=0.2)
    assert not r.landed and r.t[-1] == pytest.approx(0.2)
    assert r.metrics["revolutions"] is None and r.metrics["flight_time_s"] is None
    assert r.metrics["jump_height_m"] > 0 and r.metrics["peak_spin_rate_rev_s"] > 1.0
    with pytest.raises(ValueError, match="duration_s must be within 0 to 3 s"):
        skater_jump(**ATHLETE, jump_type="loop", rotations=2, duration_s=-1)


def test_neutral_variations_give_the_baseline_bit_for_bit():
    base = skater_jump(**ATHLETE, jump_type="flip", rotations=2)
    same = skater_jump(**ATHLETE, jump_type="flip", rotations=2, variations=variation_defaults("flip", 2))
    assert set(variation_defaults("flip", 2)) == set(VARIATIONS)
    assert np.array_equal(base.com, same.com) and np.array_equal(base.spin_rate_rev_s, same.spin_rate_rev_s)
    assert base.metrics == same.metrics


def test_batch_equals_single_runs_and_reports_progress():
    variants = [{"pull_in_tightness": 0.5}, {"open_time_s": 0.4}, None]
    seen = []
    batch = skater_jump_batch(**ATHLETE, jump_type="salchow", rotations=2, variations=variants, workers=2,
                              progress=seen.append)
    assert seen == pytest.approx([1 / 3, 2 / 3, 1.0])
    for v, r in zip(variants, batch):
        single = skater_jump(**ATHLETE, jump_type="salchow", rotations=2, variations=v)
        assert np.array_equal(single.t, r.t) and np.array_equal(single.com, r.com)
        assert single.metrics == r.metrics
    with pytest.raises(ValueError, match="variant 1: .*pull_in_tightness"):
        skater_jump_batch(**ATHLETE, jump_type="salchow", rotations=2, variations=[{}, {"pull_in_tightness": 2}])


def test_result_arrays_are_named_and_progress_reaches_one():
    seen = []
    r = skater_jump(**ATHLETE, jump_type="axel", rotations=2.5, output_hz=50, progress=seen.append)
    n = len(r.t)
    assert r.landed and r.t[-1] == pytest.approx(r.metrics["flight_time_s"], abs=r.dt_s)
    assert r.com.shape == (n, 3) and r.points["blade_left"].shape == (n, 3)
    assert set(r.segments) == set(build_skater(**ATHLETE).segment_names)
    assert set(r.joint_force_n) == {"shoulder_left", "shoulder_right", "elbow_left", "elbow_right", "hip_left",
                                    "hip_right", "knee_left", "knee_right"}
    assert seen == sorted(seen) and seen[-1] == 1.0
    # the kernel's every-step peak of the whole-body spin brackets the sampled series' peak
    sampled = np.abs(r.spin_rate_rev_s).max()
    assert sampled <= r.metrics["peak_spin_rate_rev_s"] * (1 + 1e-12) <= sampled * 1.01
    sticks = r.stick_figure()
    assert sticks.shape == (n, 14, 2, 3)
    # points of one rigid segment keep their distance (wrist and hand of the forearm)
    fore = np.linalg.norm(r.points["hand_left"] - r.points["wrist_left"], axis=1)
    np.testing.assert_allclose(fore, fore[0], rtol=1e-12)
    doc = json.loads(json.dumps(r.as_contract()))
    assert len(doc["t"]) == n and len(doc["com"]["vy"]) == n and len(doc["joints"]["elbow_left"]["fz"]) == n
    assert doc["metrics"]["revolutions"] == r.metrics["revolutions"] and doc["segments"]["trunk"]["qw"][0] == \
        r.segments["trunk"]["quaternion"][0, 0]
    assert r.heading_rev[-1] == pytest.approx(r.metrics["revolutions"], abs=0.01)
    assert r.metrics["landing_underrotation_deg"] == pytest.approx(
        max(0.0, 360 * (2.5 - r.metrics["revolutions"])))
    # a forward take-off lands backwards: axels turn half a revolution more than their integer part
    assert r.takeoff["heading_deg"] == 0.0 and T.takeoff(build_skater(**ATHLETE), "loop", 2).heading_rad == math.pi


def test_time_step_above_the_stability_limit_is_refused(triple, monkeypatch):
    to, model = triple
    limit = stable_time_step(model, to.state.quat)
    assert 1e-5 < limit < 1e-3
    with pytest.raises(ValueError, match="stability limit"):
        integrate_flight(model, to.state, to.sched, duration_s=0.1, dt=1.01 * limit)
    # just under the limit the run stays bounded, 30 % above it blows up: the limit is real, not a guess
    tr = integrate_flight(model, to.state, to.sched, duration_s=0.3, dt=0.9 * limit, stop_at_landing=False)
    assert np.isfinite(tr.pos).all() and np.abs(tr.vel).max() < 30.0
    monkeypatch.setattr(integ, "stable_time_step", lambda *_: 1.0)
    with pytest.raises(FloatingPointError, match=r"unstable at t = .* joint '\w+' gap"):
        integrate_flight(model, to.state, to.sched, duration_s=0.3, dt=1.3 * limit, stop_at_landing=False)
