"""simulation: a what-if simulation, sweep or optimisation of one request (``simulations`` row).

Payload: ``{"simulation_id", "chunks": [[start, stop], …]}``.  The job builds the baseline (a
template, or from the jump's analysis: a filmed long jump's matching simulation, a filmed skating
jump's reproduction), simulates it and the requested variant, and writes the result JSON to storage; the ``simulations`` row is filled in the job's completion transaction, so
a result exists exactly when its job succeeded.  That same transaction enqueues the pictures: a
second ``simulation`` job (payload ``{"simulation_id", "pictures": true}``) draws the animation
(video and GIF) and the plots, so that the numbers do not wait for the drawing.

A filmed long jump's match (:func:`sim.whatif.matching.match_film`, a search of a few hundred
simulations, reported as the job's progress) is stored once with the jump (:func:`match_key`:
technique, approach speed, support leg, report), so that the pictures job, a sweep's chunk jobs
and every later what-if of the same analysis and athlete start from it without a search.

A sweep split into ``sweep`` chunk jobs (``chunks`` not empty) is assembled here: this job runs any
chunk no worker has started, waits for the running ones, then reads every chunk's rows
(``chunks/<start>.json``).  A sweep of one chunk runs here entirely.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, replace
from datetime import timezone
from typing import Any, Callable, Mapping

from sqlalchemy import select

from service.jobs.service import enqueue
from service.models import Analysis, Athlete, Job, Jump, MarkerSet, Simulation, utcnow
from service.storage_keys import RESULT_JSON, simulation_prefix
from sim.body import Body, build_body
from sim.catalogue import OPTIMISE_MAX_EVALUATIONS, OPTIMISE_MAX_JOINT_LOAD_INCREASE
from sim.simulation import SimulationError, SimulationResult
from sim.warning import warning
from sim.whatif.baseline import BaselineError, from_analysis, from_template, reproduction
from sim.whatif.compare import aligned_curves, compared_as_it_is, joint_load_peaks, metric_differences
from sim.whatif.engine import simulate
from sim.whatif.human_range import BeyondHumanRange, landing_warnings, result_warnings, takeoff_peak_joint_power_w
from sim.whatif.matching import match_film, match_warning
from sim.whatif.optimise import optimise
from sim.whatif.strategy import ReproductionStrategy, TorqueStrategy, reached_notes
from sim.whatif.sweep import best_rows, expand_sweep, merged, row_warnings, variant_metrics
from sim.whatif.technique import Technique
from sim.whatif.templates import template_baseline
from sim.whatif.variations import validate_variations
from worker.context import JobContext
from worker.errors import JobError

#: Variants per batch call inside a chunk (a progress and cancellation point between calls).
BATCH = 25
#: How often the assembling job looks for chunks finished by other workers (s).
POLL_S = 0.2
#: The templates served by the torque-driven athlete, and the events whose filmed jumps start from a
#: matching simulation of it; the skating jump's torque-driven take-off from a deep bend on the
#: blade is not yet validated (its jumps do not yet rise steadily with strength), so the skating
#: template and filmed skating jumps keep the reproduction of :mod:`sim.whatif.baseline` for now.
TORQUE_TEMPLATES = ("long_jump",)
#: The share of a from-jump job's progress that its matching search takes (the search's
#: simulations are most of the job's work).
MATCH_PROGRESS = 0.6
#: Default sweep objective by what is simulated.
DEFAULT_OBJECTIVE = {"long_jump": "official_distance_m", "figure_skating": "flight_time_s", "skater3d": "revolutions"}


@dataclass
class Prepared:
    """Everything a simulation or sweep job computes from: the request and its baseline."""

    simulation_id: int
    request: dict[str, Any]
    athlete: dict[str, Any]
    body: Body | None
    strategy: TorqueStrategy | ReproductionStrategy | None
    film: SimulationResult | None
    analysis: dict | None
    markers: dict | None
    variations: dict[str, Any]
    validate: Callable[[Mapping[str, Any]], dict[str, Any]]
    #: A filmed jump's matching simulation, as stored (:func:`match_key`, module doc).
    match: dict | None = None

    @property
    def baseline(self):
        return None if self.strategy is None else self.strategy.baseline

    def planar(self) -> tuple[Body, TorqueStrategy | ReproductionStrategy]:
        """The 2-D body and strategy: every model but skater3d has them (:func:`prepare`)."""
        if self.body is None or self.strategy is None:
            raise RuntimeError(f"a {self.model} job has no 2-D body and strategy (only skater3d goes without)")
        return self.body, self.strategy

    @property
    def model(self) -> str:
        return self.request["model"]

    @property
    def duration_s(self) -> float:
        return float(self.request["duration_s"])

    @property
    def rate(self) -> float:
        return float(self.request.get("output_rate_hz", 200.0))

    @property
    def prefix(self) -> str:
        return simulation_prefix(self.athlete["club_id"], self.simulation_id)

    def skater3d_jump(self) -> tuple[str, float | None]:
        if self.request.get("template"):
            return self.request["template"], self.request.get("rotations")
        return self.athlete["jump_type"], self.request.get("rotations", self.athlete.get("jump_rotations"))


@dataclass
class _Row:
    """What the job reads of its simulation in the database: the request, the athlete, where its
    analysis, markers and stored match are, and the surface jumped on."""

    request: dict[str, Any]
    athlete: dict[str, Any]
    analysis_key: str | None = None
    markers_key: str | None = None
    match_at: str | None = None
    surface: str = "track"


def _read_row(ctx: JobContext, sim_id: int) -> _Row:
    with ctx.session() as session:
        sim = session.get(Simulation, sim_id)
        if sim is None or sim.club_id != ctx.club_id:
            raise JobError("simulation_gone", f"Simulation {sim_id} was deleted before it ran; nothing to do.")
        request = dict(sim.request)
        a = session.get(Athlete, sim.athlete_id)
        if a is None:
            raise JobError(
                "simulation_gone", f"The athlete of simulation {sim_id} was deleted before it ran; nothing to do."
            )
        athlete = {
            "club_id": sim.club_id,
            "mass_kg": a.mass_kg,
            "height_m": a.height_m,
            "sex": a.sex,
            "discipline": a.discipline,
        }
        row = _Row(request, athlete, surface="ice" if a.discipline == "figure_skating" else "track")
        if request.get("analysis_id") is not None:
            an = session.get(Analysis, request["analysis_id"])
            if an is None or sim.jump_id is None:  # a deleted jump takes its analyses with it
                raise JobError(
                    "analysis_gone",
                    "The jump's analysis was deleted before the simulation ran; analyse the jump again and resubmit.",
                )
            row.analysis_key = an.data_key
            row.match_at = match_key(sim.club_id, sim.jump_id, an.id, request["model"], a)
            row.surface = (an.options or {}).get("surface", row.surface)
            row.markers_key = session.scalars(
                select(MarkerSet.data_key)
                .where(MarkerSet.club_id == sim.club_id, MarkerSet.jump_id == sim.jump_id)
                .order_by(MarkerSet.created_at.desc(), MarkerSet.id.desc())
                .limit(1)
            ).first()
        if request["model"] == "skater3d" and sim.jump_id is not None:
            jump = session.get(Jump, sim.jump_id)
            if jump is None:
                raise JobError("simulation_gone", "The jump was deleted before the simulation ran; nothing to do.")
            athlete["jump_type"], athlete["jump_rotations"] = jump.jump_type, jump.rotations
    return row


def _strategy(ctx: JobContext, row: _Row, body: Body, analysis: dict | None):
    """The baseline's strategy (a filmed long jump's match, a filmed jump's reproduction, a
    template) and the stored match it started from (or None)."""
    request, sex = row.request, row.athlete["sex"]
    keep_timing = bool(request.get("keep_timing", False))
    event = "skating_jump" if row.surface == "ice" else "long_jump"
    if analysis is not None and event in TORQUE_TEMPLATES:
        if row.match_at is None:
            raise RuntimeError("a filmed jump's row has no match key (it is set with its analysis)")
        match = matched_baseline(ctx, row.match_at, body, sex, analysis, event)
        matched = replace(
            template_baseline(body, event, sex=sex),
            technique=Technique.from_mapping(match["technique"]),
            approach_speed_m_s=match["approach_speed_m_s"],
            stance=match["stance"],
            source="matched film",
        )
        return TorqueStrategy(matched, keep_timing=keep_timing), match
    if analysis is not None:
        t_start = (request.get("from_jump") or {}).get("t_start")
        return ReproductionStrategy(from_analysis(body, analysis, t_start=t_start, surface=row.surface)), None
    if request["template"] in TORQUE_TEMPLATES:
        return TorqueStrategy(template_baseline(body, request["template"], sex=sex), keep_timing=keep_timing), None
    # the skating template still reproduces its joint-angle programme (see TORQUE_TEMPLATES)
    baseline = from_template(body, request["template"], duration_s=float(request["duration_s"]))[0]
    return ReproductionStrategy(baseline), None


def prepare(ctx: JobContext) -> Prepared:
    """The request, athlete, analysis and markers of the job's simulation, and its baseline."""
    sim_id = ctx.payload["simulation_id"]
    row = _read_row(ctx, sim_id)
    request, athlete = row.request, row.athlete
    analysis = json.loads(ctx.storage.get_bytes(row.analysis_key)) if row.analysis_key else None
    markers_key = row.markers_key
    markers = (
        json.loads(ctx.storage.get_bytes(markers_key)) if markers_key and ctx.storage.exists(markers_key) else None
    )
    raw = request.get("variations") or {}
    if request["model"] == "skater3d":
        from sim import skater3d  # the 3-D kernels load only in jobs that need them

        p = Prepared(sim_id, request, athlete, None, None, None, analysis, markers, {}, dict)  # validate: below
        jump_type, rotations = p.skater3d_jump()
        p.validate = lambda v: skater3d.validate_variations(jump_type, rotations, v)
        p.variations = raw
        return p
    body = build_body(request["model"], mass_kg=athlete["mass_kg"], height_m=athlete["height_m"], sex=athlete["sex"])
    duration = float(request["duration_s"])
    try:
        strategy, match = _strategy(ctx, row, body, analysis)
    except (BaselineError, ValueError) as e:
        raise JobError("baseline_failed", f"The simulation cannot start from this jump: {e}.") from None

    def validate(v: Mapping[str, Any]) -> dict[str, Any]:
        return validate_variations(
            v, model=body.model, duration_s=duration, joints=body.joint_names, segments=body.segment_names
        )

    return Prepared(sim_id, request, athlete, body, strategy, None, analysis, markers, validate(raw), validate, match)


def match_key(club_id: int, jump_id: int, analysis_id: int, model: str, athlete: Athlete) -> str:
    """Where a jump's matching simulation is stored: with the jump (deleted with it), one per
    analysis, model and athlete body (a re-analysis or a corrected mass or height matches again)."""
    return (
        f"clubs/{club_id}/jumps/{jump_id}/matches/analysis-{analysis_id}-{model}-{athlete.sex}-"
        f"{athlete.mass_kg:g}kg-{athlete.height_m:g}m.json"
    )


def matched_baseline(ctx: JobContext, key: str, body: Body, sex: str, analysis: dict, event: str) -> dict:
    """The filmed jump's matching simulation (technique, approach speed, support leg, report, the
    film's touch-down time): as stored at ``key``, or searched now (its progress reported within
    :data:`MATCH_PROGRESS`) and stored."""
    if ctx.storage.exists(key):
        return json.loads(ctx.storage.get_bytes(key))
    start = time.perf_counter()
    ctx.progress(0.0, "matching the filmed take-off")
    m, t_touchdown = match_film(
        template_baseline(body, event, sex=sex),
        analysis,
        progress=lambda f: ctx.progress(MATCH_PROGRESS * f, "matching the filmed take-off"),
    )
    tb = m.baseline
    out = {
        "technique": tb.technique.as_dict(),
        "approach_speed_m_s": tb.approach_speed_m_s,
        "stance": tb.stance,
        "t_touchdown_s": t_touchdown,
        "report": {**m.report, "wall_time_s": time.perf_counter() - start},
    }
    ctx.storage.put_bytes(key, json.dumps(out, allow_nan=False).encode())
    out["searched_now"] = True
    return out


class _ProgressAfter:
    """The job context with progress reported in what is left after ``start`` (a matching search
    took the job's first share)."""

    def __init__(self, ctx: JobContext, start: float):
        self._ctx, self._start = ctx, start

    def progress(self, fraction: float, stage: str) -> None:
        self._ctx.progress(self._start + (1.0 - self._start) * fraction, stage)

    def __getattr__(self, name: str):
        return getattr(self._ctx, name)


def continued(ctx: JobContext, p: Prepared):
    """``ctx``, or after a matching search run by this job, ``ctx`` with the rest of the progress
    after :data:`MATCH_PROGRESS`."""
    return _ProgressAfter(ctx, MATCH_PROGRESS) if p.match and p.match.get("searched_now") else ctx


def sweep_pairs(p: Prepared) -> list[tuple[dict, dict]]:
    """The sweep's (requested, validated) variants, as checked when the request came in."""
    return expand_sweep(
        p.request["sweep"],
        base=p.request.get("variations") or {},
        model=p.model,
        duration_s=p.duration_s,
        joints=p.body.joint_names if p.body else (),
        segments=p.body.segment_names if p.body else (),
        validate=p.validate if p.model == "skater3d" else None,
    )


def chunk_key(p: Prepared, start: int) -> str:
    return f"{p.prefix}/chunks/{start:05d}.json"


def _skater3d_metrics(p: Prepared, variants: list[dict], workers: int = 2) -> list[dict]:
    from sim import skater3d

    jump_type, rotations = p.skater3d_jump()
    runs = skater3d.skater_jump_batch(
        p.athlete["mass_kg"],
        p.athlete["height_m"],
        p.athlete["sex"],
        jump_type,
        rotations,
        variants,
        duration_s=p.duration_s,
        output_hz=p.rate,
        workers=workers,
    )
    return [dict(r.metrics) for r in runs]


def compute_rows(
    ctx: JobContext,
    p: Prepared,
    pairs: list[tuple[dict, dict]],
    start: int,
    stop: int,
    span: tuple[float, float],
    total: int,
) -> list[dict]:
    """Metrics of variants ``start:stop`` in batches, reporting progress within ``span``."""
    out: list[dict] = []
    for a in range(start, stop, BATCH):
        b = min(a + BATCH, stop)
        variants = [v for _, v in pairs[a:b]]
        if p.model == "skater3d":
            out += _skater3d_metrics(p, variants)
        else:
            out += variant_metrics(p.planar()[1], variants, duration_s=p.duration_s, output_hz=p.rate)
        done = span[0] + (span[1] - span[0]) * (b - start) / max(1, stop - start)
        ctx.progress(done, f"sweep: variants {start + 1}-{b} of {total}")
    return out


def write_chunk(ctx: JobContext, p: Prepared, start: int, rows: list[dict]) -> None:
    ctx.storage.put_bytes(chunk_key(p, start), json.dumps({"start": start, "metrics": rows}).encode())


def _chunk_jobs(ctx: JobContext, sim_id: int) -> dict[int, Job]:
    """The sweep chunk jobs of this simulation, by their first variant."""
    with ctx.session() as session:
        jobs = session.scalars(select(Job).where(Job.club_id == ctx.club_id, Job.kind == "sweep")).all()
        for job in jobs:
            session.expunge(job)
    return {j.payload["start"]: j for j in jobs if j.payload.get("simulation_id") == sim_id}


def _busy(job: Job | None) -> bool:
    """Whether another worker is computing this chunk now (running, its lease still valid)."""
    if job is None or job.status != "running" or job.lease_expires_at is None:
        return False
    expires = job.lease_expires_at
    if expires.tzinfo is None:
        expires = expires.replace(tzinfo=timezone.utc)
    return expires > utcnow()


def sweep_metrics(ctx: JobContext, p: Prepared, pairs: list[tuple[dict, dict]]) -> list[dict]:
    """Every variant's metrics: computed here, or gathered from the chunk jobs (see module doc)."""
    chunks = [tuple(c) for c in ctx.payload.get("chunks") or []]
    total = len(pairs)
    if not chunks:
        return compute_rows(ctx, p, pairs, 0, total, (0.1, 0.8), total)
    rows: dict[int, list[dict]] = {}
    while len(rows) < len(chunks):
        for start, stop in chunks:
            key = chunk_key(p, start)
            if start not in rows and ctx.storage.exists(key):
                rows[start] = json.loads(ctx.storage.get_bytes(key))["metrics"]
        missing = [c for c in chunks if c[0] not in rows]
        done = sum(b - a for a, b in chunks if a in rows)
        ctx.progress(0.1 + 0.7 * done / total, f"sweep: {done} of {total} variants done")
        if not missing:
            break
        jobs = _chunk_jobs(ctx, p.simulation_id)
        idle = [c for c in missing if not _busy(jobs.get(c[0]))]
        if idle:
            start, stop = idle[0]
            rows[start] = compute_rows(
                ctx, p, pairs, start, stop, (0.1 + 0.7 * done / total, 0.1 + 0.7 * (done + stop - start) / total), total
            )
            write_chunk(ctx, p, start, rows[start])
        else:
            time.sleep(POLL_S)
    return [m for start, _ in chunks for m in rows[start]]


def _objective(p: Prepared) -> str:
    sweep = p.request.get("sweep") or {}
    if sweep.get("objective"):
        return sweep["objective"]
    return DEFAULT_OBJECTIVE["skater3d" if p.model == "skater3d" else p.athlete["discipline"]]


def _sweep_summary(p: Prepared, pairs, metrics: list[dict]) -> dict[str, Any]:
    """The sweep's rows (a 2-D row with the warnings a single run of it would carry of its result,
    :func:`sim.whatif.sweep.row_warnings`) and its best rows (warned rows passed over where others score)."""
    rows = [{"variations": req, "metrics": m} for (req, _), m in zip(pairs, metrics)]
    if p.model != "skater3d":
        event = p.baseline.event if isinstance(p.strategy, TorqueStrategy) else None
        for r in rows:
            r["warnings"] = row_warnings(
                r["metrics"], model=p.model, event=event, sex=p.athlete["sex"], mass_kg=p.athlete["mass_kg"]
            )
    per_objective = best_rows(rows)
    objective = _objective(p)
    sweep = p.request["sweep"]
    return {
        "rows": rows,
        "best": per_objective.get(objective),
        "objective": objective,
        "best_per_objective": per_objective,
        "parameters": list(sweep.get("grid", {})),
        "count": len(rows),
        "failed": sum(1 for m in metrics if "error" in m),
        "activation_timing": "kept for every variant (a sweep does not match it again per variant)",
    }


def _run_progress(ctx: JobContext, lo: float, hi: float, stage: str) -> Callable[[float], None]:
    return lambda f: ctx.progress(lo + (hi - lo) * f, stage)


def _chosen(ctx: JobContext, p: Prepared) -> tuple[dict, dict, dict[str, Any]]:
    """The variations asked for and validated: the request's, a sweep's best or the optimum
    merged in; and the sweep's or the optimisation's result fields."""
    chosen, requested = p.variations, p.request.get("variations") or {}
    extra, best = _sweep_table(ctx, p)
    if best is not None:
        requested = merged(requested, best)
        chosen = p.validate(requested)
    elif p.request.get("optimise"):
        o = p.request["optimise"]
        ctx.progress(0.1, "optimising")
        out = optimise(
            p.planar()[1],
            objective=o["objective"],
            parameters={k: tuple(v) for k, v in o["parameters"].items()},
            base_variations=requested,
            max_joint_load_increase=o.get("max_joint_load_increase", OPTIMISE_MAX_JOINT_LOAD_INCREASE),
            max_evaluations=o.get("max_evaluations", OPTIMISE_MAX_EVALUATIONS),
            duration_s=p.duration_s,
            output_hz=p.rate,
            progress=_run_progress(ctx, 0.1, 0.8, "optimising"),
        )
        extra["optimisation"] = {k: v for k, v in out.items()}
        requested = merged(requested, out["optimum"]["variations"])
        chosen = p.validate(requested)
    return requested, chosen, extra


def _variant(ctx: JobContext, p: Prepared, chosen: dict, base: SimulationResult):
    """The variant's run (the baseline's own without variations), what each variation did, and a
    torque-driven variant's technique (its timing matched again where it was; None for a
    reproduced jump): the result stores it, so that its pictures need no search."""
    _, strategy = p.planar()
    if not chosen:
        own = strategy.athlete.technique.as_dict() if isinstance(strategy, TorqueStrategy) else None
        return base, {}, own
    ctx.progress(0.82, "simulating the variant")
    try:
        if isinstance(strategy, TorqueStrategy):
            athlete, effects = strategy.varied_baseline(chosen)
            setup, technique = athlete.setup, athlete.technique.as_dict()
        else:
            (setup, effects), technique = strategy.setup_for(chosen), None
    except BeyondHumanRange as e:
        raise JobError("beyond_human_range", f"{e}.") from None
    problem = strategy.start_problem(setup)
    if problem:
        raise JobError("variation_out_of_range", f"This variant cannot start: {problem}. Choose a smaller change.")
    return simulate(setup, duration_s=p.duration_s, output_hz=p.rate), effects, technique


def _reproduction_source(p: Prepared, base: SimulationResult) -> tuple[dict, list[dict]]:
    """A reproduced baseline's ``baseline`` field, with a note where it strays from its source."""
    warnings: list[dict] = []
    rep = reproduction(p.baseline, base)
    if not rep["within_tolerance"]:
        warnings.append(
            warning(
                "note",
                f"The baseline follows its source within {100 * rep['com_max_error_m']:.1f} cm "
                f"(CoM) and {rep['worst_joint_angle_rms_deg']:.1f}° RMS (joint angles), beyond the "
                f"2 cm / 3° aimed at: read the variant's differences to the baseline rather than its "
                f"absolute figures.",
                com_max_error_m=rep["com_max_error_m"],
                worst_joint_angle_rms_deg=rep["worst_joint_angle_rms_deg"],
            )
        )
    source = {
        "source": p.baseline.source,
        "t_start": p.baseline.t_start,
        "takeoff_s": list(p.baseline.takeoff_s),
        "support_leg": p.baseline.stance or "near",
        "reproduction": rep,
        "driven_by": "the source's joint moments and the tracking of its joint angles",
        "reproduced": "the filmed jump's analysis" if p.analysis is not None else "the template's own simulated jump",
    }
    return source, warnings


def _match_source(p: Prepared, match: dict[str, Any], source: dict, result: dict) -> list[dict]:
    """A matched film's time origin in ``source`` and its report in ``result``; its warnings."""
    warnings: list[dict] = []
    # the matching simulation starts at the film's touch-down: its t = 0 is the film's t_start
    source.update(
        t_start=match["t_touchdown_s"],
        matched="the filmed jump's analysis",
        time_origin="t = 0 is the film's touch-down at t_start",
    )
    result["matching"] = match["report"]
    w = match_warning(match["report"])
    if w is not None:
        warnings.append(w)
    t_asked = (p.request.get("from_jump") or {}).get("t_start")
    if t_asked is not None and abs(t_asked - match["t_touchdown_s"]) > 1e-9:
        warnings.append(
            warning(
                "note",
                f"A matching simulation starts at the film's touch-down "
                f"({match['t_touchdown_s']:g} s); from_jump.t_start {t_asked:g} s is not used.",
                t_start=t_asked,
                t_touchdown_s=match["t_touchdown_s"],
            )
        )
    return warnings


def _torque_source(p: Prepared, result: dict, variant: SimulationResult) -> tuple[dict, list[dict]]:
    """A torque-driven baseline's ``baseline`` field; the match's and the human-range warnings."""
    tb = p.baseline
    source = {
        "source": tb.source,
        "t_start": 0.0,
        "support_leg": "far" if tb.stance else "near",
        "driven_by": "torque generators",
        "technique": tb.technique.as_dict(),
        "strength_level": tb.level,
        "touchdown_speed_m_s": tb.touchdown_speed_m_s,
    }
    warnings = _match_source(p, p.match, source, result) if p.match is not None else []
    warnings += result_warnings(
        variant.metrics,
        event=tb.event,
        sex=p.athlete["sex"],
        mass_kg=p.athlete["mass_kg"],
        peak_joint_power_w=takeoff_peak_joint_power_w(variant),
    )
    return source, warnings


def _load_and_sweep_notes(loads: dict, extra: dict) -> list[dict]:
    """Notes on joint forces raised by more than 20 %, on sweep variants that failed and on warned
    rows the sweep's best passed over."""
    warnings: list[dict] = []
    if loads["flagged"]:
        warnings.append(
            warning(
                "note",
                f"This variant raises the take-off's peak joint force by more than 20 % at: "
                f"{', '.join(loads['flagged'])}.",
                joints=loads["flagged"],
            )
        )
    if extra.get("sweep", {}).get("failed"):
        warnings.append(
            warning(
                "note",
                f"{extra['sweep']['failed']} sweep variant(s) could not be simulated; their rows carry the error.",
                failed=extra["sweep"]["failed"],
            )
        )
    best = extra.get("sweep", {}).get("best") or {}
    if best.get("passed_over"):
        warnings.append(
            warning(
                "note",
                f"The sweep's best row passes over {best['passed_over']} row(s) that scored higher but carry "
                "warnings (a landing no jumper makes, or a figure beyond human range): each row lists its own.",
                passed_over=best["passed_over"],
            )
        )
    return warnings


def _result_2d(
    ctx: JobContext, p: Prepared
) -> tuple[dict, dict, list[dict[str, Any]], SimulationResult, SimulationResult | None]:
    """The result JSON of a 2-D request, with its baseline and variant runs."""
    ctx.progress(0.02, "simulating the baseline")
    base = simulate(
        p.planar()[1].base_setup(),
        duration_s=p.duration_s,
        output_hz=p.rate,
        progress=_run_progress(ctx, 0.02, 0.1, "simulating the baseline"),
    )
    requested, chosen, extra = _chosen(ctx, p)
    variant, effects, technique = _variant(ctx, p, chosen, base)
    compared, compared_with = _compared(ctx, p, chosen, base)
    result = variant.to_contract()
    result.update(extra)
    if technique is not None:
        result["technique"] = technique
    if isinstance(p.strategy, ReproductionStrategy):
        source, warnings = _reproduction_source(p, base)
    else:
        source, warnings = _torque_source(p, result, variant)
    source["metrics"] = base.metrics  # the unvaried baseline's own (baseline_metrics: what it is compared with)
    warnings += reached_notes(chosen, compared.metrics, variant.metrics, effects)
    warnings += landing_warnings(variant)
    loads = joint_load_peaks(variant.metrics, compared.metrics)
    warnings += _load_and_sweep_notes(loads, extra)
    result.update(
        variations=requested,
        variations_applied=chosen,
        variations_effect=effects,
        baseline_metrics=compared.metrics,
        differences=metric_differences(compared.metrics, variant.metrics),
        compared_with=compared_with,
        joint_loads=loads,
        baseline=source,
    )
    return result, compared.metrics, warnings, variant, base


#: The metrics whose gain by the re-matching search alone ``compared_with.search_gain`` reports.
SEARCH_GAIN_METRICS = ("official_distance_m", "jump_height_m", "takeoff_velocity_y_m_s")


def _compared(ctx: JobContext, p: Prepared, chosen: dict, base: SimulationResult) -> tuple[SimulationResult, dict]:
    """The run the variant is compared with and what it is (the response's ``compared_with``):
    the baseline's own run, or where the variant's timing is matched again, the baseline matched
    again by the same search (:meth:`TorqueStrategy.compared_with`), with what that search alone
    gained on the baseline (``search_gain``: the re-matched baseline's metric minus the unvaried one's)."""
    if not chosen:
        return base, compared_as_it_is("the baseline itself: no variations")
    setup, what = p.planar()[1].compared_with(chosen)
    if setup is None:
        return base, what
    ctx.progress(0.86, "simulating the baseline matched again")
    run = simulate(setup, duration_s=p.duration_s, output_hz=p.rate)
    a, b = base.metrics, run.metrics
    what["search_gain"] = {
        m: b[m] - a[m] for m in SEARCH_GAIN_METRICS if isinstance(a.get(m), float) and isinstance(b.get(m), float)
    }
    return run, what


def _sweep_table(ctx: JobContext, p: Prepared) -> tuple[dict[str, Any], dict | None]:
    """A sweep request's result fields (rows, best, summary) and its best variations; nothing else
    for a request without a sweep."""
    if not p.request.get("sweep"):
        return {}, None
    pairs = sweep_pairs(p)
    summary = _sweep_summary(p, pairs, sweep_metrics(ctx, p, pairs))
    extra = {"rows": summary.pop("rows"), "best": summary["best"], "sweep": summary}
    return extra, (summary["best"]["variations"] if summary["best"] is not None else None)


def _result_3d(ctx: JobContext, p: Prepared) -> tuple[dict, dict, list[dict[str, Any]]]:
    from sim import skater3d

    jump_type, rotations = p.skater3d_jump()
    ctx.progress(0.05, "simulating the 3-D baseline")
    args: dict[str, Any] = dict(
        duration_s=p.duration_s, output_hz=p.rate, film=skater3d.film_takeoff((p.analysis or {}).get("metrics"))
    )
    base = skater3d.skater_jump(
        p.athlete["mass_kg"], p.athlete["height_m"], p.athlete["sex"], jump_type, rotations, {}, **args
    )
    requested = p.request.get("variations") or {}
    extra, best = _sweep_table(ctx, p)
    if best is not None:
        requested = merged(requested, best)
    ctx.progress(0.85, "simulating the 3-D variant")
    run = skater3d.skater_jump(
        p.athlete["mass_kg"], p.athlete["height_m"], p.athlete["sex"], jump_type, rotations, requested, **args
    )
    # the contract's shape (Skater3DResult.as_contract: com, segments, joints {fx, fy, fz}, points
    # {x, y, z}, ...), with the baseline's metrics, the differences and the variations asked for
    result = {
        **run.as_contract(),
        "baseline_metrics": dict(base.metrics),
        "differences": metric_differences(base.metrics, run.metrics),
        "variations": requested,
        "variations_applied": dict(run.variations),
        **extra,
    }
    return result, dict(base.metrics), list(run.warnings or [])


def _animations(
    ctx: JobContext, p: Prepared, variant_d: dict, ghost_d: dict | None, base_d: dict | None
) -> dict[str, bytes]:
    """The variant over the run it is compared with (``ghost_d``) as video and GIF, and the filmed
    markers over the baseline (``base_d``, the variant where it is the baseline)."""
    from plots.animation import encode_gif, encode_video, stick_figure_frames

    out: dict[str, bytes] = {}
    ctx.progress(0.88, "rendering the animation")
    body, _ = p.planar()
    frames = stick_figure_frames(
        body, variant_d, ghost=ghost_d, title="variant over baseline" if ghost_d else "baseline"
    )
    data, ext, _ = encode_video(frames)
    out[f"animation_video.{ext}"] = data
    out["animation_gif.gif"] = encode_gif(frames)
    if p.markers is not None:
        base_c = base_d or variant_d
        shift = p.match["t_touchdown_s"] if p.match is not None else 0.0  # a match's t = 0 is the touch-down
        markers = {n: {**m, "t": [t - shift for t in m["t"]]} for n, m in (p.markers.get("markers") or {}).items()}
        frames = stick_figure_frames(body, base_c, markers=markers, title="filmed markers over baseline")
        data, ext, _ = encode_video(frames)
        out[f"markers_over_baseline_video.{ext}"] = data
        out["markers_over_baseline_gif.gif"] = encode_gif(frames)
    return out


def _comparison(p: Prepared, variant_d: dict, base_d: dict | None) -> dict[str, bytes]:
    """The joint angles of the filmed jump, the baseline and the variant on one time axis."""
    from plots.comparison import comparison_png

    joints = {j.name: (j.parent, j.child) for j in p.planar()[0].joints}
    curves, labels = [], []
    for label, r in (
        ("filmed jump", p.analysis),
        ("baseline", base_d),
        ("variant" if base_d else "baseline", variant_d),
    ):
        if r is not None:
            try:
                curves.append(aligned_curves(r, joints))
                labels.append(label)
            except ValueError:
                pass
    return {"comparison_png.png": comparison_png(curves, labels)} if curves else {}


def _pictures(ctx: JobContext, p: Prepared, result: dict, variant, base, compared) -> dict[str, bytes]:
    """The artifacts of a 2-D result: animation (video, GIF), markers over the baseline, plots;
    the variant drawn over the run it is compared with (``compared``, the result's
    ``compared_with``)."""
    from plots.whatif_plots import joint_loads_png, metric_vs_parameter_png

    base_d = base.to_contract() if variant is not base else None
    ghost_d = base_d if compared is base else compared.to_contract()
    out = _animations(ctx, p, result, ghost_d, base_d) if p.request.get("animation", True) else {}
    ctx.progress(0.94, "drawing the plots")
    out.update(_comparison(p, result, ghost_d))
    loads = result["joint_loads"]
    out["joint_loads_png.png"] = joint_loads_png(
        loads["peak_bw"], loads["baseline_peak_bw"], "take-off" if loads.get("phase") == "takeoff" else "whole record"
    )
    if "sweep" in result:
        s = result["sweep"]
        names = ("official_distance_m", "horizontal_distance_m", "flight_time_s", "jump_height_m")
        metrics = [m for m in names if m == s["objective"]] + [m for m in names if m != s["objective"]]
        # the rows keep the baseline's timing (the sweep's activation_timing): drawn against the
        # unvaried baseline, not against the re-matched one a re-matched best is compared with
        # (a result stored before baseline.metrics was kept: its baseline_metrics are the unvaried)
        unvaried = result["baseline"].get("metrics", result["baseline_metrics"])
        out["metric_vs_parameter_png.png"] = metric_vs_parameter_png(result["rows"], s["parameters"], metrics, unvaried)
    return out


def run(ctx: JobContext) -> dict:
    """The result of the request (payload ``simulation_id``), or its pictures (``pictures``: true)."""
    if ctx.payload.get("pictures"):
        return run_pictures(ctx)
    p = prepare(ctx)
    ctx = continued(ctx, p)
    try:
        if p.model == "skater3d":
            result, base_metrics, warnings = _result_3d(ctx, p)
        else:
            result, base_metrics, warnings, _, _ = _result_2d(ctx, p)
    except SimulationError as e:
        raise JobError("simulation_exploded", f"{e}.") from None
    except ValueError as e:  # input the request checks could not see (e.g. the 3-D skater's own limits)
        raise JobError("invalid_simulation", f"{e}.") from None
    ctx.progress(0.97, "storing the result")
    data_key = f"{p.prefix}/{RESULT_JSON}"
    ctx.storage.put_bytes(data_key, json.dumps(result, allow_nan=False).encode())
    metrics = result["metrics"]

    def store(session) -> None:
        sim = session.get(Simulation, p.simulation_id)
        if sim is None:
            return
        sim.data_key, sim.metrics, sim.baseline_metrics, sim.warnings = data_key, metrics, base_metrics, warnings
        enqueue(
            session,
            club_id=ctx.club_id,
            kind="simulation",
            payload={"simulation_id": p.simulation_id, "pictures": True},
        )

    ctx.on_commit(store)
    return {"simulation_id": p.simulation_id, "variants": len(result.get("rows", [])) or 1}


def _skater3d_pictures(ctx: JobContext, p: Prepared, result: dict) -> dict[str, bytes]:
    """The 3-D jump's animation (video, GIF): side view and view from above, the baseline as a ghost."""
    if not p.request.get("animation", True):
        return {}
    from sim import skater3d
    from plots.animation import encode_gif, encode_video
    from plots.skater_animation import skater_frames, skater_result_for_animation

    ctx.progress(0.3, "simulating the 3-D baseline again")
    jump_type, rotations = p.skater3d_jump()
    base = skater3d.skater_jump(
        p.athlete["mass_kg"],
        p.athlete["height_m"],
        p.athlete["sex"],
        jump_type,
        rotations,
        {},
        duration_s=p.duration_s,
        output_hz=p.rate,
    )
    ghost = skater_result_for_animation(base) if result.get("variations") else None
    ctx.progress(0.6, "rendering the animation")
    frames = skater_frames(result, ghost=ghost, title="variant over baseline" if ghost else "baseline")
    data, ext, _ = encode_video(frames)
    return {f"animation_video.{ext}": data, "animation_gif.gif": encode_gif(frames)}


def _stored_runs(
    ctx: JobContext, p: Prepared, strategy: Any, result: dict, applied: dict, base: SimulationResult
) -> tuple[SimulationResult, SimulationResult]:
    """The variant's run and the run it is compared with, again, bit for bit the result's: a
    torque-driven variant's from the techniques the result stored (its ``technique``, and
    ``compared_with.technique`` where the baseline was matched again), so that neither timing
    search runs twice; a reproduced jump's (and a result stored without its technique) from its
    variations."""

    def run(setup):
        return simulate(setup, duration_s=p.duration_s, output_hz=p.rate)

    if not isinstance(strategy, TorqueStrategy) or "technique" not in result:
        return run(strategy.setup_for(applied)[0]), _compared(ctx, p, applied, base)[0]
    variant = run(strategy.setup_with(applied, result["technique"]))
    matched = (result.get("compared_with") or {}).get("technique")
    return variant, (base if matched is None else run(strategy.compared_setup_with(matched)))


def run_pictures(ctx: JobContext) -> dict:
    """The pictures of a stored result: the baseline and variant are simulated again (bit for bit the
    runs of the result) and drawn; the artifacts are recorded with the job."""
    p = prepare(ctx)
    with ctx.session() as session:
        sim = session.get(Simulation, p.simulation_id)
        data_key = None if sim is None else sim.data_key
    if data_key is None:
        raise JobError("simulation_gone", f"Simulation {p.simulation_id} has no stored result to draw; nothing to do.")
    result = json.loads(ctx.storage.get_bytes(data_key))
    if p.model == "skater3d":
        pictures = _skater3d_pictures(ctx, p, result)
        if "sweep" in result:
            from plots.whatif_plots import metric_vs_parameter_png

            s = result["sweep"]
            pictures["metric_vs_parameter_png.png"] = metric_vs_parameter_png(
                result["rows"], s["parameters"], [s["objective"], "flight_time_s"], result["baseline_metrics"]
            )
    else:
        ctx.progress(0.05, "simulating the baseline again")
        _, strategy = p.planar()
        base = simulate(strategy.base_setup(), duration_s=p.duration_s, output_hz=p.rate)
        applied = result.get("variations_applied") or {}
        variant, compared = _stored_runs(ctx, p, strategy, result, applied, base) if applied else (base, base)
        pictures = _pictures(ctx, p, result, variant, base, compared)
    artifacts = {}
    for name, data in pictures.items():
        stem, ext = name.rsplit(".", 1)
        key = f"{p.prefix}/{stem}.{ext}"
        ctx.storage.put_bytes(key, data)
        artifacts[stem] = key

    def store(session) -> None:
        sim = session.get(Simulation, p.simulation_id)
        if sim is not None:
            sim.artifacts = artifacts

    ctx.on_commit(store)
    return {"simulation_id": p.simulation_id, "artifacts": sorted(artifacts)}
