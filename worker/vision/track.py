"""Seeded multi-marker tracking: predict, search a window, assign by minimum total cost.

Each marker starts from its detection in the seed frame. In every following frame (forwards to the
end, then backwards from the seed to the first frame) each marker's position is predicted at constant
velocity (least-squares slope of its last few samples), blobs of its colour are searched for in a
window around the prediction, and the markers of one colour are matched to the blobs by minimum
total distance to the predictions, with a gate: where no blob passes the gate of two markers that
is each marker's nearest blob (decided in the compiled per-frame step, ``tracking_kernels``),
otherwise ``scipy.optimize.linear_sum_assignment`` decides. A blob
within reach of two markers of one colour (the two have merged, e.g. knees crossing) is given to
neither; a blob of the wrong size (a merged pair, a marker half hidden) is not a marker. A marker
not found stays ``NaN`` in that frame; one lost for longer than ``predict_frames`` is searched for
in the whole frame (every ``reacquire_every`` frames) away from the markers still tracked, and
only where the blob is clearly nearer its last place than that of another lost marker of its
colour: two markers lost where they merged stay ``NaN`` rather than risk a swap.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from worker.vision import tracking_kernels as kern
from worker.vision.detect import _APART, _HDIV, _NEAR, _SDIV, Blob, HsvRange, find_blobs, find_blobs_everywhere
from worker.vision.errors import ExtractionRequestError


@dataclass(frozen=True)
class MarkerSpec:
    """A marker to track: its name and its colour."""

    name: str
    colour: HsvRange


@dataclass(frozen=True)
class TrackingSettings:
    """Tuning of the tracker (pixels and frames)."""

    seed_radius_px: float = 25.0         # how far from its seed a marker may be found in the seed frame
    gate_px: float = 10.0                 # largest distance from the prediction to an accepted blob
    gate_growth_px: float = 2.0           # the gate widens by this much per frame the marker is missed
    predict_frames: int = 15              # frames a missed marker is still predicted before it is lost
    history: int = 5                      # samples in the velocity fit
    area_ratio: tuple[float, float] = (0.75, 1.35)   # accepted blob area / the marker's median area
    min_area_px: float = 6.0              # smallest marker (thresholded pixels)
    reacquire_every: int = 5              # frames between whole-frame searches for a lost marker
    reacquire_radius_px: float = 150.0    # a lost marker sharing its colour is looked for this near its last place
    reacquire_area_max: float = 2.5       # a lost marker may come back this much bigger than its median area:
    #                                       seen only half hidden so far (at the seed, say), it returns whole


@dataclass
class Detections:
    """Detections per frame (rows) and marker: position (NaN when not found), blob area (px²),
    chroma contrast and distance from the prediction as a fraction of the gate (NaN: found without
    one). The tracker writes one row per frame into these arrays: no per-frame objects."""

    xy: np.ndarray         # (frames, markers, 2) px
    area: np.ndarray       # (frames, markers)
    contrast: np.ndarray   # (frames, markers)
    residual: np.ndarray   # (frames, markers)

    @classmethod
    def empty(cls, frames: int, markers: int) -> "Detections":
        return cls(np.full((frames, markers, 2), np.nan), *(np.full((frames, markers), np.nan) for _ in range(3)))

    @property
    def frames(self) -> int:
        return self.xy.shape[0]

    def record(self, row: int, k: int, blob: Blob, residual: float) -> None:
        self.xy[row, k] = blob.x, blob.y
        self.area[row, k], self.contrast[row, k], self.residual[row, k] = blob.area, blob.contrast, residual

    def resized(self, frames: int) -> "Detections":
        """The first ``frames`` rows, padded with NaN rows when there are fewer."""
        out = Detections.empty(frames, self.xy.shape[1])
        n = min(frames, self.frames)
        out.xy[:n], out.area[:n], out.contrast[:n], out.residual[:n] = \
            self.xy[:n], self.area[:n], self.contrast[:n], self.residual[:n]
        return out


def sample_quality(area: np.ndarray, contrast: np.ndarray, residual: np.ndarray) -> np.ndarray:
    """Quality 0-1 of each detection in (frames, markers) arrays; 0 where nothing was found.

    The product of three terms: area against the marker's median area over the clip (a half-hidden
    or merged blob scores low: exp(-(ln ratio / 0.15)² / 2)), chroma contrast against the marker's
    median, and distance from the prediction (residual as a fraction of the gate:
    exp(-2 residual²); 0.5 for a marker found again without a prediction).
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        typical_area = np.nanmedian(np.where(np.isfinite(area), area, np.nan), axis=0)
        typical_contrast = np.nanmedian(contrast, axis=0)
        area_term = np.exp(-0.5 * (np.log(area / typical_area) / 0.15) ** 2)
        contrast_term = np.minimum(1.0, contrast / typical_contrast)
        residual_term = np.where(np.isfinite(residual), np.exp(-2.0 * residual ** 2), 0.5)
    q = area_term * contrast_term * residual_term
    return np.where(np.isfinite(q), q, 0.0)


def implausible_areas(area: np.ndarray, bounds: tuple[float, float]) -> np.ndarray:
    """True where a detection's area, against its marker's median over the clip, is outside ``bounds``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = area / np.nanmedian(area, axis=0)
    return np.isfinite(ratio) & ((ratio < bounds[0]) | (ratio > bounds[1]))


def colour_groups(specs: list[MarkerSpec]) -> list[int]:
    """Group index of each marker: markers with the same HSV range share one."""
    groups: dict[HsvRange, int] = {}
    return [groups.setdefault(s.colour, len(groups)) for s in specs]


def seed_detections(frame: np.ndarray, specs: list[MarkerSpec], seeds: dict[str, tuple[float, float]] | None,
                    settings: TrackingSettings = TrackingSettings()) -> list[Blob]:
    """Each marker's blob in the seed frame (ExtractionRequestError when one cannot be found).

    With a seed, the nearest blob of the marker's colour within ``seed_radius_px``; without (the
    colour is the marker's own), the largest blob of that colour in the frame.
    """
    groups = colour_groups(specs)
    found: list[Blob] = []
    for spec, group in zip(specs, groups):
        seed = (seeds or {}).get(spec.name)
        if seed is None:
            if groups.count(group) > 1:
                shared = [s.name for s, g in zip(specs, groups) if g == group]
                raise ExtractionRequestError(
                    f"markers {', '.join(shared)} share one colour: give seed_positions_px for each of them",
                    field="seed_positions_px", code="seeds_required")
            blobs = find_blobs_everywhere(frame, spec.colour, min_area_px=settings.min_area_px)
            if not blobs:
                raise ExtractionRequestError(
                    f"no blob of marker {spec.name!r}'s colour is in the seed frame: check hsv_low/hsv_high "
                    "or choose a seed frame where the marker is visible",
                    field=f"markers.{spec.name}", code="marker_not_found")
            found.append(max(blobs, key=lambda b: b.area))
            continue
        r = settings.seed_radius_px
        x, y = seed
        rect = (int(x - r - 20), int(y - r - 20), int(x + r + 21), int(y + r + 21))
        blobs = [b for b in find_blobs(frame, spec.colour, rect, min_area_px=settings.min_area_px)
                 if np.hypot(b.x - x, b.y - y) <= r]
        if not blobs:
            raise ExtractionRequestError(
                f"no marker of {spec.name!r}'s colour within {r:g} px of its seed ({x:.0f}, {y:.0f}): "
                "move the seed onto the marker or widen the HSV range",
                field=f"seed_positions_px.{spec.name}", code="marker_not_found")
        found.append(min(blobs, key=lambda b: np.hypot(b.x - x, b.y - y)))
    for i in range(len(found)):
        for j in range(i):
            if groups[i] == groups[j] and np.hypot(found[i].x - found[j].x, found[i].y - found[j].y) < 1.0:
                raise ExtractionRequestError(
                    f"the seeds of {specs[j].name!r} and {specs[i].name!r} find the same blob: choose a seed "
                    "frame where the two markers are apart", field="seed_positions_px", code="seeds_same_marker")
    return found


class Tracker:
    """Tracks markers frame by frame from their seed detections (in either direction of time).

    The per-frame work runs in ``tracking_kernels.track_step`` on the state arrays held here; this
    class finishes what the kernel hands back: the assignment of markers of one colour competing for
    a blob (``scipy.optimize.linear_sum_assignment``) and the whole-frame search for lost markers.
    """

    def __init__(self, specs: list[MarkerSpec], seeds: list[Blob], frame_shape: tuple[int, int],
                 settings: TrackingSettings = TrackingSettings(),
                 prior: list[tuple[int, float, float]] | None = None):
        """``prior`` optionally gives each marker one earlier sample ``(step, x, y)`` (a velocity)."""
        self.specs, self.settings = specs, settings
        self.height, self.width = frame_shape[:2]
        self.groups = colour_groups(specs)
        m = len(specs)
        self.members = [[k for k in range(m) if self.groups[k] == g] for g in sorted(set(self.groups))]
        self._order = np.array([k for members in self.members for k in members], np.int64)
        self._group_start = np.cumsum([0] + [len(members) for members in self.members]).astype(np.int64)
        self._lows = np.array([s.colour.low for s in specs], np.int64).reshape(m, 3)
        self._highs = np.array([s.colour.high for s in specs], np.int64).reshape(m, 3)
        self._wraps = np.array([s.colour.wraps for s in specs], np.bool_)
        self._weights = np.array([s.colour.weights for s in specs], np.float64).reshape(m, 3)
        self._cfg = kern.tracker_config(settings)
        # Marker state (see tracking_kernels' docstring).
        self._samples = np.zeros((m, settings.history, 3))
        self._n_samples = np.zeros(m, np.int64)
        self._velocity = np.zeros((m, 2))
        self._restart = np.zeros(m, np.bool_)
        self._areas = np.zeros((m, kern.AREA_HISTORY))
        self._n_areas = np.zeros(m, np.int64)
        self._area_next = np.zeros(m, np.int64)
        self._typical_area = np.zeros(m)
        self._radius = np.zeros(m)
        self._missed = np.zeros(m, np.int64)
        # Scratch of one frame: each colour's candidate blobs, their distances and gates.
        self._cand = np.zeros((len(self.members), kern.MAX_CANDIDATES, 5))
        self._n_cand = np.zeros(len(self.members), np.int64)
        self._dist = np.zeros((m, kern.MAX_CANDIDATES))
        self._allowed = np.zeros((m, kern.MAX_CANDIDATES), np.bool_)
        self._gate = np.zeros(m)
        self._needs = np.zeros(len(self.members), np.int64)
        for k, blob in enumerate(seeds):
            kern.add_area(self._areas, self._n_areas, self._area_next, self._typical_area, self._radius, k, float(blob.area))
            if prior is not None and prior[k] is not None and np.all(np.isfinite(prior[k][1:])):
                self._add_sample(k, *prior[k])
            self._add_sample(k, 0, blob.x, blob.y)
        self.step_index = 0
        self.ambiguous: set[tuple[str, ...]] = set()   # markers of one colour lost together: never guessed

    def _add_sample(self, k: int, step: int, x: float, y: float) -> None:
        kern.add_sample(self._samples, self._n_samples, self._velocity, self._restart, k, float(step), float(x), float(y))

    def step(self, frame: np.ndarray, out: Detections, row: int) -> None:
        """Detect every marker in the next frame, into row ``row`` of ``out``."""
        self.step_index += 1
        needs = self._needs
        if not kern.track_step(
            frame, self.step_index, self._lows, self._highs, self._wraps, self._weights, self._order,
            self._group_start, self._cfg, _NEAR, _APART, _SDIV, _HDIV, self._samples, self._n_samples,
            self._velocity, self._restart, self._areas, self._n_areas, self._area_next, self._typical_area,
            self._radius, self._missed, out.xy, out.area, out.contrast, out.residual, row, self._cand,
            self._n_cand, self._dist, self._allowed, self._gate, needs):
            return
        for g, members in enumerate(self.members):
            if needs[g] & kern.NEEDS_ASSIGNMENT:
                self._assign(g, members, out, row)
            if needs[g] & kern.NEEDS_SEARCH:
                self._reacquire(frame, [k for k in members if self._missed[k] > self.settings.predict_frames],
                                members, out, row)
        kern.update_states(self.step_index, out.xy, out.area, row, self._samples, self._n_samples, self._velocity,
                           self._restart, self._areas, self._n_areas, self._area_next, self._typical_area,
                           self._radius, self._missed)

    def _assign(self, g: int, members: list[int], out: Detections, row: int) -> None:
        """Match the tracked markers of colour ``g`` to its candidate blobs by minimum total distance,
        where one candidate passes for several markers (the kernel left the distances and checks)."""
        tracked = np.array([k for k in members if self._missed[k] <= self.settings.predict_frames], np.int64)
        nc = int(self._n_cand[g])
        allowed = self._allowed[tracked, :nc]
        cost = np.where(allowed, self._dist[tracked, :nc], 1e6)
        chosen = np.full(len(tracked), -1, np.int64)
        for i, j in zip(*linear_sum_assignment(cost)):
            if allowed[i, j]:
                chosen[i] = j
        kern.record_assigned(tracked, chosen, g, self._cand, self._dist, self._gate, self._radius, out.xy, out.area,
                             out.contrast, out.residual, row)

    def _last(self, k: int) -> tuple[float, float]:
        """Marker ``k``'s last detected position (px)."""
        last = self._samples[k, self._n_samples[k] - 1]
        return float(last[1]), float(last[2])

    def _reacquire(self, frame, lost: list[int], members: list[int], out: Detections, row: int) -> None:
        """Look for lost markers in the whole frame, away from the markers of their colour still seen."""
        st = self.settings
        colour = self.specs[lost[0]].colour
        blobs = find_blobs_everywhere(frame, colour, min_area_px=st.min_area_px)
        xy = out.xy[row]
        taken = [tuple(xy[k]) for k in members if np.isfinite(xy[k, 0])]
        taken += [kern.prediction(self._samples, self._n_samples, self._velocity, k, float(self.step_index))
                  for k in members if k not in lost and not np.isfinite(xy[k, 0])]
        for k in lost:
            last = self._last(k)
            typical, radius = self._typical_area[k], self._radius[k]
            free = []
            for b in blobs:
                ratio = b.area / typical
                if b.at_image_edge or not st.area_ratio[0] <= ratio <= st.reacquire_area_max:
                    continue
                if any(np.hypot(b.x - t[0], b.y - t[1]) < 3 * radius + st.gate_px for t in taken):
                    continue
                distance = np.hypot(b.x - last[0], b.y - last[1])
                if len(members) > 1 and distance > st.reacquire_radius_px:
                    continue
                # Identity: the blob must lie clearly nearer this marker's last place than that of any
                # other lost marker of its colour (two lost where they merged cannot be told apart).
                rivals = [j for j in lost if j != k and np.hypot(b.x - self._last(j)[0], b.y - self._last(j)[1])
                          < 2.0 * distance + radius]
                if rivals:
                    self.ambiguous.add(tuple(sorted([self.specs[k].name] + [self.specs[j].name for j in rivals])))
                    continue
                free.append((distance, b))
            if free:
                distance, b = min(free, key=lambda item: item[0])
                out.record(row, k, b, np.nan)
                taken.append((b.x, b.y))
                self._restart[k] = True       # the old velocity says nothing after a loss
                if b.area > st.area_ratio[1] * typical:
                    self._n_areas[k] = self._area_next[k] = 0   # back whole: its size starts afresh
