"""What humans can do: the ranges a what-if request and its answer are held against.

A request beyond them is refused (:class:`BeyondHumanRange`, a 422 naming the range); a result
beyond them carries a ``beyond_human_range`` warning with the figures (:func:`result_warnings`).
Every figure here is an input (a record or a published maximum), cited where it is set.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping

from sim.warning import warning

if TYPE_CHECKING:
    from sim.simulation import SimulationResult

#: The fastest long-jump touch-downs measured: 11.0-11.5 m/s (Hay 1986; the men's world-record
#: jumps, Hay, Miller & Canterna 1986; elite sprinters reach 12 m/s in the 100 m but not at a
#: take-off board).
MAX_TOUCHDOWN_SPEED_M_S = 11.5
#: Figure skaters leave the ice at up to about 4 m/s upwards (King et al. 2004: 2-3 m/s for single
#: to triple jumps; the highest jumps measured under 4 m/s).
MAX_SKATING_TAKEOFF_VY_M_S = 4.0
#: The long jump's take-off vertical velocity in the best jumps: about 3.5-4 m/s (Hay et al. 1986;
#: Lees et al. 1994).
MAX_LONG_JUMP_TAKEOFF_VY_M_S = 4.0
#: Peak positive (pushing) power of one joint in maximal human efforts, per kg of body mass: up to
#: about 30-50 W/kg at the hip, knee or ankle of one leg in sprint starts and jumps (Jacobs,
#: Bobbert & van Ingen Schenau 1996, J Biomech 29:513).  The braking (negative) power of an impact
#: is larger and is not held against it.
MAX_JOINT_POWER_W_PER_KG = 50.0
#: The largest take-off ground reactions measured on force plates for a run-up onto one foot, the
#: long jump's own movement, in body weights: the first (impact) peaks of the triple jump's phases,
#: 7-12 BW, "substantially higher than has been reported by others for distance running,
#: sprinting, and in some cases other jumps" (Ramey & Williams 1985, J Appl Biomech 1:233,
#: abstract; the long jump's elite take-off 7.6 BW, Čoh et al. 2017).  Only the triple jump's step,
#: landing from the hop's flight, has been measured higher: 15.2 BW (Perttunen et al. 2000,
#: J Sports Sci 18:363, abstract).  Held against the peak of the whole reaction (a lower bound on
#: being beyond the vertical peak the sources report): a simulated long-jump take-off above it is an
#: impact no long jumper has been measured to take.
MAX_TAKEOFF_GROUND_REACTION_BW = 12.0
#: The world records an official distance is held against (m).
WORLD_RECORD_LONG_JUMP_M = {"male": 8.95, "female": 7.52}


def takeoff_peak_joint_power_w(result: SimulationResult) -> dict[str, float]:
    """Each joint's peak positive power M φ̇ (W) over the take-off contact, per side (hominoid6's
    joints are both legs' or both arms' together: halved)."""

    from sim.phases import phase
    from sim.simulation import joint_angles

    takeoff = phase(result.phases, "takeoff")
    if takeoff is None:
        return {}
    sel = slice(takeoff.i_start, takeoff.i_end)
    rate = joint_angles(result.body, result.angular_velocities[sel])
    power = result.joint_moments[sel, : rate.shape[1]] * rate
    sides = 2.0 if result.body.model == "hominoid6" else 1.0
    return {j: float(max(power[:, k].max(), 0.0)) / sides for k, j in enumerate(result.body.joint_names)}


class BeyondHumanRange(ValueError):
    """A request that asks for more than humans do; ``field`` names it, the message the range,
    ``details`` the figures (a 422's details, after the field)."""

    def __init__(self, field: str, message: str, details: Mapping[str, Any] | None = None):
        super().__init__(f"{field}: {message}")
        self.field, self.message, self.details = field, message, dict(details or {})


def check_touchdown_speed(speed_m_s: float, *, field: str, details: Mapping[str, Any] | None = None) -> None:
    """Refuse a touch-down faster than :data:`MAX_TOUCHDOWN_SPEED_M_S` (m/s), the entry ``field``
    asked for it; the refusal's details: the speed, the limit, then ``details``."""
    if speed_m_s > MAX_TOUCHDOWN_SPEED_M_S:
        raise BeyondHumanRange(
            field,
            f"a touch-down at {speed_m_s:.2f} m/s is beyond what humans run at a take-off "
            f"(at most about {MAX_TOUCHDOWN_SPEED_M_S:g} m/s); choose a scale that keeps "
            f"it within 0 to {MAX_TOUCHDOWN_SPEED_M_S:g} m/s",
            {"touchdown_speed_m_s": speed_m_s, "max_touchdown_speed_m_s": MAX_TOUCHDOWN_SPEED_M_S, **(details or {})},
        )


def result_warnings(
    metrics: Mapping[str, Any],
    *,
    event: str,
    sex: str,
    mass_kg: float,
    peak_joint_power_w: Mapping[str, float] | None = None,
) -> list[dict[str, Any]]:
    """``beyond_human_range`` warnings for a result's figures beyond the records and maxima."""
    out = []
    vy = metrics.get("takeoff_velocity_y_m_s")
    limit = MAX_SKATING_TAKEOFF_VY_M_S if event == "skating_jump" else MAX_LONG_JUMP_TAKEOFF_VY_M_S
    if isinstance(vy, (int, float)) and vy > limit:
        out.append(
            warning(
                "beyond_human_range",
                f"The take-off's vertical velocity, {vy:.2f} m/s, is beyond what "
                f"humans reach in this event (about {limit:g} m/s).",
                quantity="takeoff_velocity_y_m_s",
                value=vy,
                limit=limit,
            )
        )
    dist = metrics.get("official_distance_m")
    record = WORLD_RECORD_LONG_JUMP_M.get(sex)
    if isinstance(dist, (int, float)) and record and dist > record:
        out.append(
            warning(
                "beyond_human_range",
                f"The official distance, {dist:.2f} m, is beyond the world record ({record:g} m).",
                quantity="official_distance_m",
                value=dist,
                limit=record,
            )
        )
    grf = metrics.get("takeoff_peak_ground_reaction_bw")
    if isinstance(grf, (int, float)) and grf > MAX_TAKEOFF_GROUND_REACTION_BW:
        out.append(
            warning(
                "beyond_human_range",
                f"The take-off's peak ground reaction, {grf:.1f} BW, is beyond the largest measured on "
                f"force plates for a take-off from a run-up (about {MAX_TAKEOFF_GROUND_REACTION_BW:g} BW, the triple "
                "jump's impact peaks, Ramey & Williams 1985): "
                "the model's foot strikes harder than a jumper's, so read its take-off loads with care.",
                quantity="takeoff_peak_ground_reaction_bw",
                value=grf,
                limit=MAX_TAKEOFF_GROUND_REACTION_BW,
            )
        )
    for joint, p in (peak_joint_power_w or {}).items():
        if p / mass_kg > MAX_JOINT_POWER_W_PER_KG:
            out.append(
                warning(
                    "beyond_human_range",
                    f"The {joint}'s peak power in the take-off, {p / mass_kg:.0f} W/kg, "
                    f"is beyond the published maxima of human joints (about {MAX_JOINT_POWER_W_PER_KG:g} W/kg).",
                    quantity="peak_joint_power_w_per_kg",
                    joint=joint,
                    value=p / mass_kg,
                    limit=MAX_JOINT_POWER_W_PER_KG,
                )
            )
    return out


def landing_warnings(result: SimulationResult) -> list[dict[str, Any]]:
    """A ``landing_not_feet_first`` warning for a long jump that lands as no jumper lands
    (:func:`sim.whatif.technique.landing_turn_and_heels`, the search's landing penalty's figures;
    :func:`landing_warnings_of`).  Nothing for a run without a sand pit's landing (a skating jump,
    a run cut before it)."""
    from sim.whatif.technique import landing_turn_and_heels

    judged = landing_turn_and_heels(result) if result.metrics.get("official_distance_m") is not None else None
    if judged is None:
        return []
    return landing_warnings_of(*judged, model=result.body.model)


def landing_warnings_of(turn_deg: float, first_touch_ahead_m: float | None, *, model: str) -> list[dict[str, Any]]:
    """The ``landing_not_feet_first`` warning (a list of none or one) for a long jump whose trunk
    turned ``turn_deg`` (deg) in the flight or from the touch-down to the landing, its first touch
    in the sand ``first_touch_ahead_m`` (m) ahead of the CoM (None: unknown): a turn beyond
    :data:`sim.whatif.technique.LANDING_TRUNK_TURN_DEG`, or a first touch behind the CoM (a fall
    forward, on the seat or the face: Hay 1986).  Its official distance, landing loads and whatever
    else the landing sets come from that landing, so the warning names them."""
    from sim.whatif.technique import LANDING_TRUNK_TURN_DEG

    turn, heels = turn_deg, first_touch_ahead_m
    if turn <= LANDING_TRUNK_TURN_DEG and (heels is None or heels >= 0.0):
        return []
    faults = []
    if turn > LANDING_TRUNK_TURN_DEG:
        faults.append(
            f"the trunk turns {turn:.0f}° before the landing (a feet-first landing: under {LANDING_TRUNK_TURN_DEG:g}°)"
        )
    if heels is not None and heels < 0.0:
        faults.append(f"the first touch in the sand is {-heels:.2f} m behind the centre of mass")
    one_leg = (
        " hominoid6's one leg stands for both, so no free leg swings forward to check the rotation: segments12 has two."
        if model == "hominoid6"
        else ""
    )
    return [
        warning(
            "landing_not_feet_first",
            f"This jump does not land feet first: {' and '.join(faults)}. The official distance and the "
            f"landing's loads come from that landing, not from a jumper's.{one_leg}",
            trunk_turn_deg=round(turn, 1),
            limit_deg=LANDING_TRUNK_TURN_DEG,
            first_touch_ahead_of_com_m=None if heels is None else round(heels, 3),
            model=model,
        )
    ]
