"""Marker extraction from a clip: seed, track forwards and backwards, fill short gaps.

Frames are decoded one at a time (forwards in a background thread, backwards in small chunks), so
memory does not grow with the clip's length; only the (frames x markers) result arrays do.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from worker.vision.decode import FrameReader, frame_times, iter_frames_backwards, probe, variable_rate_warning
from worker.vision.errors import ExtractionRequestError
from worker.vision.gaps import fill_gaps
from worker.vision.track import (Detections, MarkerSpec, Tracker, TrackingSettings, implausible_areas,
                                 sample_quality, seed_detections)

Progress = Callable[[int, int], None]      # (frames done, frames in all)


@dataclass
class MarkerTracks:
    """Marker trajectories in image pixels, one row per frame (NaN where a marker was not seen)."""

    names: list[str]
    capture_fps: float
    xy_px: np.ndarray             # (frames, markers, 2) px, OpenCV convention (pixel centres at integers)
    quality: np.ndarray           # (frames, markers) 0-1, 0 where not seen
    interpolated: np.ndarray      # (frames, markers) bool
    width: int
    height: int
    warnings: list[str] = field(default_factory=list)

    @property
    def frames(self) -> int:
        return self.xy_px.shape[0]

    @property
    def t(self) -> np.ndarray:
        """Time of each frame (s), from the capture rate."""
        return frame_times(self.frames, self.capture_fps)


def extract_markers(path: str, specs: list[MarkerSpec], *, capture_fps: float, seed_frame: int = 0,
                    seeds: dict[str, tuple[float, float]] | None = None, max_gap: int = 10,
                    settings: TrackingSettings = TrackingSettings(),
                    progress: Progress | None = None) -> MarkerTracks:
    """Track ``specs`` through the clip at ``path``; times come from ``capture_fps`` (frames/s).

    Raises ExtractionRequestError (before the long work) when the seed frame is past the end or a
    marker is not found at its seed, UnreadableClipError when the clip cannot be decoded.
    """
    if capture_fps <= 0:
        raise ExtractionRequestError("capture_fps must be positive", field="capture_fps")
    info = probe(path)
    if info.frames and seed_frame >= info.frames:
        raise ExtractionRequestError(f"seed_frame {seed_frame} is past the clip's last frame {info.frames - 1}",
                                     field="seed_frame", code="seed_frame_out_of_range")
    expected = max(info.frames, seed_frame + 1)
    done = 0

    def tick() -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, max(expected, done))

    # Forwards from the seed frame to the end, into rows indexed by frame (grown if the container
    # announced too few frames).
    m = len(specs)
    found = Detections.empty(expected, m)
    reader = FrameReader(path, start=seed_frame)
    frames = iter(reader)
    try:
        first = next(frames, None)
        if first is None:
            raise ExtractionRequestError(f"seed frame {seed_frame} cannot be decoded from the clip",
                                         field="seed_frame", code="seed_frame_out_of_range")
        seed_image = first[1]
        seed_blobs = seed_detections(seed_image, specs, seeds, settings)
        for k, blob in enumerate(seed_blobs):
            found.record(seed_frame, k, blob, 0.0)
        tick()
        forward_tracker = Tracker(specs, seed_blobs, seed_image.shape, settings)
        for index, frame in frames:
            if index >= found.frames:
                found = found.resized(2 * found.frames)
            forward_tracker.step(frame, found, index)
            tick()
        n_frames = seed_frame + len(reader.container_ms)
    finally:
        frames.close()
    found = found.resized(n_frames)

    # Backwards from the seed frame to the first, starting with the velocity seen just after the seed.
    ambiguous = set(forward_tracker.ambiguous)
    if seed_frame > 0:
        prior = [(-1, *found.xy[seed_frame + 1, k]) if n_frames > seed_frame + 1 else None for k in range(m)]
        backward_tracker = Tracker(specs, seed_blobs, seed_image.shape, settings, prior=prior)
        for index, frame in iter_frames_backwards(path, seed_frame, 0):
            backward_tracker.step(frame, found, index)
            tick()
        ambiguous |= backward_tracker.ambiguous
    if progress is not None:
        progress(n_frames, n_frames)
    xy, area, contrast, residual = found.xy, found.area, found.contrast, found.residual

    # Against the marker's own size over the whole clip, a blob too small was partly hidden (also in
    # the seed frame) and one too large was two merged: neither is a measurement.
    wrong_size = implausible_areas(area, settings.area_ratio)
    xy[wrong_size] = np.nan
    area[wrong_size] = np.nan
    quality = sample_quality(area, contrast, residual)
    filled, quality, interpolated = fill_gaps(xy, quality, max_gap, bounds=(info.width, info.height))
    warnings = []
    if (w := variable_rate_warning(reader.container_ms)) is not None:
        warnings.append(w)
    if info.frames and info.frames != n_frames:
        warnings.append(f"the container announces {info.frames} frames but {n_frames} were decoded")
    for names in sorted(ambiguous):
        warnings.append(f"markers {' and '.join(names)} were lost together where they overlapped and cannot be told "
                        "apart again: they stay null from there (seed another extraction after that point)")
    for k, spec in enumerate(specs):
        share = np.isfinite(filled[:, k, 0]).mean()
        if share < 0.5:
            warnings.append(f"marker {spec.name!r} was found in only {100 * share:.0f}% of the frames")
    return MarkerTracks([s.name for s in specs], float(capture_fps), filled, quality, interpolated,
                        info.width, info.height, warnings)
