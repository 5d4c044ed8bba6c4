"""Request bodies for simulations (API contract, "Simulation"); ranges are checked by
:mod:`sim.whatif.variations` so that a single request and a sweep word their errors alike.

The fields of :class:`Variations` (name, type, description with meaning, range and neutral value)
are made from that module's ``BOUNDS``, the one table of every model's variations (the 3-D
skater's too): a new variation is its ``Bound`` there, and its physics in each strategy that takes
it (see CONTRIBUTING.md). ``sim.whatif.variations`` is plain Python (the catalogue, no numba or
scipy), so the API still starts light (tests/service/test_startup_imports.py)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, create_model

from service.analyses.schemas import LoadCheck
from service.jobs.schemas import Job
from service.pagination import PageFields
from service.response_schema import ResponseModel
from service.warning_schema import WarningObject
from sim.catalogue import (
    OPTIMISE_EVALUATIONS_RANGE,
    OPTIMISE_MAX_EVALUATIONS,
    OPTIMISE_MAX_JOINT_LOAD_INCREASE,
    PLANAR_TEMPLATES,
    SIMULATION_MODELS,
    SKATING_JUMPS,
)
from sim.whatif.variations import BOUNDS, Bound, allowed_range

SimModel = Literal[SIMULATION_MODELS]  # type: ignore[valid-type]  # the catalogue's tuple, spelled once in sim/catalogue.py
Objective = Literal["flight_time_s", "jump_height_m", "horizontal_distance_m", "official_distance_m", "revolutions"]
TEMPLATES_2D = PLANAR_TEMPLATES  # the planar models' templates
TEMPLATES_3D = SKATING_JUMPS  # skater3d: a jump type


def _doc(b: Bound) -> str:
    """What a variation means, per what, its range and its neutral value; ``skater3d: `` first for
    a variation of that model alone."""
    rng = allowed_range(b.name, float("inf")).replace("inf", "the duration")
    per = " per joint" if b.keyed == "joint" else (" per joint or segment" if b.keyed else "")
    neutral = b.neutral_is or ("absent" if b.neutral is None else f"{b.neutral:g}")
    only = "skater3d: " if b.models == ("skater3d",) else ""
    return f"{only}{b.meaning}{per}; {rng}; neutral {neutral}."


def _variation_field(b: Bound) -> tuple[Any, Any]:
    """A variation's optional field: a number, or ``{joint (or segment): number}`` where keyed."""
    kind: Any = float | None if b.keyed is None else dict[str, float] | None
    return kind, Field(None, description=_doc(b))


def _variations_model() -> type[BaseModel]:
    """The model of ``variations``: one optional field per ``BOUNDS`` entry, in its order."""
    fields: dict[str, Any] = {name: _variation_field(b) for name, b in BOUNDS.items()}
    return create_model(
        "Variations",
        __config__=ConfigDict(extra="forbid"),
        __doc__="What to change against the baseline. Absent or neutral values give the baseline exactly.",
        __module__=__name__,
        **fields,
    )


class FromJump(BaseModel):
    model_config = ConfigDict(extra="forbid")
    jump_id: int
    t_start: float | None = Field(
        None, ge=0, description="Start (s from the first frame); default the start of the take-off."
    )


if TYPE_CHECKING:

    class Variations(BaseModel):
        """To the type checker: the model :func:`_variations_model` makes, each field read as ``Any``."""

        def __getattr__(self, name: str) -> Any: ...

else:
    Variations = _variations_model()


class Sweep(BaseModel):
    """Many variants in one request: every combination of ``grid`` or the variants of ``list``."""

    model_config = ConfigDict(extra="forbid")
    grid: dict[str, list[float]] | None = Field(
        None, description='{"<variation>[.<joint>]": [values…]}, e.g. {"thrust_scale.knee": [0.9, 1.0, 1.1]}.'
    )
    list_: list[Variations] | None = Field(None, alias="list", description="The variants, each like `variations`.")
    objective: Objective | None = Field(None, description="What `best` maximises (default: by discipline).")


class Optimise(BaseModel):
    """Maximise ``objective`` over ``parameters`` within bounds, keeping every joint's peak force within
    ``max_joint_load_increase`` of the baseline's (an extension of the contract)."""

    model_config = ConfigDict(extra="forbid")
    objective: Objective
    parameters: dict[str, tuple[float, float]] = Field(
        ...,
        min_length=1,
        description='{"<variation>[.<joint>]": [low, high]} inside the variation\'s own range; at least one.',
    )
    max_joint_load_increase: float = Field(
        OPTIMISE_MAX_JOINT_LOAD_INCREASE,
        ge=0,
        le=2,
        description=("Allowed rise of any joint's peak force over the baseline's (fraction)."),
    )
    max_evaluations: int = Field(
        OPTIMISE_MAX_EVALUATIONS,
        ge=OPTIMISE_EVALUATIONS_RANGE[0],
        le=OPTIMISE_EVALUATIONS_RANGE[1],
        description="Simulations the search may run.",
    )


class SimulationCreate(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    model: SimModel
    athlete_id: int
    from_jump: FromJump | None = None
    template: str | None = Field(
        None, description="Without a jump: long_jump or skating_jump (2-D); a jump type for skater3d."
    )
    rotations: float | None = Field(None, ge=0, le=4.5, description="skater3d templates: revolutions of the jump.")
    duration_s: float = Field(..., gt=0, le=5, description="Simulated time from the start (s).")
    variations: Variations | None = None
    sweep: Sweep | None = None
    optimise: Optimise | None = None
    output_rate_hz: float = Field(200.0, ge=10, le=2000, description="Samples per second of the stored result.")
    keep_timing: bool = Field(
        False,
        description="Torque-driven baselines (the long-jump templates, a filmed long jump's match): with "
        "thrust_scale or approach_speed_scale, keep the old activation programme instead of matching the "
        "timing again; a reproduced jump (the skating template, a filmed skating jump) has no programme "
        "to match and always keeps its timing (variations_effect says which).",
    )
    animation: bool = Field(True, description="Render the stick-figure animation (video and GIF).")


# ------------------------------------------------------------------------------------------------
# The GET /simulations/{id} document (the stored result is open-ended: extra fields pass; its lists
# hold one value per sample of ``t``)

Series = list[float | None]


class MatchingDocument(BaseModel):
    """A filmed long jump's matching simulation (King & Yeadon): the torque-driven athlete whose
    take-off reproduces the film's, searched by differential evolution over the support leg's
    activations and, within the film's error, the touch-down posture, leg sweep and approach speed."""

    model_config = ConfigDict(extra="allow")
    score: float = Field(description="S = sqrt(mean of the squared terms), 1 deg counted as 1 % (0: the film exactly).")
    rms_segment_angle_deg: float = Field(
        description="RMS difference of every segment's angle over the filmed contact (deg)."
    )
    takeoff_velocity_error_m_s: float | None = Field(
        description="|v_simulated - v_film| of the CoM at take-off (m/s); null where the simulation does not leave the ground."
    )
    takeoff_velocity_x_error_m_s: float | None = Field(
        description="Simulated - filmed horizontal take-off velocity (m/s)."
    )
    takeoff_velocity_y_error_m_s: float | None = Field(
        description="Simulated - filmed vertical take-off velocity (m/s)."
    )
    contact_time_error_s: float | None = Field(description="Simulated - filmed take-off contact time (s).")
    terms: dict[str, float] = Field(
        description="The score's terms: angles_rms_deg (deg), vx_pct, vy_pct and contact_time_pct (% of the film's)."
    )
    film: dict[str, float] = Field(
        description="The film's takeoff_velocity_x_m_s, takeoff_velocity_y_m_s, contact_time_s."
    )
    simulated: dict[str, float | None] = Field(description="The same figures of the matching simulation (500 Hz).")
    within_film_error: bool = Field(
        description="Every figure within `tolerance`; where not, the warnings carry "
        "match_beyond_film_error with the figures."
    )
    tolerance: dict[str, float] = Field(
        description="takeoff_velocity_pct (each component), contact_time_s, rms_segment_angle_deg."
    )
    evaluations: int = Field(description="Simulations the search ran.")
    wall_time_s: float = Field(description="How long the search took on the worker (s).")


class SimulationResultDocument(BaseModel):
    """A finished simulation's result, with the names of an analysis (2-D: x, y; skater3d adds z)."""

    model_config = ConfigDict(extra="allow")
    model: str = Field(description="hominoid6, segments12 or skater3d.")
    t: list[float] = Field(description="Sample times (s).")
    com: dict[str, Series] = Field(description="Whole-body CoM: x, y (z) in m, vx, vy (vz) in m/s.")
    segments: dict[str, dict[str, Series]] = Field(
        description="Per segment: 2-D angle, omega, com_x, com_y; skater3d x, y, z, quaternion qw..qz, angular velocity wx..wz."
    )
    joints: dict[str, dict[str, Series]] = Field(
        description="Per joint: the force of the proximal on the distal segment fx, fy (fz) in N; 2-D also moment (N m)."
    )
    metrics: dict[str, Any] = Field(description="The analysis' metric names; skater3d adds revolutions and spin.")
    baseline_metrics: dict[str, Any] = Field(
        description="The same metrics of the run the variant is compared with (compared_with): the unvaried "
        "baseline, or where the variant's activation timing is matched again, the unvaried baseline matched again "
        "by the same search."
    )
    differences: dict[str, Any] = Field(description="metrics − baseline_metrics, metric by metric.")
    compared_with: dict[str, Any] | None = Field(
        None,
        description='What baseline_metrics and differences are against: baseline ("as it is", or "matched '
        "again\": the unvaried baseline's timing matched again by the variant's search, its evaluations, window_s, "
        "seed, timing_moved_ms and the technique it found), a description, and search_gain: what that search alone "
        "gains on the unvaried baseline (baseline.metrics), metric by metric.",
    )
    technique: dict[str, float] | None = Field(
        None,
        description="A torque-driven variant's technique (touch-down posture, leg sweep, each extensor's "
        "activation level, onset and end), its activation timing matched again where the variations adapt it; "
        "the baseline's own is baseline.technique.",
    )
    variations: dict[str, Any] = Field(description="The variations asked for (a sweep's best merged in).")
    rows: list[dict[str, Any]] | None = Field(
        None,
        description="A sweep's variants: {variations, metrics}, or {variations, metrics: {error}}. A 2-D row's "
        "metrics are a single run's, the take-off's peaks, the flight and the official distance (the nearest mark "
        "in the sand) included, but for the loads a landing sets, which a row reads over the landing's impact, "
        "its first 0.1 s: peak_joint_force_bw, peak_joint_moment_nm and peak_ground_reaction_bw over the record "
        "up to load_peaks_until_s (s: 0.1 s after the first touch of the landing; null without a landing, then "
        "the whole record), landing_peak_ground_reaction_bw over the impact alone. Each variant stops once its "
        "row is decided, before the body has come to rest in the pit. A 2-D row also gives "
        "takeoff_peak_joint_power_w ({joint: W} per side) and, for a landing in the sand, landing_trunk_turn_deg "
        "and landing_first_touch_ahead_of_com_m (what judges a feet-first landing), and its warnings: the "
        "landing_not_feet_first and beyond_human_range warnings a single run of it would carry of its result.",
    )
    best: dict[str, Any] | None = Field(
        None,
        description="A sweep's best row by its objective: {index, value, variations, warnings, passed_over}. "
        "Rows with warnings are passed over wherever a row without any scores (passed_over: how many warned rows "
        "scored higher); warnings are the chosen row's, not empty only where every scored row has some.",
    )
    baseline: dict[str, Any] | None = Field(
        None,
        description="What the baseline is: source (a template, matched film, or a reproduced jump), driven_by "
        "(torque generators, or the source's moments and the tracking of its angles), t_start (s of the "
        "film where the baseline's t = 0 is), support_leg, the technique or the reproduction's errors, and (2-D) "
        "metrics: the unvaried baseline's own.",
    )
    matching: MatchingDocument | None = Field(
        None, description="From a filmed long jump: its matching simulation's score and each of its terms."
    )
    load_checks: list[LoadCheck] = Field(
        default_factory=list,
        description="The variant's peak loads against published ranges (as an analysis' load_checks), the high "
        "ones flagged; a 3-D skater's landing only.",
    )


class SimulationDocument(BaseModel):
    """GET /api/v1/simulations/{id}."""

    model_config = ConfigDict(extra="allow")
    id: int
    status: str = Field(description="queued, running, succeeded, failed or cancelled (its job's).")
    job: Job | None
    athlete_id: int
    jump_id: int | None
    model: str
    request: dict[str, Any] = Field(description="The request as posted.")
    created_at: str
    warnings: list[WarningObject]
    metrics: dict[str, Any] | None
    baseline_metrics: dict[str, Any] | None
    artifacts: dict[str, str] = Field(description="Artifact name -> URL (animation video and GIF, plots).")
    pictures: Literal["ready", "pending", "failed", "none"] = Field(
        description="The pictures (animation, plots): ready, pending (their job is yet to finish), failed, or none (no result yet)."
    )
    result: SimulationResultDocument | None = Field(
        None, description="Once the job has succeeded (left out of the list)."
    )


class SimulationStarted(ResponseModel):
    """POST /simulations: the new simulation's id and its job."""

    id: int
    job: Job


class SimulationPage(PageFields):
    items: list[SimulationDocument] = Field(description="Each without its result.")
