"""clip_ingest: check that every frame of an uploaded clip decodes, and write its poster frame.

Payload: ``{"clip_id", "jump_id"}``. On success the clip becomes ``ready`` with a poster (the
middle frame, PNG); a frame that does not decode fails the job, naming the frame.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENCV_LOG_LEVEL", "ERROR")
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
import cv2  # noqa: E402
from sqlalchemy import update  # noqa: E402

from service.models import Clip  # noqa: E402
from worker.context import JobContext  # noqa: E402
from worker.errors import JobError  # noqa: E402

PROGRESS_EVERY = 25


def poster_key(storage_key: str) -> str:
    """Storage key of the poster frame beside the clip."""
    return storage_key.rsplit(".", 1)[0] + "-poster.png"


def run(ctx: JobContext) -> dict:
    clip_id = ctx.payload["clip_id"]
    with ctx.session() as session:
        clip = session.get(Clip, clip_id)
        if clip is None or clip.club_id != ctx.club_id:
            raise JobError("clip_gone", "The clip was replaced or deleted before it could be checked; nothing to do.")
        key, expected = clip.storage_key, clip.frames
    middle = expected // 2
    poster = None
    decoded = 0
    ctx.progress(0.0, "downloading clip")
    with ctx.storage.local_path(key) as path:
        cap = cv2.VideoCapture(str(path))
        try:
            while decoded < expected:
                ok, image = cap.read()
                if not ok:
                    break
                if decoded == middle:
                    poster = image
                decoded += 1
                if decoded % PROGRESS_EVERY == 0:
                    ctx.progress(decoded / expected, f"decoded frame {decoded} of {expected}")
        finally:
            cap.release()
    if decoded < expected:
        raise JobError(
            "undecodable_frame",
            f"Frame {decoded} of {expected} does not decode: the clip is damaged or truncated. Upload it again.",
        )
    ok, png = cv2.imencode(".png", poster)
    if not ok:
        raise JobError("poster_failed", "The poster frame could not be encoded as PNG.")
    ctx.storage.put_bytes(poster_key(key), png.tobytes())

    def mark_ready(session) -> None:
        session.execute(
            update(Clip).where(Clip.id == clip_id, Clip.storage_key == key).values(status="ready", poster_key=poster_key(key))
        )

    ctx.on_commit(mark_ready)
    return {"clip_id": clip_id, "frames_decoded": decoded, "poster_frame": middle}
