"""Phone clips filmed upright: frames stored on their side, a display matrix turning them for showing.

Every reader agrees on the turned (upright) picture, as players, Kinovea and Tracker show it: OpenCV
turns the frames as it reads, the fast YUV path (``YuvReader``) turns the planes, the quantisers'
blocks are looked up where the marker lies in the stored frame, and the turn is recorded in the
clip's metadata and in the extraction's decoding record. The clips are the degraded suite's scene
(``jumplab_testing.degraded``, its truth upright) stored turned back and remuxed with ffmpeg's
``-display_rotation`` (counter-clockwise), which players undo.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from jumplab_testing.degraded import HEIGHT, RADIUS_PX, WIDTH, _ffmpeg, render_scene, scores
from tests.vision.test_degraded_footage import GOALS, extract_through_api
from tests.vision.test_degraded_footage import database_url  # noqa: F401  (SQLite only: no database turns frames)
from vision.decode import PLANE_TURNS, FrameReader, YuvReader, probe
from vision.detect import HsvRange
from vision.extract import extract_markers
from vision.track import MarkerSpec
from vision.yuv import stored_xy

# ffmpeg's -display_rotation (counter-clockwise) -> the clockwise turn a player gives the stored frames
CLOCKWISE = {90: 270, 180: 180, 270: 90}


@pytest.mark.parametrize("turn", [90, 180, 270])
def test_stored_xy_finds_each_upright_pixel_in_the_stored_frame(turn):
    stored = np.arange(6 * 10, dtype=np.uint8).reshape(6, 10)  # 10 px wide, 6 high
    upright = cv2.rotate(stored, PLANE_TURNS[turn])
    assert np.array_equal(upright, np.rot90(stored, -turn // 90))  # cv2's turn is clockwise
    rows, cols = np.mgrid[0 : upright.shape[0], 0 : upright.shape[1]]
    xy = stored_xy(np.stack([cols, rows], axis=-1).astype(float), turn, 10, 6)
    assert np.array_equal(stored[xy[..., 1].astype(int), xy[..., 0].astype(int)], upright)
    assert np.array_equal(stored_xy(np.array([[2.25, 3.5]]), 0, 10, 6), [[2.25, 3.5]])


@pytest.mark.parametrize("rotation", [90, 180, 270])
def test_a_turned_clip_decodes_upright_on_the_yuv_path_as_opencv_reads_it(rotation, tmp_path):
    clip = render_scene(
        tmp_path / "turned.mp4", capture_fps=30, duration_s=0.2, h264_crf=26, display_rotation_deg=rotation
    )
    info = probe(str(clip.path))
    assert (info.width, info.height, info.rotation_deg) == (WIDTH, HEIGHT, CLOCKWISE[rotation])
    reader = YuvReader(str(clip.path))
    assert reader.usable and reader.rotation_deg == CLOCKWISE[rotation]
    opencv = list(FrameReader(str(clip.path)))
    yuv = [(index, frame.bgr()) for index, frame in reader]
    assert len(yuv) == len(opencv) == clip.frames
    for (n, ours), (m, theirs) in zip(yuv, opencv):
        assert n == m and ours.shape == (HEIGHT, WIDTH, 3) and np.array_equal(ours, theirs), n


def _stored_copy(clip_path, tmp_path):
    """The same H.264 stream without its display matrix: the frames as the sensor stored them."""
    out = tmp_path / "stored.mp4"
    _ffmpeg("-display_rotation", "0", "-i", str(clip_path), "-c", "copy", str(out))
    return out


@pytest.mark.parametrize("rotation", [90, 270])
def test_a_turned_phone_clip_is_tracked_upright_from_upright_clicks(rotation, tmp_path):
    """The default extraction on a turned 30 frames/s phone clip, seeds clicked on the upright
    picture, meets the degraded suite's goals on the fast path; its tracks are those of the same
    stream read unturned, turned, and each sample's quantiser is the one of the block under the
    marker in the stored frame (the encoder's lag taken off by it), whichever reader reads it."""
    clip = render_scene(tmp_path / "turned.mp4", capture_fps=30, h264_crf=26, display_rotation_deg=rotation)
    request = clip.request()
    specs = [MarkerSpec(m["name"], HsvRange.checked(m["hsv_low"], m["hsv_high"])) for m in request["markers"]]
    tracks = extract_markers(str(clip.path), specs, capture_fps=30, seeds=request["seed_positions_px"])
    assert tracks.decoding["reader"] == "pyav" and tracks.decoding["display_rotation_deg"] == CLOCKWISE[rotation]
    assert (tracks.width, tracks.height) == (WIDTH, HEIGHT)
    for name, score in scores(clip, tracks.xy_px, tracks.status() != "measured").items():
        assert score["whole_frames"] >= 15, (name, score)
        assert all(met(score[goal]) for goal, met in GOALS.items()), (name, score)
    turn = CLOCKWISE[rotation]
    stored_seeds = {
        n: tuple(stored_xy(np.array(xy), turn, HEIGHT, WIDTH)) for n, xy in request["seed_positions_px"].items()
    }
    unturned = extract_markers(str(_stored_copy(clip.path, tmp_path)), specs, capture_fps=30, seeds=stored_seeds)
    assert (unturned.width, unturned.height) == (HEIGHT, WIDTH) and unturned.decoding["display_rotation_deg"] == 0
    assert np.array_equal(np.isfinite(tracks.xy_px), np.isfinite(unturned.xy_px))
    assert np.nanmax(np.abs(stored_xy(tracks.xy_px, turn, HEIGHT, WIDTH) - unturned.xy_px)) < 0.1
    assert tracks.quantisers is not None and unturned.quantisers is not None
    assert np.isfinite(tracks.quantisers.sample_qp).mean() > 0.9
    assert np.array_equal(tracks.quantisers.sample_qp, unturned.quantisers.sample_qp, equal_nan=True)
    # Read through OpenCV (upright), the quantisers are decoded once more by PyAV and looked up
    # where the marker lies in the stored frame too (the seed frame's own row included, which the
    # YUV path leaves to the marker's median).
    opencv = extract_markers(
        str(clip.path), specs, capture_fps=30, seeds=request["seed_positions_px"], decoder="opencv"
    )
    assert opencv.decoding == {"reader": "opencv", "decode_threads": 1, "display_rotation_deg": turn}
    assert opencv.quantisers is not None
    assert np.array_equal(opencv.quantisers.sample_qp[1:], unturned.quantisers.sample_qp[1:], equal_nan=True)


def test_a_turned_clip_is_upright_through_the_api(client, club, drain, tmp_path):
    """Uploaded, a turned clip has the upright size and says its turn; its frame PNG and the colour
    probe are of the upright picture; the default request with seeds clicked on it meets the goals."""
    _, headers = club
    clip = render_scene(tmp_path / "turned.mp4", capture_fps=30, h264_crf=26, display_rotation_deg=90)
    xy, flagged, _ = extract_through_api(client, headers, clip, drain)
    for name, score in scores(clip, xy, flagged).items():
        assert all(met(score[goal]) for goal, met in GOALS.items()), (name, score)
    (jump,) = client.get("/api/v1/jumps", headers=headers).json()["items"]
    facts = client.get(f"/api/v1/jumps/{jump['id']}", headers=headers).json()["clip"]
    assert (facts["width"], facts["height"]) == (WIDTH, HEIGHT) and facts["metadata"]["display_rotation_deg"] == 270
    png = client.get(f"/api/v1/jumps/{jump['id']}/clip/frames/5.png", headers=headers)
    image = cv2.imdecode(np.frombuffer(png.content, np.uint8), cv2.IMREAD_COLOR)
    assert np.array_equal(image, next(iter(FrameReader(str(clip.path), 5, 6)))[1]) and image.shape == (HEIGHT, WIDTH, 3)
    k = clip.names.index("ball")
    x, y = (float(v) for v in clip.truth_px[5, k])
    probed = client.post(f"/api/v1/jumps/{jump['id']}/colour-probe", headers=headers, json={"frame": 5, "x": x, "y": y})
    assert probed.status_code == 200, probed.text
    nearest = probed.json()["blobs"][0]  # the ball, blurred along its path, under the click
    assert np.hypot(nearest["x"] - x, nearest["y"] - y) < RADIUS_PX
    job = next(j for j in client.get("/api/v1/jobs", headers=headers).json()["items"] if j["kind"] == "extraction")
    assert job["result"]["decoding"]["reader"] == "pyav" and job["result"]["decoding"]["display_rotation_deg"] == 270
