"""Before an extraction is queued: is there a blob of each marker's colour near its seed?

A light check on the seed frame only (threshold, connected components), so that a misplaced seed
answers 422 at once instead of failing a job later; the worker's detector does the real work.
"""
from __future__ import annotations

import cv2
import numpy as np

SEED_RADIUS_PX = 25.0       # the worker's tracker searches the same radius (TrackingSettings.seed_radius_px)
MIN_MARKER_PIXELS = 6


def hsv_in_range(hsv: np.ndarray, low, high) -> np.ndarray:
    """255 where an HSV image lies in [low, high]; hue wraps through 0 when low H > high H."""
    if low[0] <= high[0]:
        return cv2.inRange(hsv, tuple(low), tuple(high))
    return cv2.bitwise_or(cv2.inRange(hsv, tuple(low), (179, high[1], high[2])),
                          cv2.inRange(hsv, (0, low[1], low[2]), tuple(high)))


def markers_missing(frame_bgr: np.ndarray, colours: dict[str, tuple], seeds: dict[str, tuple[float, float] | None],
                    radius_px: float = SEED_RADIUS_PX) -> list[str]:
    """Names of the markers with no blob of their colour within ``radius_px`` of their seed (or, for a
    seed of None, anywhere in the frame)."""
    height, width = frame_bgr.shape[:2]
    missing = []
    for name, seed in seeds.items():
        low, high = colours[name]
        if seed is None:
            x0, y0, x1, y1 = 0, 0, width, height
        else:
            x, y = seed
            r = int(np.ceil(radius_px)) + 8
            x0, y0 = max(int(x) - r, 0), max(int(y) - r, 0)
            x1, y1 = min(int(x) + r + 1, width), min(int(y) + r + 1, height)
        if x1 <= x0 or y1 <= y0:
            missing.append(name)
            continue
        mask = hsv_in_range(cv2.cvtColor(frame_bgr[y0:y1, x0:x1], cv2.COLOR_BGR2HSV), low, high)
        count, _, stats, centres = cv2.connectedComponentsWithStats(mask, connectivity=8)
        near = [k for k in range(1, count) if stats[k, cv2.CC_STAT_AREA] >= MIN_MARKER_PIXELS
                and (seed is None or np.hypot(centres[k, 0] + x0 - seed[0], centres[k, 1] + y0 - seed[1]) <= radius_px)]
        if not near:
            missing.append(name)
    return missing
