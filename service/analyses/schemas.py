"""Request body of ``POST /api/v1/jumps/{id}/analyses`` (API contract, "Analysis").

The shape is checked here; what depends on the numbers and the markers (a custom chain's links, the
markers a model needs, a cut-off below the Nyquist rate) is checked by :func:`sim.analysis.check_request`
so that the request and the worker word their errors alike.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

MarkerName = Annotated[str, Field(min_length=1, max_length=64)]


class CustomSegment(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=64)
    proximal: str = Field(min_length=1, max_length=64, description="Marker at the proximal end (the joint with the parent).")
    distal: str = Field(min_length=1, max_length=64, description="Marker at the distal end.")
    parent: str | None = Field(None, description="The parent segment; exactly one segment has none (the root).")
    mass_kg: float = Field(description="Segment mass (kg), positive.")
    com_from_proximal: float = Field(description="CoM position, fraction of the length from the proximal end (0-1).")
    inertia_kg_m2: float = Field(description="Moment of inertia about the CoM, sagittal axis (kg m²), positive.")


class CustomModel(BaseModel):
    model_config = ConfigDict(extra="forbid")
    segments: list[CustomSegment] = Field(min_length=1, max_length=32)


class FilterSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")
    cutoff_hz: float | None = Field(None, description="Cut-off (Hz) of the low-pass; absent: residual analysis chooses it.")
    order: int = Field(2, description="Order of one pass (the forward-backward result has twice that). Without "
                                      "cutoff_hz the cut-off comes from residual analysis with the order-2 filter; "
                                      "a higher order sharpens the filter at that cut-off (order 3 lowers the joint "
                                      "moments' error on simulated jumps, see the README).")
    forces: bool = Field(True, description="Filter measured external forces with the same low-pass (van den Bogert & "
                                           "de Koning 1996: keeps impact artefacts out of the joint loads).")


class ExternalForce(BaseModel):
    model_config = ConfigDict(extra="forbid")
    segment: str = Field(description="The segment the load acts on, e.g. foot.")
    t: list[float] = Field(description="Sample times (s, from the first frame of the clip).")
    fx: list[float] = Field(description="Force on the body (N), forward.")
    fy: list[float] = Field(description="Force on the body (N), up.")
    cop_x: list[float] = Field(description="Centre of pressure (m), x.")
    cop_y: list[float] | None = Field(None, description="Centre of pressure (m), y; default 0 (the ground).")


class AnalysisCreate(BaseModel):
    """What to analyse the jump's newest marker set with."""

    model_config = ConfigDict(extra="forbid")
    model: Literal["hominoid6", "segments12"] | CustomModel = "hominoid6"
    marker_map: dict[MarkerName, MarkerName] | None = Field(None, max_length=64, description="Your marker names -> the model's.")
    segment_parameters: Literal["de_leva_1996", "dempster_winter"] | None = None
    filter: FilterSpec | None = None
    external_forces: list[ExternalForce] | None = None
    surface: Literal["track", "ice"] | None = Field(None, description="How contacts are found from the feet: "
                                                    "track (a foot in contact rests) or ice (a blade glides); "
                                                    "default from the jump type.")
    rebuild_hidden_joints: bool = Field(False, description="Rebuild a joint marker (knee, hip, elbow, ...) where the "
                                        "camera lost it from the two segments it joins, instead of leaving a gap "
                                        "(the analysis warns where it did).")
    plot_time_s: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="Instant (s from the first frame) of the stick figure with joint load "
                                                  "arrows, inside the record; default: the peak ground force, else take-off.")
