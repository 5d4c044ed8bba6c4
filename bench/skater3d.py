"""Speed of the 3-D skater: wall time per simulated second and per segment-step, batches.

Run ``.venv/bin/python bench/skater3d.py [--variants 100] [--workers 2]`` (or ``-m bench.skater3d``
from the repository root), like the other benches.  Prints figures and
the ratios against baselines measured in the same run: the same kernel run as plain Python
(``_advance.py_func``) and the batch on one thread.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

# the repository first, so that ``import sim`` finds the package and not bench/sim.py beside this file
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sim.skater3d import build_skater, skater_jump, skater_jump_batch  # noqa: E402
from sim.skater3d import kernels as K
from sim.skater3d import templates as T
from sim.skater3d.integrate import GRAVITY_M_S2, integrate_flight, skater_model

ATHLETE = dict(mass_kg=50.0, height_m=1.60, sex="female")


def _best(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def _python_kernel_s_per_step(model, to, steps=20):
    """Seconds per step of the same kernel interpreted as plain Python (numba's py_func)."""
    s = to.state.copy()
    n, nj = len(model.mass), len(model.k)
    f, tau, fs, gp, fj = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((nj, 3)), np.zeros((nj, 3)), np.zeros((nj, 3))
    diag = np.zeros(K.N_DIAG)
    outs = [np.zeros(1), np.zeros((1, n, 3)), np.zeros((1, n, 3)), np.zeros((1, n, 4)), np.zeros((1, n, 3)),
            np.zeros((1, nj, 3)), np.zeros((1, nj, 3)), np.zeros(1)]
    t0 = time.perf_counter()
    K._advance.py_func(steps, steps, 4e-5, 0, np.array([0.0, -GRAVITY_M_S2, 0.0]), False, s.pos, s.vel, s.quat,
                      s.angm, f, tau, fs, gp, fj, diag, np.zeros(nj), model.mass, model.inertia, model.jp, model.jc,
                      model.ap, model.ac, model.k, model.b, model.q_open, model.phi, model.Kb, model.Db, to.sched,
                      model.blade_seg, model.blade_pt, model.fwd_body, *outs)
    return (time.perf_counter() - t0) / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--variants", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"skater3d bench  (cores: {os.cpu_count()}, load average {load}: figures are only as quiet as the machine)")

    t0 = time.perf_counter()
    skater_jump(**ATHLETE, jump_type="waltz", rotations=0.5)
    print(f"first call (warm numba cache or compile): {time.perf_counter() - t0:8.3f} s")

    body = build_skater(**ATHLETE)
    to = T.takeoff(body, "toe_loop", 3)
    model = skater_model(body, to.q_open, to.q_tight)
    duration = 1.0
    wall, tr = _best(lambda: integrate_flight(model, to.state, to.sched, duration_s=duration, stop_at_landing=False))
    steps = int(round(duration / tr.dt))
    seg_steps = steps * len(model.mass)
    print(f"kernel alone, 1 simulated s ({len(model.mass)} segments, {len(model.k)} joints, dt = {tr.dt * 1e6:.1f} µs, "
          f"{steps} steps):")
    print(f"  wall per simulated second      {wall:8.4f} s   ({duration / wall:7.1f} simulated s per wall s)")
    print(f"  per step                       {wall / steps * 1e9:8.0f} ns")
    print(f"  per segment-step               {wall / seg_steps * 1e9:8.0f} ns")
    py = _python_kernel_s_per_step(model, to)
    print(f"  same kernel as plain Python    {py * 1e9:8.0f} ns per step   -> jit speed-up x{py / (wall / steps):.0f}")

    wall_jump, r = _best(lambda: skater_jump(**ATHLETE, jump_type="toe_loop", rotations=3), repeat=3)
    print(f"one whole triple toe loop (take-off, {r.metrics['flight_time_s']:.3f} s flight, metrics): "
          f"{wall_jump * 1e3:8.1f} ms")

    rng = np.random.default_rng(1)
    variants = [{"pull_in_tightness": float(x), "takeoff_angular_momentum_scale": float(y)}
                for x, y in zip(rng.uniform(0.3, 1.0, args.variants), rng.uniform(0.8, 1.2, args.variants))]
    t1, res1 = _best(lambda: skater_jump_batch(**ATHLETE, jump_type="lutz", rotations=3, variations=variants,
                                               workers=1), repeat=1)
    tn, resn = _best(lambda: skater_jump_batch(**ATHLETE, jump_type="lutz", rotations=3, variations=variants,
                                               workers=args.workers), repeat=1)
    same = all(np.array_equal(a.com, b.com) and a.metrics == b.metrics for a, b in zip(res1, resn))
    revs = np.array([x.metrics["revolutions"] for x in resn])
    print(f"batch of {args.variants} triple-lutz variants (pull-in tightness 0.3-1, L x0.8-1.2):")
    print(f"  1 thread                       {t1:8.3f} s   ({t1 / args.variants * 1e3:6.1f} ms per variant)")
    print(f"  {args.workers} threads                      {tn:8.3f} s   ({tn / args.variants * 1e3:6.1f} ms per variant)"
          f"   -> x{t1 / tn:.2f} vs 1 thread; bit-identical: {same}")
    print(f"  revolutions over the batch     {revs.min():.2f} … {revs.max():.2f}")


if __name__ == "__main__":
    main()
