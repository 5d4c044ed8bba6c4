"""Sweeps equal single simulations row by row; the optimiser beats the baseline within its load limit."""

import pytest

from sim.body import build_body
from sim.whatif.apply import varied_setup
from sim.whatif.baseline import from_template
from sim.whatif.compare import joint_load_peaks, max_load_ratio
from sim.whatif.engine import simulate
from sim.whatif.human_range import landing_warnings
from sim.whatif.optimise import optimise
from sim.whatif.strategy import TorqueStrategy
from sim.whatif.templates import template_baseline
from sim.whatif.torque_baseline import DURATION_S
from sim.whatif.sweep import best_rows, expand_sweep, row_metrics, variant_metrics

DURATION, RATE = 1.0, 200.0


@pytest.fixture(scope="module")
def long_jump():
    body = build_body("hominoid6", mass_kg=62.0, height_m=1.70, sex="female")
    baseline, _ = from_template(body, "long_jump", duration_s=DURATION)
    return body, baseline


def test_sweep_rows_equal_single_simulations(long_jump):
    body, baseline = long_jump
    pairs = expand_sweep(
        {"grid": {"thrust_scale.ankle": [0.9, 1.0, 1.1], "approach_speed_scale": [0.95, 1.05]}},
        model="hominoid6",
        duration_s=DURATION,
        joints=body.joint_names,
        segments=body.segment_names,
    )
    rows = variant_metrics(baseline, [v for _, v in pairs], duration_s=DURATION, output_hz=RATE, workers=2)
    for (requested, valid), metrics in zip(pairs, rows):
        alone = row_metrics(simulate(varied_setup(baseline, valid), duration_s=DURATION, output_hz=RATE))
        assert metrics == alone, requested
    table = [{"variations": r, "metrics": m} for (r, _), m in zip(pairs, rows)]
    best = best_rows(table)
    assert table[best["jump_height_m"]["index"]]["variations"]["thrust_scale"]["ankle"] == 1.1


def test_optimiser_beats_the_baseline_and_keeps_the_load_limit(long_jump):
    _, baseline = long_jump
    out = optimise(
        baseline,
        objective="jump_height_m",
        parameters={"thrust_scale.ankle": (0.8, 1.4), "thrust_scale.knee": (0.8, 1.4)},
        max_joint_load_increase=0.2,
        max_evaluations=30,
        duration_s=DURATION,
        output_hz=RATE,
    )
    best = out["optimum"]
    assert best["value"] > out["baseline_value"] + 0.01
    assert best["max_load_ratio"] <= 1.2
    assert 0 < out["evaluations"] <= 31 and len(out["path"]) == out["evaluations"]
    # the reported optimum is what a single simulation of it gives
    run = simulate(baseline.setup, duration_s=DURATION, output_hz=RATE)
    base = run.metrics
    assert max_load_ratio(best["metrics"], base) == pytest.approx(best["max_load_ratio"])
    assert out["feet_first_required"] == (base.get("official_distance_m") is not None and not landing_warnings(run))
    loads = joint_load_peaks(best["metrics"], base)
    assert loads["flagged"] == [] and set(loads["ratio"]) == set(base["peak_joint_force_bw"])


def test_a_variant_that_cannot_start_is_a_row_with_its_reason(long_jump):
    body, baseline = long_jump
    pairs = expand_sweep(
        {"list": [{"takeoff_posture_deg": {"knee": 20.0}}, {}]},
        model="hominoid6",
        duration_s=DURATION,
        joints=body.joint_names,
        segments=body.segment_names,
    )
    rows = variant_metrics(baseline, [v for _, v in pairs], duration_s=DURATION, output_hz=RATE)
    assert "cannot start" in rows[0]["error"] and "'knee'" in rows[0]["error"] and "anatomical" in rows[0]["error"]
    assert rows[1] == row_metrics(simulate(baseline.setup, duration_s=DURATION, output_hz=RATE))


def test_where_the_baseline_lands_feet_first_no_optimum_lands_otherwise(monkeypatch):
    """A variant that does not land feet first is infeasible where the baseline's long jump lands
    feet first in the sand, however fast it leaves: here every variant that beats the baseline is
    read as landing head first, so the optimum is the baseline itself, and the path says why each
    was refused (the torque-driven template, on its own programme: a stronger leg leaves faster)."""
    import sim.whatif.optimise as optimise_module

    body = build_body("hominoid6", mass_kg=70.0, height_m=1.75, sex="male")
    strategy = TorqueStrategy(template_baseline(body, "long_jump", sex="male"))
    objective, values = "takeoff_velocity_y_m_s", []

    def read_as_head_first_when_better(result):
        values.append(result.metrics[objective])
        return [{"code": "landing_not_feet_first"}] if len(values) > 1 and values[-1] > values[0] else []

    monkeypatch.setattr(optimise_module, "landing_warnings", read_as_head_first_when_better)
    out = optimise(
        strategy,
        objective=objective,
        parameters={"thrust_scale.knee": (0.8, 1.4), "thrust_scale.hip": (0.8, 1.4)},
        max_evaluations=12,
        duration_s=DURATION_S["long_jump"],
        output_hz=RATE,
    )
    assert out["feet_first_required"] is True
    refused = [e for e in out["path"] if e["landing_not_feet_first"]]
    assert refused and not any(e["feasible"] for e in refused)
    assert max(e["value"] for e in refused) > out["baseline_value"] + 0.01  # they did leave faster
    best = out["optimum"]
    assert best["variations"] == {} and best["value"] == out["baseline_value"] and not best["landing_not_feet_first"]
