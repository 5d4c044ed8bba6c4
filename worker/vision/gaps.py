"""Short gaps in a trajectory filled by cubic spline and flagged; longer ones stay empty (NaN)."""
from __future__ import annotations

import numpy as np
from scipy.interpolate import make_interp_spline

SPLINE_SUPPORT = 4          # measured samples used on each side of a gap


def fill_gaps(xy: np.ndarray, quality: np.ndarray, max_gap: int = 10,
              bounds: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fill interior gaps of at most ``max_gap`` frames; return ``(xy, quality, interpolated)``.

    ``xy`` is (frames, markers, 2) px with NaN where a marker was not seen. A gap is filled by a
    cubic spline through up to ``SPLINE_SUPPORT`` measured samples on each side; a gap at the start
    or the end of the clip, a longer one, or one whose fill leaves the image (``bounds = (width,
    height)``: the marker went out of frame) stays NaN. Filled samples get half the lower quality of
    the two samples bracketing the gap, and ``interpolated`` True.
    """
    xy, quality = xy.copy(), quality.copy()
    frames, markers = xy.shape[:2]
    interpolated = np.zeros((frames, markers), bool)
    if max_gap <= 0:
        return xy, quality, interpolated
    for k in range(markers):
        seen = np.isfinite(xy[:, k, 0])
        seen_idx = np.flatnonzero(seen)
        if seen_idx.size < 2:
            continue
        for start, stop in _gaps(seen):
            if stop - start > max_gap or start == 0 or stop == frames:
                continue
            before = seen_idx[seen_idx < start][-SPLINE_SUPPORT:]
            after = seen_idx[seen_idx >= stop][:SPLINE_SUPPORT]
            support = np.concatenate([before, after])
            gap = np.arange(start, stop)
            if support.size >= 4:
                fill = make_interp_spline(support, xy[support, k], k=3)(gap)    # not-a-knot, as CubicSpline
            else:
                fill = np.stack([np.interp(gap, support, xy[support, k, c]) for c in range(2)], axis=1)
            if bounds is not None and (np.any(fill < -0.5) or np.any(fill[:, 0] > bounds[0] - 0.5)
                                       or np.any(fill[:, 1] > bounds[1] - 0.5)):
                continue
            xy[gap, k] = fill
            quality[gap, k] = 0.5 * min(quality[start - 1, k], quality[stop, k])
            interpolated[gap, k] = True
    return xy, quality, interpolated


def _gaps(seen: np.ndarray) -> list[tuple[int, int]]:
    """Runs ``[start, stop)`` of False in a boolean array."""
    edges = np.diff(np.concatenate([[1], seen.astype(np.int8), [1]]))
    return list(zip(np.flatnonzero(edges == -1), np.flatnonzero(edges == 1)))
