"""Seeded multi-marker tracking: predict, search a window, assign by minimum total cost.

Each marker starts from its detection in the seed frame. In every following frame (forwards to the
end, then backwards from the seed to the first frame) each marker's position is predicted at constant
velocity (least-squares slope of its last few samples), blobs of its colour are searched for in a
window around the prediction, and the markers of one colour are matched to the blobs by
``scipy.optimize.linear_sum_assignment`` on the distance to the prediction, with a gate. A blob
within reach of two markers of one colour (the two have merged, e.g. knees crossing) is given to
neither; a blob of the wrong size (a merged pair, a marker half hidden) is not a marker. A marker
not found stays ``NaN`` in that frame; one lost for longer than ``predict_frames`` is searched for
in the whole frame (every ``reacquire_every`` frames) away from the markers still tracked, and
only where the blob is clearly nearer its last place than that of another lost marker of its
colour: two markers lost where they merged stay ``NaN`` rather than risk a swap.
"""
from __future__ import annotations

import math
import statistics
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from worker.vision.detect import BLOB_MARGIN_PX, Blob, HsvRange, find_blobs, find_blobs_everywhere, find_blobs_in_windows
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


@dataclass
class _State:
    """What the tracker knows about one marker."""

    spec: MarkerSpec
    samples: deque = field(default_factory=lambda: deque(maxlen=5))   # (step, x, y) of recent detections
    areas: deque = field(default_factory=lambda: deque(maxlen=15))    # areas of recent detections
    missed: int = 0
    typical_area: float = 0.0    # the marker's area (px²) now: median of its recent detections
    radius: float = 0.0          # radius (px) of a disc of that area
    velocity: tuple[float, float] = (0.0, 0.0)   # px per step, least-squares slope of the samples
    restart: bool = False        # found again after a loss: drop the old samples at the next one

    def add_area(self, area: float) -> None:
        self.areas.append(area)
        self.typical_area = statistics.median(self.areas)
        self.radius = math.sqrt(self.typical_area / math.pi)

    def add_sample(self, step: int, x: float, y: float) -> None:
        if self.restart:
            self.samples.clear()
            self.restart = False
        self.samples.append((step, x, y))
        n = len(self.samples)
        if n < 2:
            self.velocity = (0.0, 0.0)
            return
        mt = mx = my = 0.0
        for t, sx, sy in self.samples:
            mt, mx, my = mt + t, mx + sx, my + sy
        mt, mx, my = mt / n, mx / n, my / n
        stt = sxt = syt = 0.0
        for t, sx, sy in self.samples:
            dt = t - mt
            stt, sxt, syt = stt + dt * dt, sxt + dt * (sx - mx), syt + dt * (sy - my)
        self.velocity = (sxt / stt, syt / stt)

    def forget_motion(self) -> None:
        """After a loss the old velocity says nothing: the next sample starts the motion afresh."""
        self.restart = True

    @property
    def last(self) -> tuple[float, float]:
        return self.samples[-1][1], self.samples[-1][2]

    def prediction(self, step: int) -> tuple[float, float]:
        """Constant-velocity prediction (px) at ``step``."""
        t, x, y = self.samples[-1]
        return x + self.velocity[0] * (step - t), y + self.velocity[1] * (step - t)


@dataclass
class FrameResult:
    """Detections of one frame, per marker: position (NaN when not found), blob area (px²), chroma
    contrast and distance from the prediction as a fraction of the gate (NaN: found without one)."""

    xy: np.ndarray         # (markers, 2) px
    area: np.ndarray       # (markers,)
    contrast: np.ndarray   # (markers,)
    residual: np.ndarray   # (markers,)

    @classmethod
    def empty(cls, markers: int) -> "FrameResult":
        return cls(np.full((markers, 2), np.nan), np.full(markers, np.nan), np.full(markers, np.nan),
                   np.full(markers, np.nan))

    def record(self, k: int, blob: Blob, residual: float) -> None:
        self.xy[k] = blob.x, blob.y
        self.area[k], self.contrast[k], self.residual[k] = blob.area, blob.contrast, residual

    @classmethod
    def of_blobs(cls, blobs: list[Blob]) -> "FrameResult":
        out = cls.empty(len(blobs))
        for k, b in enumerate(blobs):
            out.record(k, b, 0.0)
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
    """Tracks markers frame by frame from their seed detections (in either direction of time)."""

    def __init__(self, specs: list[MarkerSpec], seeds: list[Blob], frame_shape: tuple[int, int],
                 settings: TrackingSettings = TrackingSettings(),
                 prior: list[tuple[int, float, float]] | None = None):
        """``prior`` optionally gives each marker one earlier sample ``(step, x, y)`` (a velocity)."""
        self.specs, self.settings = specs, settings
        self.height, self.width = frame_shape[:2]
        self.groups = colour_groups(specs)
        self.states = []
        for k, (spec, blob) in enumerate(zip(specs, seeds)):
            state = _State(spec, deque(maxlen=settings.history))
            state.add_area(blob.area)
            if prior is not None and prior[k] is not None and np.all(np.isfinite(prior[k][1:])):
                state.add_sample(*prior[k])
            state.add_sample(0, blob.x, blob.y)
            self.states.append(state)
        self.members = [[k for k in range(len(specs)) if self.groups[k] == g] for g in sorted(set(self.groups))]
        self.step_index = 0
        self.ambiguous: set[tuple[str, ...]] = set()   # markers of one colour lost together: never guessed

    def step(self, frame: np.ndarray) -> FrameResult:
        """Detect every marker in the next frame."""
        self.step_index += 1
        st = self.settings
        out = FrameResult.empty(len(self.states))
        # One search window per tracked marker, around its prediction, all searched in one call.
        plans, windows = [], []
        for members in self.members:
            tracked = [k for k in members if self.states[k].missed <= st.predict_frames]
            predictions, gates = [], []
            for k in tracked:
                state = self.states[k]
                px, py = state.prediction(self.step_index)
                gate = self._gate(state)
                half = gate + state.radius + BLOB_MARGIN_PX
                predictions.append((px, py))
                gates.append(gate)
                windows.append((state.spec.colour, (int(px - half), int(py - half), int(px + half) + 1, int(py + half) + 1)))
            plans.append((members, tracked, predictions, gates))
        found = iter(find_blobs_in_windows(frame, windows, min_area_px=st.min_area_px))
        for members, tracked, predictions, gates in plans:
            blobs: list[Blob] = []
            for _ in tracked:
                for b in next(found):
                    if not any(abs(b.x - o.x) < 0.5 and abs(b.y - o.y) < 0.5 for o in blobs):
                        blobs.append(b)
            if blobs:
                self._assign(tracked, predictions, gates, blobs, out)
            lost = [k for k in members if self.states[k].missed > st.predict_frames]
            if lost and self.step_index % st.reacquire_every == 0:
                self._reacquire(frame, lost, members, out)
        for k, state in enumerate(self.states):
            if np.isfinite(out.xy[k, 0]):
                state.add_sample(self.step_index, float(out.xy[k, 0]), float(out.xy[k, 1]))
                state.add_area(float(out.area[k]))
                state.missed = 0
            else:
                state.missed += 1
        return out

    def _gate(self, state: _State) -> float:
        """Largest accepted distance from the prediction (px); as wide as the seed search while the
        marker's velocity is still unknown (one sample)."""
        gate = self.settings.gate_px + self.settings.gate_growth_px * state.missed
        return gate if len(state.samples) > 1 else max(gate, self.settings.seed_radius_px)

    def _assign(self, tracked, predictions, gates, blobs: list[Blob], out: FrameResult) -> None:
        """Match the ``tracked`` markers of one colour to the blobs found near their predictions."""
        low, high = self.settings.area_ratio
        dist = [[math.hypot(b.x - px, b.y - py) for b in blobs] for px, py in predictions]
        allowed = [[dist[i][j] <= gates[i] and not b.at_image_edge
                    and low <= b.area / self.states[k].typical_area <= high for j, b in enumerate(blobs)]
                   for i, k in enumerate(tracked)]
        if len(tracked) == 1:
            options = [j for j in range(len(blobs)) if allowed[0][j]]
            assigned = {0: min(options, key=lambda j: dist[0][j])} if options else {}
        else:
            cost = np.where(np.array(allowed), np.array(dist), 1e6)
            rows, cols = linear_sum_assignment(cost)
            assigned = {int(i): int(j) for i, j in zip(rows, cols) if allowed[i][j]}
        for i, j in assigned.items():
            # A blob also within reach of an unmatched marker of this colour may be the two merged.
            if any(i2 != i and i2 not in assigned and dist[i2][j] < 2.0 * self.states[tracked[i2]].radius + gates[i2]
                   for i2 in range(len(tracked))):
                continue
            out.record(tracked[i], blobs[j], dist[i][j] / gates[i])

    def _reacquire(self, frame, lost, members, out: FrameResult) -> None:
        """Look for lost markers in the whole frame, away from the markers of their colour still seen."""
        st = self.settings
        colour = self.states[lost[0]].spec.colour
        blobs = find_blobs_everywhere(frame, colour, min_area_px=st.min_area_px)
        taken = [tuple(out.xy[k]) for k in members if np.isfinite(out.xy[k, 0])]
        taken += [self.states[k].prediction(self.step_index) for k in members
                  if k not in lost and not np.isfinite(out.xy[k, 0])]
        for k in lost:
            state = self.states[k]
            free = []
            for b in blobs:
                ratio = b.area / state.typical_area
                if b.at_image_edge or not st.area_ratio[0] <= ratio <= st.area_ratio[1]:
                    continue
                if any(np.hypot(b.x - t[0], b.y - t[1]) < 3 * state.radius + st.gate_px for t in taken):
                    continue
                distance = np.hypot(b.x - state.last[0], b.y - state.last[1])
                if len(members) > 1 and distance > st.reacquire_radius_px:
                    continue
                # Identity: the blob must lie clearly nearer this marker's last place than that of any
                # other lost marker of its colour (two lost where they merged cannot be told apart).
                rivals = [j for j in lost if j != k and np.hypot(b.x - self.states[j].last[0], b.y - self.states[j].last[1])
                          < 2.0 * distance + state.radius]
                if rivals:
                    self.ambiguous.add(tuple(sorted([state.spec.name] + [self.states[j].spec.name for j in rivals])))
                    continue
                free.append((distance, b))
            if free:
                distance, b = min(free, key=lambda item: item[0])
                out.record(k, b, np.nan)
                taken.append((b.x, b.y))
                state.forget_motion()
