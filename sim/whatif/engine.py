"""The one place where what-if code calls the simulator (:mod:`sim.simulation`).

A :class:`Setup` is everything one simulated jump needs (body, initial state, muscle torques,
joint-angle tracking, ground); :func:`simulate` runs one, :func:`simulate_many` a batch through the
simulator's batch API (parallel threads, each bit-identical to running it alone).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

from sim.body import Body
from sim.simulation import (AngleTracking, Ground, SimulationError, SimulationResult, State, TorqueDrive,
                            simulate as simulate_state, simulate_batch)


@dataclass(frozen=True, eq=False)
class Setup:
    """One simulated jump before it runs (SI units; see :mod:`sim.simulation`)."""

    body: Body
    state: State
    torque: TorqueDrive | None
    tracking: AngleTracking | None
    ground: Ground

    def drives(self) -> list:
        return [d for d in (self.torque, self.tracking) if d is not None]


def simulate(setup: Setup, *, duration_s: float, output_hz: float,
             progress: Callable[[float], None] | None = None, cancel=None) -> SimulationResult:
    """Run one setup for ``duration_s`` (s) from its state's time, sampled at ``output_hz``."""
    return simulate_state(setup.body, setup.state, setup.drives(), duration_s=duration_s, output_hz=output_hz,
                          ground=setup.ground, progress=progress, cancel=cancel)


def simulate_many(setups: Sequence[Setup], *, duration_s: float, output_hz: float, workers: int | None = None,
                  progress: Callable[[float], None] | None = None, cancel=None
                  ) -> list[SimulationResult | SimulationError]:
    """Run many setups at once; a variant whose state explodes gets its SimulationError in its place."""
    runs = [{"body": s.body, "state": s.state, "drive": s.drives(), "ground": s.ground} for s in setups]
    return simulate_batch(runs, workers=workers, progress=progress, cancel=cancel, on_error="keep",
                          duration_s=duration_s, output_hz=output_hz)
