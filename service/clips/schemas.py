"""Response bodies of the clips API: a clip's facts, and the answer to an upload."""

from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from service.jobs.schemas import Job
from service.response_schema import ResponseModel
from service.warning_schema import WarningObject


class ClipMetadata(BaseModel):
    """What probing and then decoding every frame found (the decoding's figures once ingest has run)."""

    model_config = ConfigDict(extra="allow")  # a stored record: a later ingest may add facts
    announced_frames: int = Field(description="Frames the container announces.")
    decoded_frames: int = Field(description="Frames that decode.")
    repeated_frames: list[int] | None = Field(
        None, description="Frames that repeat the frame before them (the first few)."
    )
    repeated_frame_count: int | None = None
    variable_frame_rate: bool | None = Field(None, description="The container's frame times are not evenly spaced.")
    slow_motion_capture_fps: float | None = Field(
        None, description="The capture rate a phone wrote into a slow-motion file, where it did."
    )
    display_rotation_deg: int | None = Field(
        None,
        description="The clockwise turn (0, 90, 180 or 270 degrees) by which the container's display "
        "matrix shows the stored frames, as a phone writes a portrait clip (90: the stored frame's left "
        "edge at the top). Frames, width, height and every position are of the turned, upright picture, "
        "as players show it.",
    )
    compression: dict | None = Field(
        None,
        description="The codec and its quantisers over the first 150 frames: codec, quantiser "
        "('H264': QP 0-51 per block, 'HEVC': QP 0-51 per frame from the slice headers, 'MPEG2': "
        "qscale 1-31, null: none known), frames_read, qp_median and qp_p90 of the frames' mean "
        "block quantiser (HEVC: slice QP), pixel_format (e.g. 'yuv420p10le': 10-bit), transfer "
        "('arib-std-b67': HLG, null: unspecified) and bits_per_pixel (the video stream's bits per "
        "pixel per frame). On H.264 and HEVC the extraction flags as uncertain the samples the "
        "encoder may put more than 2 px off.",
    )


class Clip(ResponseModel):
    """The contract's clip fields, plus status, content type, ingest job, metadata and warnings."""

    frames: int
    width: int = Field(description="px")
    height: int = Field(description="px")
    container_fps: float = Field(description="The frame rate the file says (Hz).")
    capture_fps: float = Field(
        description="The rate the camera filmed at (Hz): the upload's capture_fps, else the container's."
    )
    duration_s: float = Field(description="frames / capture_fps (s).")
    sha256: str
    size_bytes: int
    content_type: str = Field(description="The container, e.g. video/x-msvideo, video/mp4.")
    status: Literal["ingesting", "ready", "unreadable"]
    metadata: ClipMetadata
    warnings: list[WarningObject]
    ingest_job_id: int | None
    created_at: datetime


class ClipUploaded(Clip):
    """PUT /jumps/{id}/clip: the clip and its ``clip_ingest`` job."""

    job: Job
