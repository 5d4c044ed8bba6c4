"""The ``analysis`` job: a jump's markers in, its biomechanics out (:func:`sim.analysis.analyse_markers`).

Payload: ``{"jump_id", "marker_set_id", "options": <the API request less plot_time_s>, "plot_time_s"?}``.
It reads the marker set the request was checked against and the athlete's mass, height and sex,
analyses them with progress, writes the analysis JSON (the contract's shape) and the PNG plots to
storage under ``clubs/{club}/jumps/{jump}/analyses/job-{job}/``, and adds the ``analyses`` row in the
job's completion transaction.  Bad input found only now (a marker with no position in any frame,
too few frames) fails the job with code ``invalid_markers`` (``invalid_athlete`` for the athlete's
mass, height or sex) and the analysis's own message.
"""
from __future__ import annotations

import json

from service.analyses.service import analysis_prefix
from service.models import Analysis, Athlete, Jump, MarkerSet
from sim.analysis import AnalysisInputError, analyse_markers
from sim.analysis import Athlete as AthleteBody
from worker.context import JobContext
from worker.errors import JobError
from worker.plots.analysis_plots import PLOT_NAMES, analysis_plots, stick_figure_png


def run(ctx: JobContext) -> dict:
    p = ctx.payload
    ctx.progress(0.0, "loading markers")
    with ctx.session() as session:
        jump = session.get(Jump, p["jump_id"])
        ms = session.get(MarkerSet, p.get("marker_set_id"))
        if jump is None or jump.club_id != ctx.club_id:
            raise JobError("jump_gone", f"Jump {p['jump_id']} was deleted before its analysis ran.")
        if ms is None or ms.club_id != ctx.club_id:
            raise JobError("markers_gone", "The marker set this analysis was asked for was deleted; start the "
                                           "analysis again.")
        athlete = session.get(Athlete, jump.athlete_id)
        person = AthleteBody(athlete.mass_kg, athlete.height_m, athlete.sex)
        data_key, jump_id, jump_type = ms.data_key, jump.id, jump.jump_type
    markers = json.loads(ctx.storage.get_bytes(data_key))
    options = dict(p["options"])
    options.setdefault("surface", "track" if jump_type == "long_jump" else "ice")

    def progress(fraction: float, stage: str) -> None:
        ctx.progress(0.05 + 0.75 * fraction, stage)

    try:
        result = analyse_markers(markers, person, options, progress=progress)
    except AnalysisInputError as e:
        code = "invalid_athlete" if (e.field or "").startswith("athlete") else "invalid_markers"
        raise JobError(code, e.message) from None
    doc = result.to_contract()
    ctx.progress(0.85, "drawing plots")
    plots = analysis_plots(doc)
    if p.get("plot_time_s") is not None:
        plots["stick_figure"] = stick_figure_png(doc, p["plot_time_s"])
    prefix = analysis_prefix(ctx.club_id, jump_id, f"job-{ctx.job_id}")
    ctx.progress(0.95, "storing")
    ctx.storage.put_bytes(f"{prefix}/analysis.json", json.dumps(doc, separators=(",", ":")).encode())
    keys = {}
    for name in PLOT_NAMES:
        keys[name] = f"{prefix}/{name}.png"
        ctx.storage.put_bytes(keys[name], plots[name])

    def record(session) -> None:
        session.add(Analysis(club_id=ctx.club_id, jump_id=jump_id, job_id=ctx.job_id, options=options,
                             data_key=f"{prefix}/analysis.json", metrics=result.metrics, plots=keys,
                             warnings=list(result.warnings)))

    ctx.on_commit(record)
    ctx.progress(1.0, "done")
    return {"jump_id": jump_id, "model": result.model, "frames": int(result.t.size),
            "cutoff_hz": result.filter["cutoff_hz"], "warnings": len(result.warnings)}
