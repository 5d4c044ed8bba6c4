"""Is a file a decodable video? Frames, size and container frame rate, by OpenCV."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENCV_LOG_LEVEL", "ERROR")
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
import cv2  # noqa: E402

MAX_FRAMES = 10_000_000


class NotAVideo(Exception):
    """The file is not a video OpenCV can decode; the message says why, for a coach."""


@dataclass(frozen=True)
class VideoInfo:
    frames: int
    width: int
    height: int
    container_fps: float
    fourcc: str


def container_type(head: bytes) -> str:
    """MIME type from the file's first bytes (AVI, MP4/MOV, Matroska/WebM), else octet-stream."""
    if head[:4] == b"RIFF" and head[8:12] == b"AVI ":
        return "video/x-msvideo"
    if head[4:8] == b"ftyp":
        return "video/quicktime" if head[8:10] == b"qt" else "video/mp4"
    if head[:4] == b"\x1a\x45\xdf\xa3":
        return "video/x-matroska"
    return "application/octet-stream"


def _looks_like_image(head: bytes) -> str | None:
    if head.startswith(b"\x89PNG"):
        return "a PNG image"
    if head.startswith(b"\xff\xd8\xff"):
        return "a JPEG image"
    if head[:4] in (b"II*\x00", b"MM\x00*"):
        return "a TIFF image"
    return None


def probe_video(path: Path) -> VideoInfo:
    """Frames, size, fourcc and container rate of the video at ``path``; NotAVideo where it is none.

    Checks that the first and the last frame decode, which catches truncated files.
    """
    with open(path, "rb") as f:
        head = f.read(16)
    image = _looks_like_image(head)
    if image:
        raise NotAVideo(f"The file is {image}, not a video; upload the clip itself (AVI, MP4, MOV or MKV).")
    cap = cv2.VideoCapture(str(path))
    try:
        if not cap.isOpened():
            raise NotAVideo("The file is not a video OpenCV can read; upload an AVI, MP4, MOV or MKV clip.")
        frames = cap.get(cv2.CAP_PROP_FRAME_COUNT)
        width = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH))
        height = int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
        fps = cap.get(cv2.CAP_PROP_FPS)
        fourcc = int(cap.get(cv2.CAP_PROP_FOURCC)).to_bytes(4, "little", signed=False).decode("latin-1").strip("\x00")
        if not math.isfinite(frames) or frames < 1 or frames > MAX_FRAMES:
            raise NotAVideo("The video holds no frames; check that the recording was saved completely.")
        frames = int(frames)
        if width < 1 or height < 1:
            raise NotAVideo("The video has no picture size; it may be damaged. Export it again from the camera software.")
        ok, _ = cap.read()
        if not ok:
            raise NotAVideo("The first frame of the video does not decode; the file is damaged or its codec is not supported.")
        cap.set(cv2.CAP_PROP_POS_FRAMES, frames - 1)
        ok, _ = cap.read()
        if not ok:
            raise NotAVideo(
                f"The video says it has {frames} frames but the last one does not decode: the file looks truncated. "
                "Upload it again, or export it again from the camera software."
            )
        if not math.isfinite(fps) or fps <= 0:
            fps = 0.0
        return VideoInfo(frames, width, height, float(fps), fourcc)
    finally:
        cap.release()
