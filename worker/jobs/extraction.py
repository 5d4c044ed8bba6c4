"""extraction: track the markers of a jump's clip, calibrate, store JSON, overlay video and plot.

Payload: ``{"jump_id", "clip_id", "request": <ExtractionRequest as JSON>}`` (read by ``Extraction.from_json``). Progress is frames
done / total while tracking (to 80 %), then while drawing the overlay. The marker_sets row is
written in the job's completion transaction, so markers exist exactly when the job succeeded.
The result and the marker set's parameters record how the clip was decoded (``decoding``: the
reader and its threads, ``vision.decode.YuvReader.decoding``, and the clip's display rotation,
``display_rotation_deg``: the positions are of the upright picture).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

os.environ.setdefault("OPENCV_LOG_LEVEL", "ERROR")
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")

import numpy as np  # noqa: E402

from plots.trajectories import trajectory_plot_png  # noqa: E402
from service.markers.service import record_marker_set  # noqa: E402
from service.models import Clip  # noqa: E402
from service.storage_keys import MARKERS_JSON, TRAJECTORIES_PNG, job_tag, marker_set_prefix  # noqa: E402
from sim.markers.calibration import calibration_for_motion, calibration_from_spec  # noqa: E402
from sim.markers.formats import MarkerData  # noqa: E402
from sim.markers.request import Extraction  # noqa: E402
from sim.markers.samples import apply_calibration, marker_json_bytes  # noqa: E402
from sim.warning import warning  # noqa: E402
from worker.context import JobContext  # noqa: E402
from worker.errors import JobError  # noqa: E402
from vision.capture_rate import capture_rate_warning  # noqa: E402
from vision.detect import HsvRange  # noqa: E402
from vision.errors import ExtractionRequestError, UnreadableClipError  # noqa: E402
from vision.extract import MarkerTracks, extract_markers  # noqa: E402
from vision.overlay import marker_bgr, write_overlay  # noqa: E402
from vision.track import MarkerSpec, TrackingSettings  # noqa: E402

MODEL_MARKERS = {"head", "shoulder", "elbow", "wrist", "hip", "knee", "ankle", "heel", "toe"}
MODEL_MARKERS |= {f"{n}_far" for n in MODEL_MARKERS}  # the names the built-in body models read
PROGRESS_EVERY = 10  # frames between progress reports (each is a cancellation point)
TRACKING_SHARE = 0.8  # of the progress bar, with the overlay after it


def marker_data(tracks: MarkerTracks, calibration) -> MarkerData:
    """The tracks as a marker table, in metres too where there is a calibration."""
    data = MarkerData.empty(tracks.names, tracks.t, tracks.capture_fps)
    data.x_px[:], data.y_px[:] = tracks.xy_px[..., 0], tracks.xy_px[..., 1]
    seen = np.isfinite(tracks.xy_px[..., 0])
    data.quality[:] = np.where(seen, tracks.quality, np.nan)
    data.interpolated[:] = tracks.interpolated & seen
    if calibration is not None:
        apply_calibration(data, calibration)
    return data


def settled_spec(spec: dict, forward: str | None) -> dict:
    """The calibration spec with ``forward`` as the extraction settled it (corrections reuse it)."""
    if forward and ("points_px" in spec or "scale_m_per_px" in spec):
        return {**spec, "forward": forward}
    return spec


def _reporter(ctx: JobContext, start: float, share: float, what: str):
    def report(done: int, total: int) -> None:
        if done % PROGRESS_EVERY == 0 or done == total:
            ctx.progress(start + share * done / max(total, 1), f"{what} frame {done} of {total}")

    return report


def read_request(ctx: JobContext) -> Extraction:
    """The stored extraction request (JobError where it cannot be read)."""
    try:
        return Extraction.from_json(ctx.payload["request"])
    except (KeyError, TypeError, ValueError) as exc:
        raise JobError("invalid_extraction_request", f"the stored request cannot be read: {exc}") from None


def clip_of(ctx: JobContext, jump_id: int, clip_id: int) -> tuple[str, float, int, int]:
    """The jump's clip: storage key, capture rate (frames/s), height and width (px); JobError where
    it was replaced or deleted meanwhile."""
    with ctx.session() as session:
        clip = session.get(Clip, clip_id)
        if clip is None or clip.club_id != ctx.club_id or clip.jump_id != jump_id:
            raise JobError("clip_gone", "The clip was replaced or deleted before the extraction ran: start it again.")
        return clip.storage_key, clip.capture_fps, clip.height, clip.width


def specs_and_scale(request: Extraction, height: int, width: int) -> tuple[list[MarkerSpec], float | None]:
    """The markers to track and the calibration's scale at the image centre (m/px, None without
    one); JobError naming what in the request is wrong. The calibration is only checked here: its
    forward direction ("auto") is settled once the markers are tracked."""
    try:
        if any(m.hsv_low is None for m in request.markers):
            raise ValueError(
                "colour from_seed is resolved by POST .../extractions before the job: send the request there"
            )
        specs = [
            MarkerSpec(m.name, HsvRange.checked(m.hsv_low, m.hsv_high, f"markers.{m.name}")) for m in request.markers
        ]
        m_per_px = None
        if request.calibration:
            scale = calibration_from_spec(request.calibration, height, image_width=width)
            m_per_px = scale.metres_per_pixel((width / 2, height / 2))
    except (ExtractionRequestError, ValueError) as exc:
        raise JobError("invalid_extraction_request", str(exc)) from None
    return specs, m_per_px


def track(
    ctx: JobContext, path: str, request: Extraction, specs: list[MarkerSpec], capture_fps: float, m_per_px
) -> MarkerTracks:
    """The request's markers tracked through the clip at ``path`` (JobError where the seeds or the
    clip fail), progress to ``TRACKING_SHARE`` (to 95 % without an overlay)."""
    try:
        return extract_markers(
            path,
            specs,
            capture_fps=capture_fps,
            seed_frame=request.seed_frame,
            seeds=dict(request.seeds) or None,
            second_seeds=dict(request.second_seeds) or None,
            max_gap=request.max_gap_frames,
            settings=TrackingSettings(**request.tracking),
            m_per_px=m_per_px,
            progress=_reporter(ctx, 0.0, TRACKING_SHARE if request.overlay else 0.95, "tracking"),
        )
    except ExtractionRequestError as exc:
        raise JobError(exc.code, exc.message) from None
    except UnreadableClipError as exc:
        raise JobError("unreadable_clip", str(exc)) from None


def store_overlay(
    ctx: JobContext, path: str, folder: Path, tracks: MarkerTracks, colours: list, prefix: str
) -> tuple[str, dict]:
    """Draw the tracks over the clip and store the video: its storage key and codec description."""
    video = write_overlay(
        path,
        folder / "overlay",
        tracks.names,
        tracks.xy_px,
        tracks.interpolated,
        colours,
        tracks.capture_fps,
        progress=_reporter(ctx, TRACKING_SHARE, 0.95 - TRACKING_SHARE, "drawing overlay"),
    )
    overlay_key = f"{prefix}/overlay{video.codec.suffix}"
    ctx.storage.put_path(overlay_key, video.path)
    codec = {"fourcc": video.codec.fourcc, "mime": video.codec.mime, "browser_playable": video.codec.browser_playable}
    return overlay_key, codec


def unknown_names_warning(names: list[str]) -> dict | None:
    """An ``unknown_marker_names`` warning for the names no built-in body model reads (None: all read)."""
    others = [n for n in names if n not in MODEL_MARKERS]
    if not others:
        return None
    return warning(
        "unknown_marker_names",
        f"the built-in body models do not read the marker "
        f"names {', '.join(others)}: map them with marker_map in the analysis request",
        markers=others,
    )


def run(ctx: JobContext) -> dict:
    jump_id, clip_id = ctx.payload["jump_id"], ctx.payload["clip_id"]
    request = read_request(ctx)
    key, capture_fps, height, width = clip_of(ctx, jump_id, clip_id)
    specs, m_per_px = specs_and_scale(request, height, width)
    prefix = marker_set_prefix(ctx.club_id, jump_id, job_tag(ctx.job_id))
    ctx.progress(0.0, "reading clip")
    overlay_key = codec = None
    with ctx.storage.local_path(key) as path, tempfile.TemporaryDirectory() as tmp:
        tracks = track(ctx, str(path), request, specs, capture_fps, m_per_px)
        calibration = forward = None
        if request.calibration:
            calibration, forward = calibration_for_motion(
                request.calibration, height, width, tracks.xy_px, tracks.names
            )
        data = marker_data(tracks, calibration)
        if calibration is not None and (suspect := capture_rate_warning(tracks.names, tracks.t, data.y_m, capture_fps)):
            tracks.warnings.append(suspect)
        colours = [marker_bgr(m.hsv_low, m.hsv_high) for m in request.markers]
        if request.overlay:
            overlay_key, codec = store_overlay(ctx, str(path), Path(tmp), tracks, colours, prefix)
    ctx.progress(0.96, "writing results")
    metres = calibration is not None
    xy = np.stack([data.x_m, data.y_m], axis=-1) if metres else tracks.xy_px
    plot_key = f"{prefix}/{TRAJECTORIES_PNG}"
    ctx.storage.put_bytes(
        plot_key, trajectory_plot_png(tracks.names, tracks.t, xy, tracks.interpolated, colours, metres)
    )
    data_key = f"{prefix}/{MARKERS_JSON}"
    ctx.storage.put_bytes(data_key, marker_json_bytes(data, tracks.status()))
    found = {n: round(float(np.isfinite(tracks.xy_px[:, k, 0]).mean()), 4) for k, n in enumerate(tracks.names)}
    if (unknown := unknown_names_warning(tracks.names)) is not None:
        tracks.warnings.append(unknown)
    params = {
        "request": ctx.payload["request"],
        "overlay_codec": codec,
        "calibration_spec": settled_spec(request.calibration, forward) if request.calibration else None,
        "decoding": tracks.decoding,
    }

    def save(session) -> None:
        record_marker_set(
            session,
            club_id=ctx.club_id,
            jump_id=jump_id,
            source="extraction",
            data=data,
            data_key=data_key,
            job_id=ctx.job_id,
            overlay_key=overlay_key,
            plot_key=plot_key,
            params=params,
            warnings=tracks.warnings,
        )

    ctx.on_commit(save)
    return {
        "jump_id": jump_id,
        "frames": tracks.frames,
        "markers": tracks.names,
        "found_fraction": found,
        "interpolated_samples": int(tracks.interpolated.sum()),
        "calibrated": metres,
        "forward": forward,
        "overlay_codec": codec,
        "decoding": tracks.decoding,
        "warnings": tracks.warnings,
    }
