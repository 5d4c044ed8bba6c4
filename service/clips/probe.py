"""Is a file a decodable video? Frames, size and container frame rate, by OpenCV.

A phone's portrait clip stores its frames on their side with a display matrix that turns them for
showing: OpenCV turns them as it reads (``CAP_PROP_ORIENTATION_AUTO``, on by default), so the size
is the upright picture's, as every frame, position and picture of the API is; the turn is in the
clip's metadata (``display_rotation_deg``).

Phones write containers that announce a few frames more than they hold (an MP4 announcing 154
frames decodes 150): the clip counts the frames that decode, and says so in a warning. Only a
file whose first frame does not decode is refused.
"""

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
    frames: int  # frames that decode
    width: int
    height: int
    container_fps: float
    fourcc: str
    announced_frames: int = 0  # what the container says (0: the same as frames)
    rotation_deg: int = 0  # the display matrix's clockwise turn of the stored frames (0, 90, 180, 270)

    @property
    def meta(self) -> dict:
        """The clip's ``meta`` as probing finds it (clip_ingest adds what decoding every frame finds)."""
        out: dict = {
            "announced_frames": self.announced_frames or self.frames,
            "decoded_frames": self.frames,
            "display_rotation_deg": self.rotation_deg,
        }
        if self.announced_frames > self.frames:
            from sim.warning import frames_missing_warning

            out["warnings"] = [frames_missing_warning(self.announced_frames, self.frames)]
        return out


def _decodes(cap: cv2.VideoCapture, n: int) -> bool:
    cap.set(cv2.CAP_PROP_POS_FRAMES, n)
    ok, _ = cap.read()
    return bool(ok)


def last_decodable_frame(cap: cv2.VideoCapture, frames: int) -> int:
    """The last frame index below ``frames`` that decodes, by bisection (frame 0 decodes)."""
    lo, hi = 0, frames - 1  # lo decodes, hi does not
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _decodes(cap, mid):
            lo = mid
        else:
            hi = mid
    return lo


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
    """Frames that decode, size, fourcc and container rate of the video at ``path``; NotAVideo
    where it is none (nothing decodes). A container announcing more frames than decode is counted
    by what decodes (the last decodable frame, found by bisection)."""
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
        rotation = max(int(cap.get(cv2.CAP_PROP_ORIENTATION_META)), 0) % 360
        if not math.isfinite(frames) or frames < 1 or frames > MAX_FRAMES:
            raise NotAVideo("The video holds no frames; check that the recording was saved completely.")
        frames = int(frames)
        if width < 1 or height < 1:
            raise NotAVideo(
                "The video has no picture size; it may be damaged. Export it again from the camera software."
            )
        ok, _ = cap.read()
        if not ok:
            raise NotAVideo(
                "The first frame of the video does not decode; the file is damaged or its codec is not supported."
            )
        decoded = frames if _decodes(cap, frames - 1) else last_decodable_frame(cap, frames) + 1
        if not math.isfinite(fps) or fps <= 0:
            fps = 0.0
        return VideoInfo(decoded, width, height, float(fps), fourcc, announced_frames=frames, rotation_deg=rotation)
    finally:
        cap.release()
