"""The simulation and comparison endpoints, end to end through the queue (SQLite and PostgreSQL).

Each test runs once per database; its simulations and searches are the same on both, so the
second database's jobs answer them from the session's cache (``shared_physics``,
:mod:`tests.shared_physics`) and the test pays on the second database for what that database
does: the rows, the jobs, the stored results and pictures."""

import io
import json
import math
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image
from sqlalchemy import func, select

from service.models import Analysis, Job, MarkerSet, Simulation
from service.simulations.schemas import SimulationDocument
from sim.body import build_body
from sim.whatif.baseline import template_setup
from sim.whatif.engine import simulate
from sim.whatif.posture import result_points
from sim.whatif.templates import template_baseline

pytestmark = pytest.mark.usefixtures("shared_physics")

SHORT = {"duration_s": 1.0, "output_rate_hz": 100.0}


def post(client, headers, body):
    return client.post("/api/v1/simulations", headers=headers, json=body)


def finished(client, headers, sim_id):
    r = client.get(f"/api/v1/simulations/{sim_id}", headers=headers)
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["status"] == "succeeded", body["job"]
    SimulationDocument.model_validate(body)  # the OpenAPI schema holds the real document
    assert set(body) <= set(SimulationDocument.model_fields)
    return body


#: The filmed jump's technique differs from the template's where the test hides it: the athlete
#: pre-activates the hip less, extends the knee 20 ms later and the ankle until 140 ms.
HIDDEN = {"knee_onset_s": 0.02, "hip_a0": 0.2, "ankle_end_s": 0.14}


def add_analysis(app, club_id, jump_id, athlete, with_markers=True):
    """Store the analysis of a long jump the torque-driven athlete made with a technique the test
    hides (:data:`HIDDEN`, known truth), as the analysis job would."""
    body = build_body("hominoid6", mass_kg=athlete["mass_kg"], height_m=athlete["height_m"], sex=athlete["sex"])
    template = template_baseline(body, "long_jump", sex=athlete["sex"])
    film = simulate(
        replace(template, technique=template.technique.replaced(**HIDDEN)).setup, duration_s=1.2, output_hz=500.0
    )
    data = film.to_contract()
    storage = app.state.storage
    key = f"clubs/{club_id}/jumps/{jump_id}/analysis-test.json"
    storage.put_bytes(key, json.dumps(data).encode())
    with app.state.session_factory.begin() as s:
        s.add(
            Analysis(
                club_id=club_id,
                jump_id=jump_id,
                options={"model": "hominoid6"},
                data_key=key,
                metrics=data["metrics"],
                plots={},
                warnings=[],
            )
        )
        if with_markers:
            pts = result_points(body, data)
            markers = {
                "capture_fps": 500.0,
                "frames": len(data["t"]),
                "markers": {
                    n: {"t": data["t"], "x_m": pts[n][:, 0].tolist(), "y_m": pts[n][:, 1].tolist()}
                    for n in ("hip", "knee", "ankle", "shoulder")
                },
            }
            mkey = f"clubs/{club_id}/jumps/{jump_id}/markers-test.json"
            storage.put_bytes(mkey, json.dumps(markers).encode())
            s.add(
                MarkerSet(
                    club_id=club_id,
                    jump_id=jump_id,
                    source="upload",
                    capture_fps=500.0,
                    frames=len(data["t"]),
                    data_key=mkey,
                    params={},
                    warnings=[],
                )
            )
    return data


def counts(app):
    with app.state.session_factory() as s:
        return s.scalar(select(func.count()).select_from(Simulation)), s.scalar(select(func.count()).select_from(Job))


def test_template_variant_end_to_end_with_pictures(client, club, athlete, drain, settings, monkeypatch):
    from collections import OrderedDict

    import sim.whatif.torque_baseline as torque_baseline
    import worker.jobs.simulation as simulation_job
    from worker.runner import drain as drain_queue

    _, headers = club
    r = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "template": "long_jump",
            "variations": {"approach_speed_scale": 1.1},
            **SHORT,
        },
    )
    assert r.status_code == 202, r.text
    sim_id, job = r.json()["id"], r.json()["job"]
    assert job["kind"] == "simulation" and job["status"] == "queued"
    assert drain_queue(settings, max_jobs=1) == 1  # the result first ...
    early = finished(client, headers, sim_id)
    assert early["pictures"] == "pending" and early["artifacts"] == {} and "metrics" in early["result"]
    # ... then its pictures, which run the variant and the re-matched baseline again from the
    # techniques the result stored: no timing search runs twice, and the runs are the result's
    drawn = {}

    def no_search(*args, **kwargs):
        raise AssertionError("the pictures job searched a timing again")

    def pictures(ctx, p, result, variant, base, compared):
        drawn.update(variant=variant.metrics, compared=compared.metrics)
        return real_pictures(ctx, p, result, variant, base, compared)

    real_pictures = simulation_job._pictures
    monkeypatch.setattr(torque_baseline, "optimise_technique", no_search)
    monkeypatch.setattr(torque_baseline, "_REMATCHED", OrderedDict())
    monkeypatch.setattr(simulation_job, "_pictures", pictures)
    assert drain() == 1
    body = finished(client, headers, sim_id)
    assert body["pictures"] == "ready" and body["result"] == early["result"]
    res = body["result"]
    for name in ("official_distance_m", "takeoff_velocity_y_m_s", "takeoff_peak_ground_reaction_bw"):
        assert (
            drawn["variant"][name] == res["metrics"][name] and drawn["compared"][name] == res["baseline_metrics"][name]
        )
    assert set(res["technique"]) == set(res["compared_with"]["technique"]) == set(res["baseline"]["technique"])
    assert res["technique"] != res["compared_with"]["technique"] != res["baseline"]["technique"]
    for key in ("t", "com", "segments", "joints", "metrics", "baseline_metrics", "differences", "joint_loads"):
        assert key in res
    assert res["metrics"]["horizontal_distance_m"] > res["baseline_metrics"]["horizontal_distance_m"]
    assert res["differences"]["horizontal_distance_m"] == pytest.approx(
        res["metrics"]["horizontal_distance_m"] - res["baseline_metrics"]["horizontal_distance_m"]
    )
    # the variant's timing is matched again to the faster approach, so it is compared with the
    # template matched again by the same search, and the response says so
    assert res["compared_with"]["baseline"] == "matched again"
    assert "compared with the baseline matched again" in res["variations_effect"]["approach_speed_scale"]
    # a template is the torque-driven athlete itself (issue 10), not the reproduction of a film: the
    # response says so and what the variation did to the drive
    assert res["baseline"]["driven_by"] == "torque generators"
    assert "touch-down speed 9.90 m/s" in res["variations_effect"]["approach_speed_scale"]
    assert res["joint_loads"]["phase"] == "takeoff"
    assert set(res["joint_loads"]["ratio"]) == {"hip", "knee", "ankle", "shoulder", "elbow"}
    _assert_simulated_load_checks(body, athlete)
    # hominoid6's template lands head first (tests/whatif/test_torque_template.py): the response says so
    (landing,) = [w for w in body["warnings"] if w["code"] == "landing_not_feet_first"]
    assert landing["details"]["trunk_turn_deg"] > landing["details"]["limit_deg"] and "segments12" in landing["message"]
    assert body["metrics"] == res["metrics"] and body["baseline_metrics"] == res["baseline_metrics"]
    video = client.get(body["artifacts"]["animation_video"], headers=headers)
    assert video.status_code == 200 and video.headers["content-type"].startswith("video/") and len(video.content) > 1000
    gif = client.get(f"/api/v1/simulations/{sim_id}/animation?format=gif", headers=headers)
    assert gif.headers["content-type"] == "image/gif" and Image.open(io.BytesIO(gif.content)).n_frames > 10
    png = client.get(f"/api/v1/simulations/{sim_id}/plots/comparison.png", headers=headers)
    assert png.status_code == 200 and Image.open(io.BytesIO(png.content)).format == "PNG"
    missing = client.get(f"/api/v1/simulations/{sim_id}/animation?of=markers", headers=headers)
    assert missing.status_code == 404 and "artifact_not_found" in missing.text
    assert client.delete(f"/api/v1/simulations/{sim_id}", headers=headers).status_code == 204
    assert client.get(f"/api/v1/simulations/{sim_id}", headers=headers).status_code == 404
    assert client.get(body["artifacts"]["animation_video"], headers=headers).status_code == 404


def test_from_jump_matches_its_takeoff_and_shows_markers(app, client, club, athlete, jump, drain):
    """A filmed long jump's baseline is its matching simulation (issue 10): the torque-driven
    athlete whose take-off reproduces the film's, the variation acting on that baseline."""
    club_id, headers = club
    film = add_analysis(app, club_id, jump["id"], athlete)
    r = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "from_jump": {"jump_id": jump["id"]},
            "variations": {"thrust_scale": {"hip": 1.2, "knee": 1.2, "ankle": 1.2}},
            **SHORT,
        },
    )
    assert r.status_code == 202, r.text
    drain()
    body = finished(client, headers, r.json()["id"])
    res, f = body["result"], film["metrics"]
    assert res["baseline"]["driven_by"] == "torque generators" and res["baseline"]["source"] == "matched film"
    takeoff = next(ph for ph in film["phases"] if ph["name"] == "takeoff")
    assert res["baseline"]["t_start"] == pytest.approx(takeoff["t_start"], abs=0.002)  # the film's touch-down
    match = res["matching"]
    # the matched take-off follows the film's: each velocity component within 2 %, the contact within
    # 5 ms, the segment angles within 3 deg RMS over the contact, and it says so (no warning)
    sim = match["simulated"]
    assert sim["takeoff_velocity_x_m_s"] == pytest.approx(f["takeoff_velocity_x_m_s"], rel=0.02)
    assert sim["takeoff_velocity_y_m_s"] == pytest.approx(f["takeoff_velocity_y_m_s"], rel=0.02)
    assert abs(match["contact_time_error_s"]) <= 0.005 and match["rms_segment_angle_deg"] < 3.0
    assert match["within_film_error"] and match["score"] < 3.0
    assert match["takeoff_velocity_error_m_s"] == pytest.approx(
        (match["takeoff_velocity_x_error_m_s"] ** 2 + match["takeoff_velocity_y_error_m_s"] ** 2) ** 0.5
    )
    assert match["evaluations"] > 0 and match["wall_time_s"] > 0
    assert not [w for w in body["warnings"] if w["code"] == "match_beyond_film_error"]
    # the baseline run itself leaves the board as the film did; sampled at 100 Hz its take-off
    # sample is up to 10 ms into the flight, where gravity has taken up to g x 10 ms off vy
    base, dt = res["baseline"]["metrics"], 1.0 / SHORT["output_rate_hz"]
    assert base["takeoff_velocity_x_m_s"] == pytest.approx(f["takeoff_velocity_x_m_s"], rel=0.02)
    assert (
        abs(base["takeoff_velocity_y_m_s"] - f["takeoff_velocity_y_m_s"])
        <= 0.02 * f["takeoff_velocity_y_m_s"] + 9.81 * dt
    )
    # a stronger leg (the strength x 1.2), its timing matched again, pushes the matched
    # athlete higher than the matched athlete whose timing the same search matched again (what it
    # is compared with).  (The knee alone x 1.1 does not: 1.686 m/s against the re-matched
    # baseline's 1.720.)
    compared = res["compared_with"]
    assert compared["baseline"] == "matched again" and compared["evaluations"] > 0
    assert set(compared["timing_moved_ms"]) == {
        f"{j}_{e}_s" for j in ("knee", "hip", "ankle") for e in ("onset", "end")
    }
    assert res["metrics"]["takeoff_velocity_y_m_s"] > res["baseline_metrics"]["takeoff_velocity_y_m_s"]
    assert compared["search_gain"]["takeoff_velocity_y_m_s"] == pytest.approx(
        res["baseline_metrics"]["takeoff_velocity_y_m_s"] - base["takeoff_velocity_y_m_s"]
    )
    assert "strength hip × 1.2, knee × 1.2, ankle × 1.2" in res["variations_effect"]["thrust_scale"]
    # the match is stored with the jump: a second what-if from it starts from the same baseline
    again = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "animation": False,
            "from_jump": {"jump_id": jump["id"]},
            **SHORT,
        },
    )
    drain()
    second = finished(client, headers, again.json()["id"])["result"]
    assert second["matching"] == match and second["baseline_metrics"] == base
    assert second["compared_with"]["baseline"] == "as it is"
    assert "markers_over_baseline_video" in body["artifacts"]
    late = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            **SHORT,
            "from_jump": {"jump_id": jump["id"], "t_start": 30.0},
        },
    )
    assert late.status_code == 422 and "t_start_out_of_range" in late.text
    other_model = post(
        client,
        headers,
        {"model": "segments12", "athlete_id": athlete["id"], **SHORT, "from_jump": {"jump_id": jump["id"]}},
    )
    assert other_model.status_code == 422 and "model_mismatch" in other_model.text
    gif = client.get(f"/api/v1/simulations/{body['id']}/animation?format=gif&of=markers", headers=headers)
    assert gif.status_code == 200 and gif.headers["content-type"] == "image/gif"


def test_bad_requests_answer_4xx_and_store_nothing(app, client, club, other_club, athlete, jump):
    _, headers = club
    _, other_headers = other_club
    base = {"model": "hominoid6", "athlete_id": athlete["id"], "template": "long_jump", **SHORT}
    cases = [
        ({**base, "athlete_id": 9999}, 404, "athlete_not_found"),
        ({**base, "template": None, "from_jump": {"jump_id": 9999}}, 404, "jump_not_found"),
        ({**base, "template": None, "from_jump": {"jump_id": jump["id"]}}, 422, "analysis_missing"),
        ({**base, "variations": {"approach_speed_scale": 3.0}}, 422, "0.5 to 1.5"),
        ({**base, "variations": {"thrust_scale": {"wrist": 1.1}}}, 422, "choose from"),
        (
            {**base, "variations": {"free_leg_angle_deg": 10}},
            422,
            "free_leg_angle_deg is taken by segments12, skater3d",
        ),
        (
            {**base, "sweep": {"grid": {"approach_speed_scale": [1.0] * 80, "thrust_scale.knee": [1.0] * 80}}},
            422,
            "sweep_too_large",
        ),
        ({**base, "sweep": {"grid": {"thrust_scale.knee": [1.0, 2.5]}}}, 422, "sweep variant 1"),
        ({**base, "template": "triple_jump"}, 422, "unknown_template"),
        ({**base, "from_jump": {"jump_id": jump["id"]}}, 422, "not both"),
        ({k: v for k, v in base.items() if k != "template"}, 422, "from_jump"),
        # beyond human range (issue 10): the template touches down at 9 m/s; x 1.4 would be 12.6 m/s
        ({**base, "variations": {"approach_speed_scale": 1.4}}, 422, "beyond_human_range"),
        ({**base, "sweep": {"grid": {"approach_speed_scale": [1.0, 1.35]}}}, 422, "at most about 11.5 m/s"),
    ]
    for body, status, text in cases:
        r = post(client, headers, body)
        assert r.status_code == status, (body, r.text)
        assert text in r.text and "error" in r.json()
    r = post(client, headers, {**base, "variations": {"approach_speed_scale": 1.4}}).json()["error"]
    assert r["details"]["max_touchdown_speed_m_s"] == 11.5 and r["details"]["touchdown_speed_m_s"] == pytest.approx(
        12.6
    )
    assert post(client, other_headers, base).status_code == 404  # another club's athlete
    assert counts(app) == (0, 0)


def test_sweep_split_into_chunk_jobs_equals_single_simulations(client, club, athlete, drain, monkeypatch):
    import service.simulations.service as sims

    monkeypatch.setattr(sims, "CHUNK_VARIANTS", 4)
    _, headers = club
    grid = {"approach_speed_scale": [0.95, 1.0, 1.05], "thrust_scale.knee": [0.9, 1.0, 1.1]}
    r = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "template": "long_jump",
            "sweep": {"grid": grid, "objective": "horizontal_distance_m"},
            "animation": False,
            **SHORT,
        },
    )
    assert r.status_code == 202, r.text
    sim_id = r.json()["id"]
    jobs = client.get("/api/v1/jobs", headers=headers).json()["items"]
    assert sorted(j["kind"] for j in jobs) == ["simulation", "sweep", "sweep", "sweep"]
    drain()
    body = finished(client, headers, sim_id)
    res = body["result"]
    assert len(res["rows"]) == 9 and res["sweep"]["count"] == 9
    assert res["rows"][0]["variations"] == {"approach_speed_scale": 0.95, "thrust_scale": {"knee": 0.9}}
    # the best row passes over the rows warned of (sim.whatif.sweep.best_rows) wherever others score
    best, clean = res["best"], [row for row in res["rows"] if not row["warnings"]]
    assert best["value"] == max(row["metrics"]["horizontal_distance_m"] for row in clean or res["rows"])
    assert best["passed_over"] == sum(
        1 for row in res["rows"] if row["warnings"] and row["metrics"]["horizontal_distance_m"] > best["value"]
    )
    assert best["warnings"] == ([] if clean else res["rows"][best["index"]]["warnings"])
    assert "metric_vs_parameter" in " ".join(body["artifacts"])
    one = res["rows"][5]
    # a sweep keeps each variant's activation timing (issue 10: matching it again per variant would
    # cost a search each), so the single run it equals is the one that keeps it too
    single = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "template": "long_jump",
            "variations": one["variations"],
            "keep_timing": True,
            "animation": False,
            **SHORT,
        },
    ).json()
    drain()
    alone = finished(client, headers, single["id"])
    # the row reads the landing's loads over its impact (sim.whatif.sweep.row_metrics), the single
    # run over its whole record; every other figure is the same
    impact = (
        "peak_joint_force_bw",
        "peak_joint_moment_nm",
        "peak_ground_reaction_bw",
        "landing_peak_ground_reaction_bw",
    )
    row_only = ("load_peaks_until_s", "takeoff_peak_joint_power_w", "landing_trunk_turn_deg")
    assert {k: v for k, v in alone["metrics"].items() if k not in impact} == {
        k: v for k, v in one["metrics"].items() if k not in (*impact, *row_only, "landing_first_touch_ahead_of_com_m")
    }
    # and the row carries the warnings the single run carries of its result (its landing, human range)
    judged = ("landing_not_feet_first", "beyond_human_range")
    assert one["warnings"] == [w for w in alone["warnings"] if w["code"] in judged]
    until = one["metrics"]["load_peaks_until_s"]
    assert until == pytest.approx(alone["metrics"]["landing_time_s"] + 0.1)
    cut = np.array(alone["result"]["t"]) < until - 0.5 / SHORT["output_rate_hz"]
    moments = {
        j: float(np.abs(np.array(alone["result"]["joints"][j]["moment"])[cut]).max())
        for j in one["metrics"]["peak_joint_moment_nm"]
    }
    assert one["metrics"]["peak_joint_moment_nm"] == pytest.approx(moments, rel=1e-12)


def test_compare_jumps_and_simulations(app, client, club, other_club, athlete, jump, drain):
    club_id, headers = club
    add_analysis(app, club_id, jump["id"], athlete, with_markers=False)
    ids = []
    for k in (1.0, 1.1):
        r = post(
            client,
            headers,
            {
                "model": "hominoid6",
                "athlete_id": athlete["id"],
                "template": "long_jump",
                "variations": {"approach_speed_scale": k},
                "animation": False,
                **SHORT,
            },
        )
        ids.append(r.json()["id"])
    drain()
    r = client.get(f"/api/v1/compare?jumps={jump['id']}&simulations={ids[0]},{ids[1]}", headers=headers)
    assert r.status_code == 200, r.text
    body = r.json()
    assert [it["kind"] for it in body["items"]] == ["jump", "simulation", "simulation"]
    first = body["items"][0]["metrics"]["horizontal_distance_m"]
    third = body["items"][2]
    assert third["differences"]["horizontal_distance_m"] == pytest.approx(
        third["metrics"]["horizontal_distance_m"] - first
    )
    assert body["items"][0]["differences"]["horizontal_distance_m"] == 0.0
    # the template as it is against a faster approach whose timing a search matched again: part of
    # their difference is the search's, and the comparison says so with what it gains alone
    assert [it["compared_with"]["baseline"] for it in body["items"][1:]] == ["as it is", "matched again"]
    (w,) = body["warnings"]
    assert w["code"] == "timing_matched_again" and w["details"]["matched_again"] == [ids[1]]
    assert w["details"]["search_gain"][str(ids[1])] == third["compared_with"]["search_gain"]
    curve = body["curves"][1]
    k = min(range(len(curve["t"])), key=lambda i: abs(curve["t"][i]))
    assert abs(curve["t"][k]) < 0.011 and abs(curve["com_x"][k]) < 0.1 and "knee" in curve["joint_angles_deg"]
    # the simulation's stick-figure ghost: its points placed on rigid segments (the shank keeps its
    # length at every sample), aligned as the curve (the foot near x = 0 and on the ground at take-off)
    points = curve["points"]
    knee, ankle = points["knee"], points["ankle"]
    shank = [math.dist((knee["x"][i], knee["y"][i]), (ankle["x"][i], ankle["y"][i])) for i in range(len(curve["t"]))]
    assert len(points["knee"]["x"]) == len(curve["t"]) and max(shank) - min(shank) < 1e-9 and 0.3 < shank[0] < 0.6
    assert abs(points["toe"]["x"][k]) < 1.0 and min(points["toe"]["y"][k], points["heel"]["y"][k]) < 0.05
    png = client.get(f"/api/v1/compare?simulations={ids[0]},{ids[1]}&format=png", headers=headers)
    assert png.headers["content-type"] == "image/png"
    assert client.get(f"/api/v1/compare?simulations={ids[0]}", headers=headers).status_code == 422
    assert client.get(f"/api/v1/compare?simulations={ids[0]},x", headers=headers).status_code == 422
    _, other = other_club
    assert client.get(f"/api/v1/compare?simulations={ids[0]},{ids[1]}", headers=other).status_code == 404
    assert client.get(f"/api/v1/simulations/{ids[0]}", headers=other).status_code == 404


def _assert_simulated_load_checks(sim, athlete):
    """A long jumper's variant: its take-off's vertical ground reaction (its own time series, the athlete's
    weight) against the triple jump's take-offs (Ramey & Williams 1985), flagged above 12 BW, the
    warning beside it; its landing (no range of a long jump's) for scale only."""
    from sim.constants import G

    res = sim["result"]
    takeoff = next(p for p in res["phases"] if p["name"] == "takeoff")
    fy = [f for t, f in zip(res["t"], res["ground_reaction"]["fy"]) if takeoff["t_start"] <= t <= takeoff["t_end"]]
    peak = max(fy) / (athlete["mass_kg"] * G)
    (ramey,) = [c for c in res["load_checks"] if c["source"].startswith("Ramey") and c["phase"] == "takeoff"]
    assert ramey["value"] == pytest.approx(peak) and ramey["comparable"] and ramey["flagged"] == (peak > 12.0)
    assert not any(
        c["flagged"] for c in res["load_checks"] if c["phase"] == "landing" and c["kind"] == "published_range"
    )
    flagged = [w for w in sim["warnings"] if w["code"] == "load_above_published_range"]
    assert len(flagged) == sum(c["flagged"] for c in res["load_checks"] if c["kind"] == "published_range")
    assert all("Ramey" in w["message"] and f"{peak:.1f} BW" in w["message"] for w in flagged)
    # its take-off moments against the most the athlete's muscles produce (sim.strength_checks): the
    # torque-driven athlete's generators are the tables', so none passes the strongest table's ceiling
    strength = {c["joint"]: c for c in res["load_checks"] if c["kind"] == "strength"}
    assert {"hip", "knee", "ankle"} <= set(strength) and {c["phase"] for c in strength.values()} == {"takeoff"}
    inside = [i for i, t in enumerate(res["t"]) if takeoff["t_start"] <= t <= takeoff["t_end"]]
    for joint, c in strength.items():
        # the knee's counter-clockwise moment on the shank extends it; the hip's and ankle's flex them
        ext = [(1 if joint.startswith("knee") else -1) * res["joints"][joint]["moment"][i] for i in inside]
        sense = [m for m in ext if (m >= 0) == (c["at"]["direction"] == "extension")]
        assert c["value"] == pytest.approx(max(abs(m) for m in sense) / athlete["mass_kg"], abs=1e-3)
        assert not c["flagged"] and 0 < c["at"]["share"] < 1
    assert not [w for w in sim["warnings"] if w["code"] == "moment_above_strength"]


def test_skater3d_requests_go_to_the_3d_skater(client, club, drain):
    _, headers = club
    skater = client.post(
        "/api/v1/athletes",
        headers=headers,
        json={"name": "Ina Axel", "discipline": "figure_skating", "sex": "female", "height_m": 1.60, "mass_kg": 50.0},
    ).json()
    base = {
        "model": "skater3d",
        "athlete_id": skater["id"],
        "template": "axel",
        "rotations": 1.5,
        "duration_s": 2.0,
        "output_rate_hz": 100.0,
    }
    bad = post(client, headers, {**base, "variations": {"thrust_scale": {"knee": 2.0}}})  # out of 0-1.5
    assert bad.status_code == 422 and "thrust_scale" in bad.text
    arm_stop = post(client, headers, {**base, "variations": {"arm_stop_time_s": 0.2}})
    assert arm_stop.status_code == 422 and "arm_stop_time_s" in arm_stop.text and "open_time_s" in arm_stop.text
    assert post(client, headers, {**base, "variations": {"pull_in_tightness": 1.5}}).status_code == 422
    assert post(client, headers, {**base, "duration_s": 4.0}).status_code == 422
    assert post(client, headers, {**base, "template": "long_jump"}).status_code == 422
    r = post(client, headers, {**base, "variations": {"pull_in_tightness": 1.0}})
    assert r.status_code == 202, r.text
    drain()
    res = finished(client, headers, r.json()["id"])["result"]
    assert res["model"] == "skater3d"
    # the contract's shape, the names of an analysis (with z): a 3-D result compares field by field
    n = len(res["t"])
    assert {"t", "com", "segments", "joints", "metrics", "baseline_metrics"} <= set(res)
    assert {"x", "y", "z", "vx", "vy", "vz"} <= set(res["com"]) and len(res["com"]["vz"]) == n
    assert {"trunk", "upper_arm_left", "upper_arm_right"} <= set(res["segments"])
    assert {"qw", "qx", "qy", "qz", "wx", "wy", "wz"} <= set(res["segments"]["trunk"])
    assert all(set(j) == {"fx", "fy", "fz"} and len(j["fy"]) == n for j in res["joints"].values())
    assert res["variations"] == {"pull_in_tightness": 1.0} and "variations_applied" in res
    # pulling the arms in tighter spins faster: more revolutions in the same flight
    assert res["metrics"]["revolutions"] > res["baseline_metrics"]["revolutions"]
    assert res["differences"]["revolutions"] > 0
    # its landing's vertical ground reaction against the skating landings' range (a skating jump's own)
    (ridge,) = [c for c in res["load_checks"] if c["phase"] == "landing" and c["comparable"]]
    assert ridge["value"] == pytest.approx(res["metrics"]["landing_peak_ground_reaction_bw"])
    assert (ridge["low"], ridge["high"]) == (5.0, 8.0) and ridge["flagged"] == (ridge["value"] > 8.0)
    # the pictures job draws the 3-D animation (side view and from above, the baseline as a ghost)
    drain()
    sim = client.get(f"/api/v1/simulations/{r.json()['id']}", headers=headers).json()
    assert sim["pictures"] == "ready" and {"animation_video", "animation_gif"} <= set(sim["artifacts"])
    gif = client.get(sim["artifacts"]["animation_gif"], headers=headers)
    assert gif.status_code == 200 and gif.headers["content-type"] == "image/gif" and gif.content[:3] == b"GIF"


def test_a_filmed_skating_jump_starts_the_3d_skater_from_its_take_off(app, client, club, drain):
    """``from_jump`` of an analysed axel (what the jump page posts): the 3-D skater leaves the ice with
    the film's v_x and v_y, reports the film's contact time, and names what one camera cannot give."""
    club_id, headers = club
    skater = client.post(
        "/api/v1/athletes",
        headers=headers,
        json={"name": "Ina Film", "discipline": "figure_skating", "sex": "female", "height_m": 1.60, "mass_kg": 50.0},
    ).json()
    jump = client.post("/api/v1/jumps", headers=headers, json={"athlete_id": skater["id"], "jump_type": "axel"}).json()
    measured = {"takeoff_velocity_x_m_s": 4.2, "takeoff_velocity_y_m_s": 2.6, "contact_time_s": 0.12}
    key = f"clubs/{club_id}/jumps/{jump['id']}/analysis-test.json"
    app.state.storage.put_bytes(key, json.dumps({"t": [0.0, 0.01, 0.02, 0.03], "metrics": measured}).encode())
    with app.state.session_factory.begin() as s:
        s.add(
            Analysis(
                club_id=club_id,
                jump_id=jump["id"],
                options={"model": "hominoid6", "surface": "ice"},
                data_key=key,
                metrics=measured,
                plots={},
                warnings=[],
            )
        )
    body = {"model": "skater3d", "athlete_id": skater["id"], "from_jump": {"jump_id": jump["id"]}, "duration_s": 1.2}
    r = post(client, headers, {**body, "rotations": 1.5})
    assert r.status_code == 202, r.text
    drain()
    res = finished(client, headers, r.json()["id"])["result"]
    m = res["metrics"]
    assert m["takeoff_velocity_x_m_s"] == pytest.approx(4.2, abs=0.05)
    assert 2.0 < m["takeoff_velocity_y_m_s"] <= 2.6 + 1e-9  # the film's, to rounding (summed over segments)
    assert m["contact_time_s"] == 0.12
    assert m["overrides"] == {"film_vx_m_s": 4.2, "film_vy_m_s": 2.6, "film_contact_time_s": 0.12}
    assert any("angular_momentum" in q for q in res["takeoff"]["not_from_film"])
    assert res["baseline_metrics"]["overrides"] == m["overrides"]  # the baseline is the filmed take-off too


def test_cancelled_sweep_computes_nothing_and_lists(app, client, club, athlete, drain, monkeypatch):
    import service.simulations.service as sims

    monkeypatch.setattr(sims, "CHUNK_VARIANTS", 2)
    _, headers = club
    r = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "template": "long_jump",
            "sweep": {"list": [{"approach_speed_scale": 0.9 + 0.05 * i} for i in range(4)]},
            "animation": False,
            **SHORT,
        },
    )
    sim_id, job_id = r.json()["id"], r.json()["job"]["id"]
    assert client.post(f"/api/v1/jobs/{job_id}/cancel", headers=headers).json()["job"]["status"] == "cancelled"
    drain()
    body = client.get(f"/api/v1/simulations/{sim_id}", headers=headers).json()
    assert body["status"] == "cancelled" and "result" not in body
    queued = post(
        client, headers, {"model": "hominoid6", "athlete_id": athlete["id"], "template": "long_jump", **SHORT}
    )
    assert client.delete(f"/api/v1/simulations/{queued.json()['id']}", headers=headers).status_code == 409
    chunks = [j for j in client.get("/api/v1/jobs?kind=sweep", headers=headers).json()["items"]]
    assert len(chunks) == 2 and all(j["result"]["computed"] is False for j in chunks)
    listed = client.get(f"/api/v1/simulations?athlete_id={athlete['id']}", headers=headers).json()
    assert listed["total"] == 2 and listed["items"][1]["id"] == sim_id and "result" not in listed["items"][1]


def test_optimisation_through_the_api(client, club, drain):
    _, headers = club
    skater = client.post(
        "/api/v1/athletes",
        headers=headers,
        json={"name": "Ola Loop", "discipline": "figure_skating", "sex": "female", "height_m": 1.70, "mass_kg": 62.0},
    ).json()
    body = {
        "model": "hominoid6",
        "athlete_id": skater["id"],
        "template": "skating_jump",
        "animation": False,
        **SHORT,
        "optimise": {
            "objective": "jump_height_m",
            "parameters": {"thrust_scale.knee": [0.8, 1.4]},
            "max_joint_load_increase": 0.2,
            "max_evaluations": 12,
        },
    }
    bad = post(
        client, headers, {**body, "optimise": {**body["optimise"], "parameters": {"thrust_scale.knee": [0.8, 3.0]}}}
    )
    assert bad.status_code == 422 and "0 to 1.5" in bad.text
    r = post(client, headers, body)
    assert r.status_code == 202, r.text
    drain()
    res = finished(client, headers, r.json()["id"])["result"]
    opt = res["optimisation"]
    assert opt["optimum"]["value"] >= opt["baseline_value"] and opt["optimum"]["max_load_ratio"] <= 1.2
    assert opt["feet_first_required"] is False and opt["optimum"]["landing_not_feet_first"] is False  # on ice
    assert 0 < len(opt["path"]) == opt["evaluations"] <= 13
    assert res["metrics"]["jump_height_m"] == pytest.approx(opt["optimum"]["value"])


def test_whole_chain_markers_analysis_simulation(client, club, athlete, jump, drain):
    """Markers of a jump the simulator made, uploaded, analysed by the analysis job, then varied."""
    _, headers = club
    body = build_body("hominoid6", mass_kg=athlete["mass_kg"], height_m=athlete["height_m"], sex=athlete["sex"])
    setup, _ = template_setup(body, "skating_jump")
    film = simulate(setup, duration_s=1.0, output_hz=500.0).to_contract()
    pts = result_points(body, film)
    markers = {
        "capture_fps": 500.0,
        "markers": {n: {"t": film["t"], "x_m": p[:, 0].tolist(), "y_m": p[:, 1].tolist()} for n, p in pts.items()},
    }
    up = client.put(f"/api/v1/jumps/{jump['id']}/markers", headers=headers, json=markers)
    assert up.status_code == 201, up.text
    # a skating take-off, analysed on ice: its baseline is the reproduction (the torque-driven
    # skater is not yet validated); a filmed long jump's is its matching simulation (above)
    a = client.post(
        f"/api/v1/jumps/{jump['id']}/analyses", headers=headers, json={"model": "hominoid6", "surface": "ice"}
    )
    assert a.status_code == 202, a.text
    drain()
    base = {
        "model": "hominoid6",
        "athlete_id": athlete["id"],
        "from_jump": {"jump_id": jump["id"]},
        "animation": False,
        **SHORT,
    }
    sims = [post(client, headers, {**base, "variations": {"approach_speed_scale": k}}).json()["id"] for k in (0.9, 1.1)]
    drain()
    slow, fast = (finished(client, headers, s)["result"] for s in sims)
    rep = slow["baseline"]["reproduction"]
    assert slow["baseline"]["reproduced"] == "the filmed jump's analysis"
    # the film is the simulator's own: its baseline follows it within the 2 cm and 3° (0.4 mm and
    # 0.15° today), each joint's error computed from the run, not only reported
    assert set(rep["joint_angle_rms_deg"]) == set(body.joint_names)
    assert rep["com_max_error_m"] < 0.02 and max(rep["joint_angle_rms_deg"].values()) < 3.0 and rep["within_tolerance"]
    assert slow["baseline_metrics"] == fast["baseline_metrics"]
    assert slow["metrics"]["horizontal_distance_m"] < fast["metrics"]["horizontal_distance_m"]


def test_from_a_jump_whose_film_starts_with_a_marker_hidden(client, club, athlete, jump, drain):
    """The hip under the forearm for the first 40 frames (null): no CoM there; the simulation from
    the jump starts where the film has one (it failed with baseline_failed before)."""
    _, headers = club
    body = build_body("hominoid6", mass_kg=athlete["mass_kg"], height_m=athlete["height_m"], sex=athlete["sex"])
    setup, _ = template_setup(body, "skating_jump")
    film = simulate(setup, duration_s=0.8, output_hz=500.0).to_contract()
    pts = result_points(body, film)
    hidden = 40
    markers = {
        "capture_fps": 500.0,
        "markers": {
            n: {
                "t": film["t"],
                "x_m": [None if n == "hip" and i < hidden else float(v) for i, v in enumerate(p[:, 0])],
                "y_m": [None if n == "hip" and i < hidden else float(v) for i, v in enumerate(p[:, 1])],
            }
            for n, p in pts.items()
        },
    }
    assert client.put(f"/api/v1/jumps/{jump['id']}/markers", headers=headers, json=markers).status_code == 201
    client.post(f"/api/v1/jumps/{jump['id']}/analyses", headers=headers, json={"model": "hominoid6", "surface": "ice"})
    drain()
    r = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "from_jump": {"jump_id": jump["id"]},
            "animation": False,
            **SHORT,
        },
    )
    drain()
    done = finished(client, headers, r.json()["id"])
    assert done["status"] == "succeeded", done
    assert done["result"]["baseline"]["t_start"] >= film["t"][hidden]


def test_a_variant_beyond_a_joint_range_fails_with_the_reason(client, club, athlete, drain):
    _, headers = club
    r = post(
        client,
        headers,
        {
            "model": "hominoid6",
            "athlete_id": athlete["id"],
            "template": "long_jump",
            "variations": {"takeoff_posture_deg": {"knee": 30.0}},
            "animation": False,
            **SHORT,
        },
    )
    assert r.status_code == 202
    drain()
    body = client.get(f"/api/v1/simulations/{r.json()['id']}", headers=headers).json()
    assert body["status"] == "failed" and "result" not in body
    assert body["job"]["error"]["code"] == "variation_out_of_range" and "knee" in body["job"]["error"]["message"]
    assert body["job"]["attempts"] == 1 and body["pictures"] == "none"
