"""Variation names, bounds and sweep expansion (pure validation, no simulation), and what each
variation does through the service (its simulations run once for both databases: ``shared_physics``,
:mod:`tests.shared_physics`)."""

import numpy as np
import pytest

from sim.whatif.sweep import MAX_VARIANTS, SweepTooLarge, best_rows, expand_sweep, merged, sweep_size
from sim.whatif.variations import BOUNDS, VariationError, validate_variations

JOINTS = ["hip", "knee", "ankle", "shoulder", "elbow"]
SEGMENTS = ["trunk", "thigh", "shank", "foot", "upper_arm", "forearm"]


def check(v, model="hominoid6", duration_s=1.0):
    return validate_variations(v, model=model, duration_s=duration_s, joints=JOINTS, segments=SEGMENTS)


def test_neutral_values_are_dropped_so_they_equal_absence():
    neutral = {
        "approach_speed_scale": 1.0,
        "thrust_scale": {"knee": 1, "hip": 1.0},
        "takeoff_posture_deg": {"trunk": 0},
        "takeoff_duration_scale": 1.0,
        "timing_shift_s": {"knee": 0.0},
    }
    assert check(neutral) == {} == check(None) == check({})


def test_in_range_values_are_kept_as_floats():
    v = check(
        {
            "approach_speed_scale": 1.2,
            "thrust_scale": {"knee": 1.3, "hip": 1.0},
            "takeoff_posture_deg": {"trunk": -5, "knee": 10},
            "arm_stop_time_s": 0.1,
        }
    )
    assert v == {
        "approach_speed_scale": 1.2,
        "thrust_scale": {"knee": 1.3},
        "takeoff_posture_deg": {"trunk": -5.0, "knee": 10.0},
        "arm_stop_time_s": 0.1,
    }


@pytest.mark.parametrize("name", [n for n, b in BOUNDS.items() if "hominoid6" in b.models])
def test_each_bound_is_enforced_with_the_range_in_the_message(name):
    b = BOUNDS[name]
    high = b.high_for(0.8)
    for bad in (b.low - 0.01, high + 0.01):
        value = {"knee": bad} if b.keyed else bad
        with pytest.raises(VariationError) as e:
            check({name: value}, duration_s=0.8)
        assert f"{b.low:g} to {high:g}" in str(e.value)
        assert e.value.field.startswith(f"variations.{name}")
    value = {"knee": b.low} if b.keyed else b.low  # the bounds themselves are allowed
    check({name: value}, duration_s=0.8)


def test_unknown_names_joints_and_bad_types_are_named():
    with pytest.raises(VariationError, match="unknown variation"):
        check({"approach_speed": 1.1})
    with pytest.raises(VariationError, match="choose from hip, knee"):
        check({"thrust_scale": {"wrist": 1.1}})
    with pytest.raises(VariationError, match="trunk"):  # segments are allowed for posture only
        check({"thrust_scale": {"trunk": 1.1}})
    with pytest.raises(VariationError, match="must be a number"):
        check({"approach_speed_scale": "fast"})
    with pytest.raises(VariationError, match="must be a finite"):
        check({"approach_speed_scale": float("nan")})
    with pytest.raises(VariationError, match="must be an object"):
        check({"thrust_scale": 1.2})


def test_model_specific_variations():
    with pytest.raises(VariationError, match="not available for hominoid6.*taken by segments12, skater3d"):
        check({"free_leg_angle_deg": 10})  # one bilateral leg: no free leg
    with pytest.raises(VariationError, match="not available"):
        check({"pull_in_tightness": 0.5})
    assert check({"free_leg_angle_deg": 10}, model="segments12") == {"free_leg_angle_deg": 10.0}
    assert validate_variations({"pull_in_tightness": 0.5}, model="skater3d", duration_s=1) == {"pull_in_tightness": 0.5}


def test_grid_expands_every_combination_in_order_over_the_base():
    rows = expand_sweep(
        {"grid": {"approach_speed_scale": [0.9, 1.0, 1.1], "thrust_scale.knee": [1.0, 1.2]}},
        base={"thrust_scale": {"hip": 1.1}},
        model="hominoid6",
        duration_s=1.0,
        joints=JOINTS,
        segments=SEGMENTS,
    )
    assert len(rows) == 6
    assert rows[0][0] == {"approach_speed_scale": 0.9, "thrust_scale": {"knee": 1.0}}
    assert rows[0][1] == {"approach_speed_scale": 0.9, "thrust_scale": {"hip": 1.1}}
    assert rows[3][1] == {"thrust_scale": {"hip": 1.1, "knee": 1.2}}  # 1.0 × neutral dropped
    assert [r[0]["approach_speed_scale"] for r in rows] == [0.9, 0.9, 1.0, 1.0, 1.1, 1.1]


def test_list_sweep_and_errors_name_the_variant():
    rows = expand_sweep(
        {"list": [{"approach_speed_scale": 1.1}, {}]}, model="hominoid6", duration_s=1, joints=JOINTS, segments=SEGMENTS
    )
    assert [r[1] for r in rows] == [{"approach_speed_scale": 1.1}, {}]
    with pytest.raises(VariationError, match="sweep variant 1"):
        expand_sweep({"list": [{}, {"approach_speed_scale": 3}]}, model="hominoid6", duration_s=1)
    with pytest.raises(VariationError, match="per joint"):
        expand_sweep({"grid": {"thrust_scale": [1, 2]}}, model="hominoid6", duration_s=1)
    with pytest.raises(VariationError, match="objective"):
        expand_sweep({"list": [{}], "objective": "style"}, model="hominoid6", duration_s=1)
    with pytest.raises(VariationError, match="grid"):
        expand_sweep({}, model="hominoid6", duration_s=1)


def test_sweep_over_the_limit_is_refused_before_expanding():
    grid = {
        "approach_speed_scale": [1.0] * 100,
        "takeoff_duration_scale": [1.0] * 100,
        "thrust_scale.knee": [1.0] * 100,
    }  # 10^6 combinations: never built
    assert sweep_size({"grid": grid}) == 1_000_000
    with pytest.raises(SweepTooLarge, match=f"limit of {MAX_VARIANTS}"):
        expand_sweep({"grid": grid}, model="hominoid6", duration_s=1)
    ok = {"approach_speed_scale": [1.0] * 50, "thrust_scale.knee": [1.0] * 100}
    assert len(expand_sweep({"grid": ok}, model="hominoid6", duration_s=1)) == MAX_VARIANTS


def test_merge_and_best_rows():
    assert merged({"thrust_scale": {"hip": 1.1}}, {"thrust_scale": {"knee": 1.2}}) == {
        "thrust_scale": {"hip": 1.1, "knee": 1.2}
    }
    rows = [
        {"variations": {"a": 1}, "metrics": {"flight_time_s": 0.5, "jump_height_m": None}},
        {"variations": {"a": 2}, "metrics": {"flight_time_s": 0.7, "jump_height_m": 0.3}},
        {"variations": {"a": 3}, "metrics": {"flight_time_s": 0.7, "jump_height_m": 0.2}},
    ]
    best = best_rows(rows)
    assert best["flight_time_s"] == {  # first of ties; no row warned, none passed over
        "index": 1,
        "value": 0.7,
        "variations": {"a": 2},
        "warnings": [],
        "passed_over": 0,
    }
    assert best["jump_height_m"]["index"] == 1
    assert "revolutions" not in best


def test_arm_stop_time_is_refused_for_the_3d_skater_with_what_to_use_instead():
    """Both checkers of a skater3d request (this package's and the skater's own) refuse
    arm_stop_time_s alike, naming the skater's arm schedule; the 2-D models take it."""
    from sim import skater3d

    with pytest.raises(VariationError, match="open_time_s") as e:
        validate_variations({"arm_stop_time_s": 0.2}, model="skater3d", duration_s=1.0)
    assert e.value.field == "variations.arm_stop_time_s"
    with pytest.raises(ValueError, match="arm_stop_time_s.*not available for skater3d.*open_time_s"):
        skater3d.validate_variations("toe_loop", 2, {"arm_stop_time_s": 0.2})
    # the 3-D skater now takes off on the ice: it varies the take-off leg's thrust (within 0-1.5)
    assert skater3d.validate_variations("toe_loop", 2, {"thrust_scale": {"knee": 1.1}})["thrust_scale"] == {"knee": 1.1}
    with pytest.raises(ValueError, match="thrust_scale.*0 to 1.5"):
        skater3d.validate_variations("toe_loop", 2, {"thrust_scale": {"knee": 2.0}})
    assert check({"arm_stop_time_s": 0.2}, model="segments12") == {"arm_stop_time_s": 0.2}


def test_the_api_schema_has_one_field_per_bound_typed_and_described_from_it():
    """``Variations`` (the request's schema) is made from ``BOUNDS``: every bound a field, keyed ones
    an object of numbers, each described with its range and neutral value; other names refused."""
    from pydantic import ValidationError

    from service.simulations.schemas import Variations

    props = Variations.model_json_schema()["properties"]
    assert list(props) == [*BOUNDS]
    for name, b in BOUNDS.items():
        kinds = [k.get("type") for k in props[name]["anyOf"]]
        assert kinds == (["object", "null"] if b.keyed else ["number", "null"]), name
        high = "the duration" if b.high_is_duration else f"{b.high:g}"
        assert f"; {b.low:g} to {high}" in props[name]["description"], name
        assert props[name]["description"].startswith("skater3d: ") == (b.models == ("skater3d",)), name
    with pytest.raises(ValidationError, match="approach_speed"):
        Variations.model_validate({"approach_speed": 1.1})
    with pytest.raises(ValidationError, match="thrust_scale"):
        Variations.model_validate({"thrust_scale": 1.1})  # keyed: an object {joint: value}


def test_a_new_bound_is_a_new_api_field(monkeypatch):
    """Adding a variation is its ``Bound`` in ``BOUNDS`` (its module in sim/whatif/variations): the schema
    takes it from there, with nothing to add in service/."""
    from sim.whatif.variations import Bound
    from service.simulations import schemas

    new = Bound("hip_height_scale", "Hip height", 0.8, 1.2, 1.0, "×", "hip height at the start", models=("segments12",))
    monkeypatch.setitem(BOUNDS, new.name, new)
    model = schemas._variations_model()
    field = model.model_json_schema()["properties"]["hip_height_scale"]
    assert field["description"] == "hip height at the start; 0.8 to 1.2 ×; neutral 1."
    assert model.model_validate({"hip_height_scale": 1.1}).model_dump(exclude_none=True) == {"hip_height_scale": 1.1}
    assert validate_variations({"hip_height_scale": 1.1}, model="segments12", duration_s=1.0) == {
        "hip_height_scale": 1.1
    }


# ------------------------------------------------------------------------------------------------
# Every variation a model takes acts on its physics: each strategy, and through the service


def test_every_strategy_applies_every_variation_its_models_take():
    """One table, one physics per strategy: the torque-driven athlete (torque_baseline) and a
    reproduced jump (apply) each apply every variation a 2-D model takes, and the 3-D skater's
    strategy (sim.whatif.skater) every variation the table gives it, with a value for each; a 2-D
    strategy handed a name it has no physics for refuses it rather than ignore it."""
    from sim import skater3d
    from sim.body import build_body
    from sim.whatif import apply, skater, torque_baseline
    from sim.whatif.templates import template_baseline
    from sim.whatif.variations import MODELS_2D

    planar = {n for n, b in BOUNDS.items() if set(b.models) & set(MODELS_2D)}
    assert set(torque_baseline.EFFECTS) == planar == set(apply.EFFECTS)
    on_skater = {n for n, b in BOUNDS.items() if "skater3d" in b.models}
    assert set(skater.EFFECTS) == on_skater == set(skater3d.variation_defaults("axel", 1.5)) == set(skater3d.VARIATIONS)
    tb = template_baseline(build_body("segments12", mass_kg=61, height_m=1.72, sex="female"), "long_jump", sex="female")
    with pytest.raises(ValueError, match="no physics for pull_in_tightness"):
        torque_baseline.varied(tb, {"pull_in_tightness": 0.5})


def test_the_skaters_checks_read_the_one_table():
    """The 3-D skater's variations are the table's rows that name it, with its own keys: its
    thrust and timing keys, the entry-edge lean (a row of the table now), the same ranges, and
    neutral values dropped (a neutral angular-momentum scale is no override)."""
    from sim import skater3d

    assert skater3d.VARIATIONS["thrust_scale"].keys == ("hip", "knee", "ankle")
    assert BOUNDS["entry_edge_lean_deg"].models == ("skater3d",)
    with pytest.raises(VariationError, match="entry_edge_lean_deg.*0 to 40 °"):
        skater3d.validate_variations("axel", 1.5, {"entry_edge_lean_deg": 41})
    with pytest.raises(VariationError, match="'shoulder' is not a joint of skater3d; choose from hip, knee, ankle"):
        validate_variations({"thrust_scale": {"shoulder": 1.1}}, model="skater3d", duration_s=1.0)
    with pytest.raises(
        VariationError, match="takeoff_posture_deg: not available for skater3d.*taken by hominoid6, segments12"
    ):
        skater3d.validate_variations("axel", 1.5, {"takeoff_posture_deg": {"knee": 5}})
    # neutral values are the template's own values: the skater's baseline, bit for bit
    neutral = {"approach_speed_scale": 1.0, "thrust_scale": 1.0, "timing_shift_s": {"arms": 0.0}}
    neutral |= {"takeoff_angular_momentum_scale": 1.0, "free_leg_angle_deg": 0.0}
    assert skater3d.validate_variations("axel", 1.5, neutral) == skater3d.validate_variations("axel", 1.5, {})


#: A short, finely sampled what-if of the segments12 long-jump template (the torque-driven
#: athlete, support leg near, free leg far): the take-off lasts about 80 ms.
RUN = {"model": "segments12", "template": "long_jump", "duration_s": 0.5, "output_rate_hz": 500.0, "animation": False}


def _results(client, headers, drain, athlete, requests: dict[str, dict]) -> dict[str, dict]:
    """Each request's finished result, with the simulation's warnings, through the service (posted,
    the queue drained once)."""
    ids = {}
    for name, extra in requests.items():
        r = client.post("/api/v1/simulations", headers=headers, json={**RUN, "athlete_id": athlete["id"], **extra})
        assert r.status_code == 202, r.text
        ids[name] = r.json()["id"]
    drain()
    out = {}
    for name, sim_id in ids.items():
        body = client.get(f"/api/v1/simulations/{sim_id}", headers=headers).json()
        assert body["status"] == "succeeded", body["job"]
        out[name] = {**body["result"], "warnings": body["warnings"]}
    return out


def _phi_deg(result: dict, parent: str, child: str) -> np.ndarray:
    """A joint's angle φ = θ_child − θ_parent (deg) at every sample."""
    s = result["segments"]
    return np.degrees(np.array(s[child]["angle"]) - np.array(s[parent]["angle"]))


def _first_above(t: np.ndarray, x: np.ndarray, level: float) -> float:
    return float(t[np.argmax(x > level)])


@pytest.mark.usefixtures("shared_physics")  # the simulations once, for both databases
def test_each_variation_acts_on_the_torque_driven_athletes_drive_through_the_api(client, club, athlete, drain):
    """Every variation the torque-driven athlete takes moves what its physics says, through the
    service, and the response says what it did; neutral values give the baseline bit for bit.

    * the arms' stop (50 ms): from then on the posture controller brakes the shoulder and the
      free hip (to under half of the 48-64° the baseline swings them through over the next 100 ms;
      they overshoot the held angle, as an 8 Hz controller within the strength envelope does);
    * the free leg 20° forward: the free hip starts 20° more flexed and stays ahead through its drive;
    * the shoulder's programme 50 ms later: its swing passes 30° about 50 ms later (a PD follower
      of a delayed target lags by the delay);
    * the shoulder posture +20°: it starts 20° higher and follows its offset programme;
    * the free hip's strength × 0.3: its moment stays within the smaller envelope;
    * the approach × 1.05 and a push × 0.8: the touch-down speed, and the contact time reached
      against the one asked for, as the response says.
    """
    _, headers = club
    keep = {"keep_timing": True}
    neutral = {
        "approach_speed_scale": 1.0,
        "thrust_scale": {"hip_far": 1.0},
        "takeoff_posture_deg": {"shoulder": 0.0},
        "takeoff_duration_scale": 1.0,
        "timing_shift_s": {"shoulder": 0.0},
        "free_leg_angle_deg": 0.0,
    }
    res = _results(
        client,
        headers,
        drain,
        athlete,
        {
            "base": {},
            "neutral": {"variations": neutral},
            "arms": {"variations": {"arm_stop_time_s": 0.05}},
            "free_leg": {"variations": {"free_leg_angle_deg": 20.0}},
            "shift": {"variations": {"timing_shift_s": {"shoulder": 0.05}}},
            "posture": {"variations": {"takeoff_posture_deg": {"shoulder": 20.0}}},
            "weak_hip": {"variations": {"thrust_scale": {"hip_far": 0.3}}, **keep},
            "faster": {"variations": {"approach_speed_scale": 1.05}, **keep},
            "quicker": {"variations": {"takeoff_duration_scale": 0.8}},
        },
    )
    base = res["base"]
    t = np.array(base["t"])
    # neutral: the baseline bit for bit, nothing applied and nothing said
    assert res["neutral"]["com"] == base["com"] and res["neutral"]["metrics"] == base["metrics"]
    assert res["neutral"]["variations_applied"] == {} and res["neutral"]["variations_effect"] == {}
    for name, v in (("arms", "arm_stop_time_s"), ("free_leg", "free_leg_angle_deg"), ("shift", "timing_shift_s")):
        assert res[name]["variations_effect"][v], name  # the response says what it did
        assert res[name]["com"] != base["com"], name
    shoulder = {k: _phi_deg(r, "trunk", "upper_arm") for k, r in res.items()}
    free_hip = {k: _phi_deg(r, "trunk", "thigh_far") for k, r in res.items()}
    window = (t >= 0.05) & (t <= 0.15)
    i_stop = int(np.searchsorted(t, 0.05))
    for curves in (shoulder, free_hip):  # over the 100 ms after the stop, braked to under half the swing
        swing = np.abs(curves["base"][window] - curves["base"][i_stop]).max()
        braked = np.abs(curves["arms"][window] - curves["arms"][i_stop]).max()
        assert swing > 40.0 and braked < 0.5 * swing
    assert "held relative to the trunk from 50 ms" in res["arms"]["variations_effect"]["arm_stop_time_s"]
    # the free leg: 20° more flexed at touch-down, still ahead at the end of its drive
    assert free_hip["free_leg"][0] - free_hip["base"][0] == pytest.approx(20.0, abs=1e-9)
    drive = t <= 0.12
    assert (free_hip["free_leg"][drive] - free_hip["base"][drive]).min() > 10.0
    # the shoulder's programme later: its swing lags by about the shift
    lag = _first_above(t, shoulder["shift"], 30.0) - _first_above(t, shoulder["base"], 30.0)
    assert 0.035 <= lag <= 0.065
    # the shoulder's posture: 20° higher at the start, about as much through the take-off
    early = t <= 0.15
    assert shoulder["posture"][0] - shoulder["base"][0] == pytest.approx(20.0, abs=1e-9)
    assert np.abs(shoulder["posture"][early] - shoulder["base"][early] - 20.0).max() < 5.0
    # a weaker free hip: its moment within the smaller envelope
    contact = t <= 0.12
    m_base = np.abs(np.array(base["joints"]["hip_far"]["moment"])[contact]).max()
    m_weak = np.abs(np.array(res["weak_hip"]["joints"]["hip_far"]["moment"])[contact]).max()
    assert m_weak < 0.5 * m_base
    assert "hip_far × 0.3" in res["weak_hip"]["variations_effect"]["thrust_scale"]
    # the approach: the touch-down speed × 1.05, as said
    v0 = res["faster"]["com"]["vx"][0]
    assert v0 == pytest.approx(1.05 * base["com"]["vx"][0], rel=1e-9)
    assert f"touch-down speed {v0:.2f} m/s" in res["faster"]["variations_effect"]["approach_speed_scale"]
    # a quicker push: the contact it reached against the one asked for, and a note where not reached
    quick = res["quicker"]
    asked, reached = 0.8 * base["metrics"]["contact_time_s"], quick["metrics"]["contact_time_s"]
    said = quick["variations_effect"]["takeoff_duration_scale"]
    assert f"contact {1000 * reached:.0f} ms for {1000 * asked:.0f} ms asked" in said
    noted = any("asked_contact_time_s" in w["details"] for w in quick["warnings"])
    assert noted == (abs(reached - asked) > 0.01) == ("not reached" in said)


def test_a_variation_a_model_does_not_take_answers_422_naming_the_models_that_do(client, club, athlete):
    _, headers = club
    cases = [
        ({"model": "hominoid6", "template": "long_jump"}, "free_leg_angle_deg", 10.0, "segments12, skater3d"),
        ({"model": "skater3d", "template": "axel"}, "arm_stop_time_s", 0.2, "hominoid6, segments12"),
        ({"model": "skater3d", "template": "axel"}, "takeoff_posture_deg", {"knee": 5.0}, "hominoid6, segments12"),
        ({"model": "segments12", "template": "long_jump"}, "pull_in_tightness", 0.5, "skater3d"),
    ]
    for request, name, value, models in cases:
        r = client.post(
            "/api/v1/simulations",
            headers=headers,
            json={**request, "athlete_id": athlete["id"], "duration_s": 1.0, "variations": {name: value}},
        )
        assert r.status_code == 422, (name, r.text)
        err = r.json()["error"]
        assert err["details"]["field"] == f"variations.{name}"
        assert f"{name} is taken by {models}" in err["message"]
    # what the 3-D skater does take from the same table: its take-off leg's thrust, by its own keys
    ok = client.post(
        "/api/v1/simulations",
        headers=headers,
        json={
            "model": "skater3d",
            "template": "axel",
            "athlete_id": athlete["id"],
            "duration_s": 1.0,
            "variations": {"thrust_scale": {"knee": 1.1}, "entry_edge_lean_deg": 25.0},
        },
    )
    assert ok.status_code == 202, ok.text


def test_the_variations_endpoint_lists_the_one_table(client, club):
    """GET /simulations/variations: every row of the table, the skater's too, with each model's keys."""
    _, headers = club
    listed = {v["name"]: v for v in client.get("/api/v1/simulations/variations", headers=headers).json()["variations"]}
    assert list(listed) == list(BOUNDS)
    assert listed["thrust_scale"]["models"] == ["hominoid6", "segments12", "skater3d"]
    assert listed["thrust_scale"]["keys"]["skater3d"] == ["hip", "knee", "ankle"]
    assert "knee_far" in listed["thrust_scale"]["keys"]["segments12"]
    assert listed["timing_shift_s"]["keys"]["skater3d"] == ["knee", "ankle", "arms", "pick"]
    lean = listed["entry_edge_lean_deg"]
    assert (lean["models"], lean["low"], lean["high"], lean["unit"]) == (["skater3d"], 0.0, 40.0, "°")


@pytest.mark.usefixtures("shared_physics")  # the simulations once, for both databases
def test_a_reproduced_jump_applies_and_words_every_variation(client, club, athlete, drain):
    """The skating template is a reproduced jump (sim.whatif.apply): its variations act on the
    reproduction's drive and the response says what each did; the free leg starts 10° further
    forward, and the arms, held from 100 ms (their moments ended, the stiff tracking holding them),
    move under half as far as the baseline's swing (68°) over the next 150 ms (measured: 1°)."""
    _, headers = club
    skating = {"template": "skating_jump", "duration_s": 0.4}
    v = {"arm_stop_time_s": 0.1, "free_leg_angle_deg": 10.0, "timing_shift_s": {"shoulder": 0.02}}
    res = _results(client, headers, drain, athlete, {"base": skating, "varied": {**skating, "variations": v}})
    base, varied = res["base"], res["varied"]
    assert set(varied["variations_effect"]) == set(v) and all(varied["variations_effect"].values())
    assert varied["baseline"]["driven_by"] == "the source's joint moments and the tracking of its joint angles"
    free_hip = {k: _phi_deg(r, "trunk", "thigh_far") for k, r in res.items()}
    assert free_hip["varied"][0] - free_hip["base"][0] == pytest.approx(10.0, abs=1e-9)
    t = np.array(base["t"])
    shoulder = {k: _phi_deg(r, "trunk", "upper_arm") for k, r in res.items()}
    window, i_stop = (t >= 0.1) & (t <= 0.25), int(np.searchsorted(t, 0.1))
    swing = np.abs(shoulder["base"][window] - shoulder["base"][i_stop]).max()
    braked = np.abs(shoulder["varied"][window] - shoulder["varied"][i_stop]).max()
    assert varied["com"] != base["com"] and braked < 0.5 * swing
