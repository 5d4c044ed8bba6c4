"""The analysis' pictures: every plot a PNG with something drawn, the ground reaction's peak and source."""
import io

import numpy as np
import pytest
from PIL import Image

from sim.analysis import MarkerSet, analyse_markers
from tests.analysis.test_simulator_round_trip import ATHLETE, Trial
from worker.plots.analysis_plots import PLOT_NAMES, analysis_plots, ground_reaction_source, peak_ground_reaction


@pytest.fixture(scope="module")
def filmed():
    """The simulator's crouch jump, analysed from its noisy markers, and the trial (the truth)."""
    tr = Trial("hominoid6")
    rng = np.random.default_rng(9)
    noisy = {k: v + rng.normal(0.0, 0.0005, v.shape) for k, v in tr.markers.items()}
    return tr, analyse_markers(MarkerSet.from_arrays(tr.t, noisy), ATHLETE, {"model": "hominoid6"}).to_contract()


def test_every_plot_is_a_png_with_a_picture_on_it(filmed):
    _, doc = filmed
    plots = analysis_plots(doc)
    assert set(plots) == set(PLOT_NAMES)
    for name, png in plots.items():
        img = np.asarray(Image.open(io.BytesIO(png)).convert("L"), float)
        assert img.shape[0] >= 300 and img.shape[1] >= 400, name
        assert (img < 128).mean() > 0.005, name            # lines and text, not a blank canvas


def test_the_ground_reaction_peak_is_the_simulated_one_and_says_it_is_estimated(filmed):
    tr, doc = filmed
    t_peak, bw = peak_ground_reaction(doc)
    true = tr.run.ground_reaction[:, 1]
    i = int(np.argmax(true))
    assert bw == pytest.approx(true[i] / tr.body.weight_n, rel=0.05)   # the filter blunts it a little
    assert abs(t_peak - tr.run.t[i]) < 0.01
    assert doc["metrics"]["peak_ground_reaction_bw"] >= bw          # the metric is the resultant's peak
    assert ground_reaction_source(doc) == "estimated from the body's motion"
    assert ground_reaction_source({**doc, "filter": {"method": "given", "cutoff_hz": 6.0}}) == "measured"
