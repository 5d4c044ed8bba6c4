"""What HEVC (H.265) compression does to a moving marker's centre, against the frame's QP and speed.

    .venv/bin/python bench/hevc_lag.py [--seed 11] [--crfs 16,20,24,26,28,30,32,34] [--fps 30,60,120]

The degraded scene (jumplab_testing/degraded.py) rendered losslessly at every capture rate of
``--fps`` with sensor noise of 2 and 8 grey levels, then transcoded by the ``imageio-ffmpeg``
wheel's ffmpeg with libx265 (default preset, ``-tag:v hvc1``, MOV, as iPhones write it) at every
CRF of ``--crfs``, 8-bit (yuv420p) and 10-bit (yuv420p10le, without HLG's colour tags: with them
OpenCV's FFmpeg converts the colours, which the scene's SDR pixels were not encoded for, and a
marker may not be found at its seed), is extracted with the default settings
(``vision.extract.extract_markers``), without the lag correction and its flag
(``compression_lag.uncorrected``). FFmpeg's HEVC decoder exports no block quantisers; each frame's slice QP comes from the stream's headers
(``vision.compression.hevc_frame_quantisers``). For every measured sample of a marker wholly in
view: its frame's QP, the marker's speed along its measured path (px/frame) and its error against
the truth, along the path (negative: behind the marker) and across it.

Printed per clip: its bits per pixel per frame (``vision.compression.stream_bits_per_pixel``),
median QP, median error along the path per speed band (the lag), RMS error across, the 99th
percentile of the error, and the samples more than 2 px off that the uncorrected tracks leave
unflagged. Then per (QP, speed) cell of ``vision.compression`` the lag and the 99th percentile of
the error left once it is taken off: ``HEVC_LAG_TABLE`` is this table for ``--seed 11`` (the
tests use seed 3). Takes about 5 minutes on one core.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.append(str(ROOT / "bench"))  # for compression_lag, after the packages (bench/sim.py is no sim)

NOISE = (2.0, 8.0)


def transcoded(source: Path, crf: int, ten_bit: bool) -> Path:
    """``source`` as an HEVC MOV at ``crf``, 8-bit or 10-bit (untagged: see the module)."""
    import imageio_ffmpeg

    out = source.with_name(f"{source.stem}_crf{crf}_{10 if ten_bit else 8}.mov")
    subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-loglevel", "error", "-i", str(source), "-c:v", "libx265",
         "-crf", str(crf), "-pix_fmt", "yuv420p10le" if ten_bit else "yuv420p", "-tag:v", "hvc1",
         "-x265-params", "log-level=error", str(out)],
        check=True,
    )  # fmt: skip
    return out


def measured_samples(clip, path: Path) -> dict[str, np.ndarray]:
    """Extract ``path`` (``clip``'s scene); per measured sample of a whole marker: speed
    (px/frame), error along and across the path (px), whether the tracks flag it."""
    from compression_lag import uncorrected

    from vision.compression import hevc_frame_quantisers, path_velocity
    from vision.detect import HsvRange
    from vision.extract import extract_markers
    from vision.track import MarkerSpec

    request = clip.request()
    specs = [
        MarkerSpec(m["name"], HsvRange.checked(m["hsv_low"], m["hsv_high"], m["name"])) for m in request["markers"]
    ]
    seeds = {name: (xy[0], xy[1]) for name, xy in request["seed_positions_px"].items()}
    with uncorrected():  # the relation is measured on the centres as the tracker finds them
        tracks = extract_markers(str(path), specs, capture_fps=clip.capture_fps, seeds=seeds)
    measured = np.isfinite(tracks.xy_px[..., 0]) & ~tracks.interpolated
    velocity = path_velocity(np.where(measured[..., None], tracks.xy_px, np.nan))
    speed = np.linalg.norm(velocity, axis=2)
    along = np.nan_to_num(velocity / np.where(speed > 0, speed, np.nan)[..., None])
    error = tracks.xy_px - clip.truth_px
    keep = measured & clip.whole & np.isfinite(speed)
    frame_qp = hevc_frame_quantisers(str(path))
    assert frame_qp is not None and frame_qp.size == clip.frames
    return {
        "qp": np.broadcast_to(frame_qp[:, None], keep.shape)[keep],
        "speed": speed[keep],
        "along": (error * along).sum(axis=2)[keep],
        "across": (error[..., 0] * along[..., 1] - error[..., 1] * along[..., 0])[keep],
        "flagged": (tracks.status() != "measured")[keep],
    }


SPEED_BANDS = (0.0, 1.5, 3.0, 6.0, np.inf)


def describe(part: dict[str, np.ndarray]) -> str:
    """The clip's lag per speed band, its spread across, its p99 error and unflagged > 2 px."""
    err = np.hypot(part["along"], part["across"])
    lags = []
    for lo, hi in zip(SPEED_BANDS[:-1], SPEED_BANDS[1:]):
        cell = (part["speed"] >= lo) & (part["speed"] < hi)
        lags.append(f"{np.median(part['along'][cell]):+.2f}" if cell.sum() >= 10 else "  -  ")
    return (
        f"lag by speed {' '.join(lags)} px, rms across {np.sqrt(np.mean(part['across'] ** 2)):.2f}, "
        f"p99 {np.percentile(err, 99):.2f}, unflagged > 2 px {int((~part['flagged'] & (err > 2)).sum())} of {err.size}"
    )


def held_out(folder: Path, seed: int, crfs: list[int], fps_list: list[int]) -> None:
    """Per clip of the held-out seed (the tests' 3; noise 8): the frames' median QP, the share of
    whole samples flagged and the samples more than 2 px off and unflagged, without the HEVC flag
    (``uncorrected``, as before it) and with it."""
    import contextlib

    from compression_lag import uncorrected

    from jumplab_testing.degraded import render_scene, scores
    from vision.compression import hevc_frame_quantisers
    from vision.detect import HsvRange
    from vision.extract import extract_markers
    from vision.track import MarkerSpec

    for fps in fps_list:
        for crf in crfs:
            for depth in ("8bit", "10bit"):
                clip = render_scene(
                    folder / "held.mov", capture_fps=fps, noise_sigma=8.0, hevc_crf=crf, hevc_depth=depth, seed=seed
                )
                request = clip.request()
                specs = [
                    MarkerSpec(m["name"], HsvRange.checked(m["hsv_low"], m["hsv_high"], m["name"]))
                    for m in request["markers"]
                ]
                seeds = {n: (xy[0], xy[1]) for n, xy in request["seed_positions_px"].items()}
                line = [
                    f"{fps:3d} frames/s CRF {crf} {depth}: QP {np.median(hevc_frame_quantisers(str(clip.path))):.0f}"
                ]
                for label, context in (("before", uncorrected), ("after", contextlib.nullcontext)):
                    with context():
                        tracks = extract_markers(str(clip.path), specs, capture_fps=fps, seeds=seeds)
                    flagged = tracks.status() != "measured"
                    got = scores(clip, tracks.xy_px, flagged)
                    line.append(
                        f"{label}: flagged {flagged[clip.whole].mean():.0%}, unflagged > 2 px "
                        f"{sum(s['off_2px'] for s in got.values())}, coverage {min(s['coverage'] for s in got.values()):.3f}"
                    )
                print(", ".join(line), flush=True)


def main() -> int:
    from compression_lag import print_table

    from jumplab_testing.degraded import render_scene
    from vision.compression import stream_bits_per_pixel

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--crfs", default="16,20,24,26,28,30,32,34")
    parser.add_argument("--fps", default="30,60,120")
    parser.add_argument("--noise", default="2,8")
    parser.add_argument("--out", type=Path, default=None, help="save the samples (npz)")
    parser.add_argument("--held-out", action="store_true", help="only the held-out clips (seed 3), before and after")
    args = parser.parse_args()
    if args.held_out:
        with tempfile.TemporaryDirectory() as tmp:
            held_out(Path(tmp), 3, [int(v) for v in args.crfs.split(",")], [int(v) for v in args.fps.split(",")])
        return 0
    parts = []
    with tempfile.TemporaryDirectory() as tmp:
        for fps in (int(v) for v in args.fps.split(",")):
            for noise in (float(v) for v in args.noise.split(",")):
                source = Path(tmp) / f"s{fps}_{noise:g}.avi"
                clip = render_scene(source, capture_fps=fps, noise_sigma=noise, seed=args.seed)
                for crf in (int(v) for v in args.crfs.split(",")):
                    for ten_bit in (False, True):
                        path = transcoded(source, crf, ten_bit)
                        part = measured_samples(clip, path)
                        bpp = stream_bits_per_pixel(str(path))
                        part["bpp"] = np.full(part["speed"].shape, np.nan if bpp is None else bpp)
                        part["crf"] = np.full(part["speed"].shape, crf)
                        part["bits"] = np.full(part["speed"].shape, 10 if ten_bit else 8)
                        part["fps"] = np.full(part["speed"].shape, fps)
                        part["noise"] = np.full(part["speed"].shape, noise)
                        print(
                            f"{fps:3d} frames/s noise {noise:g} CRF {crf} {10 if ten_bit else 8:2d}-bit: "
                            f"{bpp:.3f} bit/px, median QP {np.median(part['qp']):.0f}, {describe(part)}",
                            flush=True,
                        )
                        parts.append(part)
    print_table("HEVC_LAG_TABLE", parts, args.out)  # the frame's slice QP in QP_EDGES' cells
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
