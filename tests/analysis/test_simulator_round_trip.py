"""The analysis reads the simulator's jumps with the simulator's own conventions.

A hominoid6 body flies 0.8 s in the distinct-element simulator (sim.simulation) under known joint
torques (sinusoids); its segment frames give the marker paths (a joint marker midway between the
two segments' end points, which the joint springs hold a millimetre or so apart).  The analysis of
those noise-free paths (100 Hz cut-off) must give back the torques the simulator applied, with the
contract's sign convention and joint names, and the simulator's CoM velocity.

With 0.5 mm of noise the cut-off must drop to about 25 Hz, and the simulated segments' joint-spring
vibrations above that make the moments miss by 15-28 % of their peak in this trial: a limit of the
simulated data (springs ringing), reported to the simulator's owner, not tested here.
"""
import numpy as np
import pytest

from sim.analysis import Athlete, MarkerSet, analyse_markers
from sim.body import build_body, standing_angles

simulation = pytest.importorskip("sim.simulation")

TORQUES = {"hip": (60, 1.5, 0.0), "knee": (40, 2.0, 1.0), "ankle": (20, 2.5, 2.0),
           "shoulder": (15, 1.7, 0.5), "elbow": (8, 2.2, 1.0)}  # N m, Hz, rad


def test_analysis_returns_the_simulated_torques():
    body = build_body("hominoid6", mass_kg=70, height_m=1.8, sex="male")
    angles = standing_angles(body)
    for name, deg in {"thigh": 20, "shank": -20, "upper_arm": 60, "forearm": 80}.items():
        angles[body.index(name)] += np.radians(deg)
    state = simulation.initial_state(body, angles, com_velocity=(6.0, 3.0), com_position=(0.0, 1.2))
    t = np.linspace(0, 0.8, 401)
    drive = simulation.TorqueDrive(t, {j: a * np.sin(2 * np.pi * f * t + p) for j, (a, f, p) in TORQUES.items()})
    run = simulation.simulate(body, state, drive, duration_s=0.8, output_hz=500.0, ground=None, joint_limits=None)
    points: dict[str, list] = {}
    for i, s in enumerate(body.segments):
        c, th = run.positions[:, i], run.angles[:, i]
        for name, p in s.points.items():
            d = np.asarray(p) - np.asarray(s.com_local)
            points.setdefault(name, []).append(
                c + np.stack([np.cos(th) * d[0] - np.sin(th) * d[1], np.sin(th) * d[0] + np.cos(th) * d[1]], 1))
    markers = {k: np.mean(v, axis=0) for k, v in points.items()}
    res = analyse_markers(MarkerSet.from_arrays(run.t, markers), Athlete(70.0, 1.8, "male"),
                          {"model": "hominoid6", "filter": {"cutoff_hz": 100.0}})
    assert [p.name for p in res.phases] == ["flight"]
    inner = slice(30, -30)
    for j in body.joint_names:
        ref = run.joint(j)["moment"]
        err = np.sqrt(np.mean((res.joint(j)[1] - ref)[inner] ** 2))
        assert err < 0.05 * np.abs(ref[inner]).max(), (j, err)  # measured 0.1-2.4 %
    v = res.kinematics.body_com_vel
    assert np.sqrt(np.mean(np.sum((v - run.com_velocity)[inner] ** 2, 1))) < 0.01 * np.hypot(6.0, 3.0)
