"""The tracker's per-frame work, compiled: predict, search each marker's window, gate, assign, update.

``Tracker`` (track.py) keeps every marker's state in plain arrays (index ``k``) and calls
``track_step`` once per frame. The kernel predicts each tracked marker at constant velocity,
searches a window around the prediction (``detect._find_blobs_kernel``), collects the blobs of each
colour (the group's *candidates*), and measures every candidate against every tracked marker of
that colour: distance to the prediction and whether it passes the gate and the area check.

Where no candidate passes for two markers at once, the minimum-total-cost assignment is each
marker's nearest passing candidate, and the kernel makes it. A group where one candidate passes for
two markers is handed back (``NEEDS_ASSIGNMENT``) for ``scipy.optimize.linear_sum_assignment`` on
the distances the kernel left in ``dist``; either way ``record_assigned`` writes the result. A
group with lost markers due for a whole-frame search is handed back too (``NEEDS_SEARCH``). When
nothing is handed back the kernel also updates the states (``update_states``); otherwise the caller
does, after finishing the frame.

State arrays (``m`` markers): ``samples`` (m, history, 3) recent detections ``(step, x, y)`` oldest
first with ``n_samples`` of them, ``velocity`` (m, 2) px per step (least-squares slope of the
samples), ``areas`` (m, AREA_HISTORY) a ring of recent blob areas with ``n_areas`` and
``area_next``, ``typical_area`` their median (px²), ``radius`` that of a disc of that area (px),
``missed`` frames since the last detection, ``restart`` (found again after a loss: the next sample
starts the motion afresh).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from worker.vision.detect import _RING_REACH, BLOB_MARGIN_PX, _find_blobs_kernel

AREA_HISTORY = 15           # blob areas in a marker's median area
MAX_CANDIDATES = 64         # distinct blobs of one colour kept per frame (a marker's few windows hold a handful)
NEEDS_ASSIGNMENT, NEEDS_SEARCH = 1, 2

# Indices into the ``cfg`` array of settings (see ``tracker_config``).
GATE, GROWTH, SEED_RADIUS, PREDICT, AREA_LO, AREA_HI, MIN_AREA, MAX_AREA, MIN_FILL, MAX_ASPECT, \
    REACQUIRE_EVERY, MARGIN, RING_REACH = range(13)


def tracker_config(settings) -> np.ndarray:
    """A ``TrackingSettings`` as the kernels read it (``cfg``), with ``find_blobs``' shape checks."""
    cfg = np.zeros(13)
    cfg[[GATE, GROWTH, SEED_RADIUS, PREDICT, AREA_LO, AREA_HI, MIN_AREA, MAX_AREA, MIN_FILL, MAX_ASPECT,
         REACQUIRE_EVERY, MARGIN, RING_REACH]] = [
        settings.gate_px, settings.gate_growth_px, settings.seed_radius_px, settings.predict_frames,
        settings.area_ratio[0], settings.area_ratio[1], settings.min_area_px, 5000.0, 0.3, 3.5,
        settings.reacquire_every, BLOB_MARGIN_PX, _RING_REACH]
    return cfg


@njit(cache=True, nogil=True)
def prediction(samples, n_samples, velocity, k, step):
    """Constant-velocity prediction (x, y) px of marker ``k`` at ``step``."""
    last = n_samples[k] - 1
    dt = step - samples[k, last, 0]
    return samples[k, last, 1] + velocity[k, 0] * dt, samples[k, last, 2] + velocity[k, 1] * dt


@njit(cache=True, nogil=True)
def gate_of(cfg, n_samples, missed, k):
    """Largest accepted distance from the prediction (px): ``gate_px`` widened by ``gate_growth_px``
    per missed frame; as wide as the seed search while the velocity is unknown (one sample)."""
    gate = cfg[GATE] + cfg[GROWTH] * missed[k]
    return gate if n_samples[k] > 1 else max(gate, cfg[SEED_RADIUS])


@njit(cache=True, nogil=True)
def add_sample(samples, n_samples, velocity, restart, k, step, x, y):
    """Append a detection to marker ``k``'s samples and refit its velocity (least squares)."""
    if restart[k]:
        n_samples[k] = 0
        restart[k] = False
    history = samples.shape[1]
    n = n_samples[k]
    if n == history:
        for i in range(history - 1):
            samples[k, i, 0], samples[k, i, 1], samples[k, i, 2] = samples[k, i + 1, 0], samples[k, i + 1, 1], samples[k, i + 1, 2]
        n -= 1
    samples[k, n, 0], samples[k, n, 1], samples[k, n, 2] = step, x, y
    n += 1
    n_samples[k] = n
    if n < 2:
        velocity[k, 0], velocity[k, 1] = 0.0, 0.0
        return
    mt = mx = my = 0.0
    for i in range(n):
        mt, mx, my = mt + samples[k, i, 0], mx + samples[k, i, 1], my + samples[k, i, 2]
    mt, mx, my = mt / n, mx / n, my / n
    stt = sxt = syt = 0.0
    for i in range(n):
        dt = samples[k, i, 0] - mt
        stt, sxt, syt = stt + dt * dt, sxt + dt * (samples[k, i, 1] - mx), syt + dt * (samples[k, i, 2] - my)
    velocity[k, 0], velocity[k, 1] = sxt / stt, syt / stt


@njit(cache=True, nogil=True)
def add_area(areas, n_areas, area_next, typical_area, radius, k, area):
    """Add a blob area (px²) to marker ``k``'s ring; its typical area is the median of the ring."""
    areas[k, area_next[k]] = area
    area_next[k] = (area_next[k] + 1) % areas.shape[1]
    n_areas[k] = min(n_areas[k] + 1, areas.shape[1])
    typical_area[k] = np.median(areas[k, :n_areas[k]])
    radius[k] = math.sqrt(typical_area[k] / math.pi)


@njit(cache=True, nogil=True)
def update_states(step, out_xy, out_area, row, samples, n_samples, velocity, restart, areas, n_areas, area_next,
                  typical_area, radius, missed):
    """After a frame: each marker found gets its sample and area, the others one more missed frame."""
    for k in range(out_xy.shape[1]):
        x = out_xy[row, k, 0]
        if np.isfinite(x):
            add_sample(samples, n_samples, velocity, restart, k, step, x, out_xy[row, k, 1])
            add_area(areas, n_areas, area_next, typical_area, radius, k, out_area[row, k])
            missed[k] = 0
        else:
            missed[k] += 1


@njit(cache=True, nogil=True)
def record_assigned(tracked, chosen, group, cand, dist, gate, radius, out_xy, out_area, out_contrast, out_residual, row):
    """Write the assignment ``chosen[i]`` (candidate column, -1 none) of each ``tracked[i]`` marker.

    A candidate also within reach (2 radii + gate) of an unmatched marker of its colour may be the
    two markers merged, and is given to neither.
    """
    n = tracked.shape[0]
    for i in range(n):
        j = chosen[i]
        if j < 0:
            continue
        merged = False
        for i2 in range(n):
            k2 = tracked[i2]
            if i2 != i and chosen[i2] < 0 and dist[k2, j] < 2.0 * radius[k2] + gate[k2]:
                merged = True
        if merged:
            continue
        k = tracked[i]
        out_xy[row, k, 0], out_xy[row, k, 1] = cand[group, j, 0], cand[group, j, 1]
        out_area[row, k], out_contrast[row, k] = cand[group, j, 2], cand[group, j, 3]
        out_residual[row, k] = dist[k, j] / gate[k]


@njit(cache=True, nogil=True)
def _touch(frame, windows):
    """Sum of one byte of every cache line (64 bytes) of each window ``(x0, y0, x1, y1)`` of a BGR
    ``frame``: independent loads, so that the memory fetches overlap instead of stalling the
    detection one after another (on a frame not yet in the cache, a fifth less time in all)."""
    total = 0
    for k in range(windows.shape[0]):
        x0, y0, x1, y1 = windows[k, 0], windows[k, 1], windows[k, 2], windows[k, 3]
        if x1 <= x0:
            continue
        for y in range(y0, y1):
            for i in range(3 * x0, 3 * x1, 64):
                total += frame[y, i // 3, i % 3]
            total += frame[y, x1 - 1, 2]
    return total


@njit(cache=True, nogil=True)
def track_step(frame, step, lows, highs, wraps, weights, order, group_start, cfg, near_off, apart_off, sdiv, hdiv,
               samples, n_samples, velocity, restart, areas, n_areas, area_next, typical_area, radius, missed,
               out_xy, out_area, out_contrast, out_residual, row, cand, n_cand, dist, allowed, gate, needs):
    """Detect every marker in ``frame`` (step ``step`` from the seed), into row ``row`` of the outputs.

    ``order`` lists the markers grouped by colour, group ``g`` being ``order[group_start[g]:
    group_start[g + 1]]``. Fills ``cand`` (groups, MAX_CANDIDATES, 5) [x, y, area, contrast, at
    image edge] with ``n_cand`` per group, ``dist`` and ``allowed`` (markers, MAX_CANDIDATES) and
    ``gate`` (markers,), and ``needs`` (groups,) with the work left to the caller per group (NEEDS_*
    bits, 0 none). Returns whether any is left (the states are then not updated yet).
    """
    height, width = frame.shape[0], frame.shape[1]
    n_groups = group_start.shape[0] - 1
    needs[:] = 0
    for k in range(out_xy.shape[1]):
        out_xy[row, k, 0] = out_xy[row, k, 1] = np.nan
        out_area[row, k] = out_contrast[row, k] = out_residual[row, k] = np.nan
    # Each tracked marker's search window around its prediction. A frame fresh from the decoder is
    # not in the cache: the windows' memory is fetched first, all at once (``_touch``).
    windows = np.zeros((out_xy.shape[1], 4), np.int64)
    for k in range(out_xy.shape[1]):
        if missed[k] <= cfg[PREDICT]:
            px, py = prediction(samples, n_samples, velocity, k, step)
            gate[k] = gate_of(cfg, n_samples, missed, k)
            half = gate[k] + radius[k] + cfg[MARGIN]
            windows[k, 0], windows[k, 1] = max(int(px - half), 0), max(int(py - half), 0)
            windows[k, 2], windows[k, 3] = min(int(px + half) + 1, width), min(int(py + half) + 1, height)
    touched = _touch(frame, windows)
    tracked = np.empty(order.shape[0], np.int64)
    chosen = np.empty(order.shape[0], np.int64)
    for g in range(n_groups):
        n_tracked, nc = 0, 0
        lost = False
        for idx in range(group_start[g], group_start[g + 1]):
            k = order[idx]
            if missed[k] > cfg[PREDICT]:
                lost = True
                continue
            tracked[n_tracked] = k
            n_tracked += 1
            x0, y0, x1, y1 = windows[k, 0], windows[k, 1], windows[k, 2], windows[k, 3]
            if x1 - x0 < 3 or y1 - y0 < 3:
                continue
            found = _find_blobs_kernel(frame, x0, y0, x1, y1, lows[k], highs[k], wraps[k], weights[k], cfg[MIN_AREA],
                                       cfg[MAX_AREA], cfg[MIN_FILL], cfg[MAX_ASPECT], int(cfg[MARGIN]), near_off,
                                       int(cfg[RING_REACH]), apart_off, sdiv, hdiv)
            for b in range(found.shape[0]):
                seen = False
                for j in range(nc):      # a blob in the windows of two markers counts once
                    if abs(found[b, 0] - cand[g, j, 0]) < 0.5 and abs(found[b, 1] - cand[g, j, 1]) < 0.5:
                        seen = True
                if not seen and nc < MAX_CANDIDATES:
                    cand[g, nc, :] = found[b, :]
                    nc += 1
        n_cand[g] = nc
        if lost and step % int(cfg[REACQUIRE_EVERY]) == 0:
            needs[g] |= NEEDS_SEARCH
        if nc == 0 or n_tracked == 0:
            continue
        # Distances to the predictions, and which candidates pass each marker's gate and area check.
        for i in range(n_tracked):
            k = tracked[i]
            px, py = prediction(samples, n_samples, velocity, k, step)
            for j in range(nc):
                d = math.hypot(cand[g, j, 0] - px, cand[g, j, 1] - py)
                ratio = cand[g, j, 2] / typical_area[k]
                dist[k, j] = d
                allowed[k, j] = d <= gate[k] and cand[g, j, 4] == 0.0 and cfg[AREA_LO] <= ratio <= cfg[AREA_HI]
        shared = False
        for j in range(nc):
            takers = 0
            for i in range(n_tracked):
                if allowed[tracked[i], j]:
                    takers += 1
            shared = shared or takers > 1
        if shared:
            needs[g] |= NEEDS_ASSIGNMENT
            continue
        for i in range(n_tracked):
            k = tracked[i]
            best = -1
            for j in range(nc):
                if allowed[k, j] and (best < 0 or dist[k, j] < dist[k, best]):
                    best = j
            chosen[i] = best
        record_assigned(tracked[:n_tracked], chosen[:n_tracked], g, cand, dist, gate, radius, out_xy, out_area,
                        out_contrast, out_residual, row)
    left = needs.any() or touched < 0     # (never negative: using the sum keeps the fetch from being optimised away)
    if not left:
        update_states(step, out_xy, out_area, row, samples, n_samples, velocity, restart, areas, n_areas, area_next,
                      typical_area, radius, missed)
    return left
