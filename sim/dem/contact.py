"""Ground contact: the body's named points (heel and toe, or the blade, on the feet) against a flat floor.

Each contact point that sinks below the floor feels a normal spring-dashpot force (never pulling)
and a tangential force from a spring that accumulates the point's sliding, capped by Coulomb
friction ``|F_t| ≤ μ F_n``: below the cap the point sticks, on it the point slides and the spring
stays at the cap (Cundall's contact law).  The kernel is in :mod:`sim.dem.kernels`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..body import Body
from .stiffness import G

#: Coulomb friction of a running track (spikes on synthetic surface) and of skates on ice.
FRICTION_TRACK = 0.8
FRICTION_ICE = 0.01
#: One foot (two points) under this many body weights sinks by :data:`DESIGN_DEPTH_M`.
DESIGN_LOAD_BW = 8.0
DESIGN_DEPTH_M = 5.0e-3
#: Normal damping as a fraction of critical for half the body mass on one point.
DAMPING_RATIO = 0.1


@dataclass(frozen=True)
class Ground:
    """A flat floor at ``height_m`` (m) with Coulomb friction ``friction`` (μ).

    stiffness_n_m, damping_n_s_m: per contact point, normal and tangential alike; ``None`` derives
    them from the body mass (one foot under 8 body weights sinks 5 mm; damping 0.1 of critical
    for half the body on one point).
    """

    height_m: float = 0.0
    friction: float = FRICTION_TRACK
    stiffness_n_m: float | None = None
    damping_n_s_m: float | None = None

    def __post_init__(self):
        if not math.isfinite(self.height_m):
            raise ValueError(f"Ground.height_m must be a finite number, got {self.height_m}")
        if not (0.0 <= self.friction < 10.0):
            raise ValueError(f"Ground.friction must be between 0 and 10, got {self.friction}")
        for name in ("stiffness_n_m", "damping_n_s_m"):
            v = getattr(self, name)
            if v is not None and not (v >= 0 and math.isfinite(v)):
                raise ValueError(f"Ground.{name} must be a non-negative number or None, got {v}")

    @classmethod
    def track(cls, height_m: float = 0.0) -> "Ground":
        """A running track or sprung floor (μ = 0.8)."""
        return cls(height_m=height_m, friction=FRICTION_TRACK)

    @classmethod
    def ice(cls, height_m: float = 0.0) -> "Ground":
        """Ice under a skate blade (μ = 0.01)."""
        return cls(height_m=height_m, friction=FRICTION_ICE)

    def parameters(self, body_mass_kg: float) -> np.ndarray:
        """The kernel's ground array: height, kn, bn, kt, bt, μ."""
        k = self.stiffness_n_m
        if k is None:
            k = DESIGN_LOAD_BW * body_mass_kg * G / (2 * DESIGN_DEPTH_M)
        b = self.damping_n_s_m
        if b is None:
            b = 2.0 * DAMPING_RATIO * math.sqrt(k * body_mass_kg / 2.0)
        return np.array([self.height_m, k, b, k, b, self.friction], dtype=float)


def default_contact_points(body: Body) -> list[tuple[str, str]]:
    """(segment, point) of every named point, each once: heels and toes carry the body, and a
    body that falls over lies on the floor (knees, hips, hands, head) instead of sinking through."""
    out, seen = [], set()
    for s in body.segments:
        for p in s.points:
            if p not in seen:
                seen.add(p)
                out.append((s.name, p))
    return out


def contact_arrays(body: Body, points: Sequence[tuple[str, str]]) -> tuple[np.ndarray, np.ndarray]:
    """Kernel arrays of contact points: segment index (q,) and position relative to its CoM (q, 2)."""
    seg = np.zeros(len(points), dtype=np.int64)
    r = np.zeros((len(points), 2))
    for k, (sname, pname) in enumerate(points):
        if sname not in body.segment_names:
            raise ValueError(f"contact point ({sname!r}, {pname!r}): no segment {sname!r}; "
                             f"segments: {body.segment_names}")
        s = body.segment(sname)
        if pname not in s.points:
            raise ValueError(f"contact point ({sname!r}, {pname!r}): segment {sname!r} has no point "
                             f"{pname!r}; its points: {sorted(s.points)}")
        seg[k] = body.index(sname)
        r[k] = np.asarray(s.points[pname]) - np.asarray(s.com_local)
    return seg, r
