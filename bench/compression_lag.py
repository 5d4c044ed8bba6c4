"""How far H.264 compression puts a moving marker behind its truth, against the quantiser and speed.

    .venv/bin/python bench/compression_lag.py [--seed 11] [--out rows.npz]

The degraded scene (jumplab_testing/degraded.py: a ball in free flight, two markers crossing at
5.2 m/s, one on a circle at 2.5 m/s) rendered at every capture rate of ``FPS`` and every libx264
CRF of ``CRFS`` (veryfast, yuv420p, as phones write it), with sensor noise of 2 and 8 grey levels,
is extracted with the default settings (``vision.extract.extract_markers``). For every measured
sample of a marker wholly in view the script takes: the QP of the macroblock under the measured
centre (``vision.compression.QuantiserRecord``, from FFmpeg's exported ``venc_params``), the
marker's speed along its measured path (``vision.compression.path_velocity``, px/frame) and the
error against the truth, split along the path (negative: behind the marker) and across it.

Printed: per (QP, speed) cell of ``vision.compression`` the samples, the median error along the
path (the lag) and the 99th percentile of the error left once that lag is taken off; ``LAG_TABLE``
in ``vision/compression.py`` is this table for ``--seed 11`` (the noise and so the encoder's
choices differ from the tests' seed 3, which holds the cases out). Then, per clip, the share of
samples the compression flag marks and the samples more than 2 px off, unflagged, before and after
the lag is taken off. Takes about 4 minutes on one core.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CRFS = (23, 26, 29, 32, 35)
FPS = (30, 60, 120, 240, 500)
MIN_CELL_SAMPLES = 20
NOISE = (2.0, 8.0)


@contextlib.contextmanager
def uncorrected() -> Iterator[None]:
    """The extraction without the lag correction and its flag (``compression_corrected`` left out):
    the relation is measured on the centres as the tracker finds them."""
    import vision.extract

    kept = vision.extract.compression_corrected
    vision.extract.compression_corrected = lambda xy, record: (xy, np.zeros(xy.shape[:2], bool))
    try:
        yield
    finally:
        vision.extract.compression_corrected = kept


def measured_samples(folder: Path, crf: int, fps: int, noise: float, seed: int) -> dict[str, np.ndarray]:
    """Render and extract one clip; per measured sample of a whole marker: qp, speed (px/frame),
    the error along and across the measured path (px), and whether the tracks flag it."""
    from jumplab_testing.degraded import render_scene
    from vision.compression import path_velocity
    from vision.detect import HsvRange
    from vision.extract import extract_markers
    from vision.track import MarkerSpec

    clip = render_scene(
        folder / f"c{crf}_{fps}_{noise:g}.mp4", capture_fps=fps, noise_sigma=noise, h264_crf=crf, seed=seed
    )
    request = clip.request()
    specs = [
        MarkerSpec(m["name"], HsvRange.checked(m["hsv_low"], m["hsv_high"], m["name"])) for m in request["markers"]
    ]
    seeds = {name: (xy[0], xy[1]) for name, xy in request["seed_positions_px"].items()}
    with uncorrected():
        tracks = extract_markers(str(clip.path), specs, capture_fps=fps, seeds=seeds)
    measured = np.isfinite(tracks.xy_px[..., 0]) & ~tracks.interpolated
    velocity = path_velocity(np.where(measured[..., None], tracks.xy_px, np.nan))
    speed = np.linalg.norm(velocity, axis=2)
    along = np.nan_to_num(velocity / np.where(speed > 0, speed, np.nan)[..., None])  # (0, 0) where still
    error = tracks.xy_px - clip.truth_px
    still = speed == 0  # the centre did not move over 4 frames: no path, all of the error across it
    keep = measured & clip.whole & np.isfinite(speed)
    assert tracks.quantisers is not None
    return {
        "crf": np.full(keep.sum(), crf),
        "fps": np.full(keep.sum(), fps),
        "noise": np.full(keep.sum(), noise),
        "qp": tracks.quantisers.sample_qp[keep],
        "speed": speed[keep],
        "along": (error * along).sum(axis=2)[keep],
        "across": np.where(
            still, np.linalg.norm(error, axis=2), error[..., 0] * along[..., 1] - error[..., 1] * along[..., 0]
        )[keep],
        "flagged": (tracks.status() != "measured")[keep],
    }


def lag_table(rows: dict[str, np.ndarray]) -> list[list[tuple[float, float] | None]]:
    """Per cell of ``vision.compression.QP_EDGES`` x ``SPEED_EDGES``: (median error along the
    path px, 99th percentile of the error less that lag px), None where it holds under
    ``MIN_CELL_SAMPLES`` samples. Printed with each cell's samples."""
    from vision.compression import QP_EDGES, SPEED_EDGES, cell_of

    qp, speed = cell_of(QP_EDGES, rows["qp"]), cell_of(SPEED_EDGES, rows["speed"])
    table: list[list[tuple[float, float] | None]] = []
    for q in range(len(QP_EDGES) - 1):
        table.append([])
        for s in range(len(SPEED_EDGES) - 1):
            cell = (qp == q) & (speed == s)
            lag = float(np.median(rows["along"][cell])) if cell.sum() >= MIN_CELL_SAMPLES else np.nan
            left = np.hypot(rows["along"][cell] - lag, rows["across"][cell])
            spread = float(np.percentile(left, 99)) if cell.sum() >= MIN_CELL_SAMPLES else np.nan
            print(
                f"QP {QP_EDGES[q]}-{QP_EDGES[q + 1]}, {SPEED_EDGES[s]}-{SPEED_EDGES[s + 1]} px/frame: "
                f"{int(cell.sum())} samples, lag {lag:+.2f} px, spread (p99) {spread:.2f} px"
            )
            table[-1].append(None if np.isnan(lag) else (round(lag, 2), round(spread, 2)))
    return table


#: Held out: cases of tests/vision/test_degraded_footage.py (their seed, 3), clean and heavily compressed.
HELD_OUT = {
    "motion_blur (lossless FFV1)": dict(capture_fps=60, exposure_frames=1.0, sub_exposures=11),
    "phone_30fps (CRF 26)": dict(capture_fps=30, h264_crf=26),
    "phone_60fps (CRF 26)": dict(capture_fps=60, h264_crf=26),
    "slow_motion_120fps (CRF 26)": dict(capture_fps=120, h264_crf=26),
    "noisy_crossing_30fps (CRF 35)": dict(capture_fps=30, noise_sigma=8.0, h264_crf=35),
    "noisy_crossing_60fps (CRF 35)": dict(capture_fps=60, noise_sigma=8.0, h264_crf=35),
    "noisy_crossing_120fps (CRF 35)": dict(capture_fps=120, noise_sigma=8.0, h264_crf=35),
}


def held_out(folder: Path) -> None:
    """Per held-out case: the share of measured samples flagged, with the lag correction and its
    flag and without them (``uncorrected``), the share flagged for compression, the samples more
    than 2 px off and unflagged, and the coverage of whole frames."""
    from jumplab_testing.degraded import render_scene, scores
    from vision.compression import compression_corrected
    from vision.detect import HsvRange
    from vision.extract import extract_markers
    from vision.track import MarkerSpec

    for name, options in HELD_OUT.items():
        clip = render_scene(folder / ("held" + (".mp4" if options.get("h264_crf") else ".avi")), **options)
        request = clip.request()
        specs = [
            MarkerSpec(m["name"], HsvRange.checked(m["hsv_low"], m["hsv_high"], m["name"])) for m in request["markers"]
        ]
        seeds = {n: (xy[0], xy[1]) for n, xy in request["seed_positions_px"].items()}
        line = [name + ":"]
        for label, context in (("corrected", contextlib.nullcontext), ("uncorrected", uncorrected)):
            with context():
                tracks = extract_markers(str(clip.path), specs, capture_fps=clip.capture_fps, seeds=seeds)
            status = tracks.status()
            measured = (status == "measured") | (status == "uncertain")
            got = scores(clip, tracks.xy_px, status != "measured")
            _, compressed = compression_corrected(
                np.where(measured[..., None], tracks.xy_px, np.nan), tracks.quantisers
            )
            flagged_for = f" (compression {compressed[measured].mean():.1%})" if label == "corrected" else ""
            line.append(
                f"{label}: flagged {(status == 'uncertain')[measured].mean():.1%}{flagged_for}, "
                f"unflagged > 2 px {sum(s['off_2px'] for s in got.values())}, "
                f"coverage {min(s['coverage'] for s in got.values()):.3f}"
            )
        print(*line, flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--out", type=Path, default=None, help="save the samples (npz)")
    parser.add_argument("--held-out-only", action="store_true", help="only the held-out cases")
    args = parser.parse_args()
    parts = []
    with tempfile.TemporaryDirectory() as tmp:
        held_out(Path(tmp))
        if args.held_out_only:
            return 0
        for crf in CRFS:
            for fps in FPS:
                for noise in NOISE:
                    part = measured_samples(Path(tmp), crf, fps, noise, args.seed)
                    err = np.hypot(part["along"], part["across"])
                    print(
                        f"CRF {crf} {fps:3d} frames/s noise {noise:g}: median QP {np.median(part['qp']):.0f}, "
                        f"median lag {np.median(part['along']):+.2f} px, max error {err.max():.2f} px, "
                        f"unflagged > 2 px {int((~part['flagged'] & (err > 2)).sum())} of {err.size}",
                        flush=True,
                    )
                    parts.append(part)
    print_table("LAG_TABLE", parts, args.out)
    return 0


def print_table(name: str, parts: list[dict[str, np.ndarray]], out: Path | None) -> None:
    """The samples of ``parts`` joined (saved to ``out``, npz, where given) and their
    :func:`lag_table`, printed as the Python of ``vision.compression``'s table ``name``."""
    rows = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    if out:
        np.savez(out, **rows)
    print(f"{name} = (")
    for row in lag_table(rows):
        print(f"    {tuple(row)},")
    print(")")


if __name__ == "__main__":
    raise SystemExit(main())
