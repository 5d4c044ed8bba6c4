"""Request bodies of the markers API (validated before any work: a bad one answers 422)."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from service.markers.calibration import CalibrationError, calibration_from_spec

Hue = Annotated[int, Field(ge=0, le=179)]
Byte = Annotated[int, Field(ge=0, le=255)]
Point = tuple[float, float]


class MarkerColourIn(BaseModel):
    """One marker and its colour as OpenCV counts HSV (H 0-179, S and V 0-255)."""

    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.\-]+$",
                      description="Marker name; the body models read head, shoulder, elbow, wrist, hip, knee, "
                                  "ankle, heel, toe and the same with _far.")
    hsv_low: tuple[Hue, Byte, Byte] = Field(description="[h, s, v]; an H above hsv_high's wraps through 0 (red).")
    hsv_high: tuple[Hue, Byte, Byte]

    @model_validator(mode="after")
    def _saturation_and_value_ordered(self):
        for i, channel in ((1, "S"), (2, "V")):
            if self.hsv_low[i] > self.hsv_high[i]:
                raise ValueError(f"marker {self.name}: hsv_low {channel} = {self.hsv_low[i]} is above hsv_high's "
                                 f"{self.hsv_high[i]} (only H may wrap)")
        return self


class CalibrationIn(BaseModel):
    """One of: points_px + distance_m, scale_m_per_px, plane_points_px + plane_points_m (+ options)."""

    model_config = ConfigDict(extra="forbid")
    points_px: list[Point] | None = Field(None, description="Two pixels of a scale bar (raw image positions).")
    distance_m: float | None = Field(None, description="Their distance (m).")
    scale_m_per_px: float | None = None
    plane_points_px: list[Point] | None = Field(None, description="Four pixels of the plane of motion.")
    plane_points_m: list[Point] | None = Field(None, description="The same four points in metres (x forward, y up).")
    origin_px: Point | None = Field(None, description="Pixel of world (0, 0); default the first scale-bar point, "
                                                      "or the bottom-left corner for a bare scale.")
    horizontal_px: list[Point] | None = Field(None, description="Two pixels on a level line: the world is turned "
                                                                "so that the line is horizontal.")
    forward: Literal["right", "left", "auto"] | None = Field(
        None, description="Which way the jump goes in the image (world x is forward): right (default), left "
                          "(filmed right to left), or auto (the way the hip moves). For points_px and scale_m_per_px.")
    camera_matrix: list[list[float]] | None = Field(None, description="OpenCV 3x3 camera matrix (lens model).")
    dist_coeffs: list[float] | None = Field(None, description="OpenCV distortion coefficients k1, k2, p1, p2[, k3].")

    def spec(self) -> dict:
        return self.model_dump(exclude_none=True)

    @model_validator(mode="after")
    def _usable(self):
        try:
            calibration_from_spec(self.spec(), image_height=1, image_width=1)
        except CalibrationError as exc:
            raise ValueError(f"{exc.field}: {exc.message}") from None
        return self


class ExtractionRequest(BaseModel):
    """POST /jumps/{id}/extractions."""

    model_config = ConfigDict(extra="forbid")
    markers: list[MarkerColourIn] = Field(min_length=1, max_length=64)
    seed_frame: int = Field(0, ge=0, description="Frame where the seeds are placed; tracking runs both ways from it.")
    seed_positions_px: dict[str, Point] | None = Field(
        None, description="Where each marker is in the seed frame; needed for markers that share a colour.")
    calibration: CalibrationIn | None = None
    max_gap_frames: int = Field(10, ge=0, le=100, description="Longest gap filled by cubic spline (flagged interpolated).")
    overlay: bool = Field(True, description="Also render the overlay video (the slow part for long clips).")

    @field_validator("markers")
    @classmethod
    def _unique_names(cls, markers):
        names = [m.name for m in markers]
        doubles = sorted({n for n in names if names.count(n) > 1})
        if doubles:
            raise ValueError(f"marker names must be unique: {', '.join(doubles)} appear twice")
        return markers

    @model_validator(mode="after")
    def _seeds_match_markers(self):
        seeds = self.seed_positions_px or {}
        names = {m.name for m in self.markers}
        unknown = sorted(set(seeds) - names)
        if unknown:
            raise ValueError(f"seed_positions_px names markers that are not in markers: {', '.join(unknown)}")
        colours: dict[tuple, list[str]] = {}
        for m in self.markers:
            colours.setdefault((m.hsv_low, m.hsv_high), []).append(m.name)
        for shared in colours.values():
            missing = [n for n in shared if n not in seeds]
            if len(shared) > 1 and missing:
                raise ValueError(f"markers {', '.join(shared)} share one colour: seed_positions_px must place "
                                 f"{', '.join(missing)} too")
        return self
