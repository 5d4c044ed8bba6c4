"""JumpLab numerics: body models, biomechanics and the distinct-element jump simulator.

The simulator's public API (see :mod:`sim.simulation`)::

    from sim import build_body, initial_state, AngleTracking, TorqueDrive, Ground, simulate
"""
from .body import Body, build_body, custom_body, standing_angles
from .simulation import (
    AngleTracking, Ground, Pin, SimulationCancelled, SimulationError, SimulationResult, State,
    TorqueDrive, initial_state, joint_angles, simulate, simulate_batch, stability_limit_s,
    state_from_markers,
)

__all__ = [
    "AngleTracking", "Body", "Ground", "Pin", "SimulationCancelled", "SimulationError",
    "SimulationResult", "State", "TorqueDrive", "build_body", "custom_body", "initial_state",
    "joint_angles", "simulate", "simulate_batch", "stability_limit_s", "standing_angles",
    "state_from_markers",
]
