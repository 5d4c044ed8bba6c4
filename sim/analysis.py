"""The biomechanical analysis of a filmed jump: markers in, the contract's analysis out.

:func:`analyse_markers` runs, in order:

1. the markers (contract shape, renamed by ``marker_map``) checked and put on one time base;
2. the body model built from the athlete and the measured segment lengths (:mod:`sim.body`);
3. zero-lag Butterworth filtering, the cut-off given or by residual analysis (:mod:`sim.filters`);
4. segment angles, centres of mass and their derivatives (:mod:`sim.kinematics`, eqs 1-3);
5. ground contact and the jump phases (:mod:`sim.phases`);
6. the ground reaction: measured (``external_forces``) or what the whole-body equations leave over
   on the support foot, its moment about the ankles smoothed inside each contact and the segment
   accelerations reconciled with it; then Newton-Euler from the free ends inwards
   (:mod:`sim.inverse`, eq 4);
7. the metrics (:mod:`sim.metrics`).

Bad input raises :class:`AnalysisInputError` with a message that names what is wrong.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

from . import anthropometry as anth
from .body import MODELS, Body, build_body, custom_body
from .filters import DEFAULT_ORDER, finite_runs, lowpass, min_run_samples, residual_cutoff
from .hidden_joints import rebuilt_joint_markers
from .inverse import (ExternalLoad, cross2, ground_reaction_leftover, joint_loads, joint_powers,
                      reconciled_accelerations)
from .kinematics import (Kinematics, chain_lengths, length_warnings, marker_reads, measured_lengths,
                         optional_markers, segment_kinematics)
from .metrics import jump_metrics
from .phases import Phase, contact_from_feet, contact_from_force, ground_level, jump_phases, runs

G = 9.81
SURFACES = ("track", "ice")
#: The fewest frames an analysis accepts.
MIN_FRAMES = max(min_run_samples(DEFAULT_ORDER), 20)
#: A foot point low over the ground touches it only while it rises or sinks slower than this
#: (m/s), besides moving slower than :data:`sim.phases.CONTACT_SPEED_LIMIT_M_S` on a track.  A
#: pushing toe leaves the floor upwards at a few tenths of a metre per second and speeds up by
#: about 0.1 m/s per ms: on speed alone the take-off of simulated jumps was found 7-12 ms late (the
#: CoM then 0.07-0.12 m/s slower), with this 1-3 ms late (tests/analysis/test_simulator_round_trip.py).
#: On ice (a gliding blade) this is the only speed limit.
FOOT_CONTACT_VERTICAL_SPEED_M_S = 0.5
#: The body counts as supported where its CoM's acceleration asks the ground for more than this
#: fraction of body weight upwards, m (a_y + g) (in flight the CoM falls at g; the filtered
#: acceleration's noise in flight is some 0.1-0.25 BW at 500 Hz with 0.5 mm marker noise).
SUPPORT_LOAD_FRACTION_BW = 0.3
#: A supported body stands on its lowest foot, and on any other foot within this height (m) of it,
#: provided that foot is within :data:`SUPPORT_DEPTH_M` of the ground level: a foot on a compliant
#: surface (a soft track, a blade cutting into the ice) sinks and slides while loaded, too fast for
#: the speed limits above, but carries the body all the same.
SUPPORT_FOOT_SPREAD_M = 0.01
SUPPORT_DEPTH_M = 0.10
#: The filtered acceleration is least sure within this many periods of the cut-off frequency of
#: the record's ends: a support seen only there (a run of it that starts or ends the record and is
#: shorter) is not believed.
SUPPORT_EDGE_PERIODS = 0.5
#: Height scale (m) over which a foot's ground load moves from its lowest point to its others.
LOW_POINT_SCALE_M = 0.005
#: Without a force plate the ground's moment about the ankles is smoothed once more inside each
#: contact, at this fraction of the markers' cut-off (:func:`_smoothed_ground_moment`).  It is
#: the whole body's angular momentum rate about the ankle: the markers' noise, differentiated twice
#: and carried by a metre of lever arm from the trunk, while the moment itself (the centre of
#: pressure's lever times the load) changes slowly.  Measured on the simulator round trip
#: (tests/analysis/test_simulator_round_trip.py, 16 noise draws, % of peak in the push), ankle of
#: hominoid6 / segments12: 11.0 / 8.0 without, 4.5 / 4.4 at 0.7, 4.6 / 4.1 at 0.8, 4.9 / 4.2 at
#: 0.9, 5.4 / 4.5 at 1.0 (hip and knee within 0.1 of 4.5-4.9 and 4.1-4.5 throughout).
GROUND_MOMENT_CUTOFF_FRACTION = 0.8


class AnalysisInputError(ValueError):
    """The input cannot be analysed; the message says what is wrong and how to fix it.

    field: where in the request the problem is (e.g. ``"model"``, ``"markers.knee"``).
    """

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.message = message
        self.field = field


@dataclass(frozen=True)
class Athlete:
    """The athlete's body mass (kg), stature (m) and sex ("female" | "male")."""

    mass_kg: float
    height_m: float | None = None
    sex: str | None = None


@dataclass(frozen=True)
class AnalysisOptions:
    """A request's options (API body of ``POST /jumps/{id}/analyses``).

    model: "hominoid6" | "segments12" | {"segments": [...]} (custom chain).
    marker_map: {their name: model name}.
    segment_parameters: "de_leva_1996" | "dempster_winter".
    cutoff_hz: low-pass cut-off (Hz) or ``None`` for residual analysis; order: of one pass.
    filter_forces: also low-pass the measured forces with the same filter (van den Bogert & de
        Koning 1996: kinematics and forces filtered alike keep the joint loads free of impact spikes).
    external_forces: [{"segment", "t", "fx", "fy", "cop_x", "cop_y"?}].
    surface: "track" (a foot in contact is at rest) or "ice" (a blade in contact glides: only its
        vertical speed is small), for finding the contacts from the foot kinematics.
    rebuild_hidden_joints: rebuild a joint marker where it is hidden from the two segments it joins
        (:mod:`sim.hidden_joints`) instead of leaving a gap.
    """

    model: str | Mapping = "hominoid6"
    marker_map: Mapping[str, str] = field(default_factory=dict)
    segment_parameters: str = "de_leva_1996"
    cutoff_hz: float | None = None
    order: int = DEFAULT_ORDER
    filter_forces: bool = True
    external_forces: Sequence[Mapping] = ()
    surface: str = "track"
    rebuild_hidden_joints: bool = False

    @classmethod
    def from_request(cls, body: Mapping | None) -> "AnalysisOptions":
        """Options from the API request body, checked for shape (not against the markers)."""
        body = dict(body or {})
        model = body.get("model", "hominoid6")
        if isinstance(model, str):
            if model not in MODELS:
                raise AnalysisInputError(f"unknown model {model!r}: use one of {', '.join(MODELS)} "
                                         "or a custom chain {\"segments\": [...]}", "model")
        elif isinstance(model, Mapping):
            _check_custom(model)
        else:
            raise AnalysisInputError("model must be a model name or a custom chain {\"segments\": [...]}", "model")
        mm = body.get("marker_map") or {}
        if not isinstance(mm, Mapping) or not all(isinstance(k, str) and isinstance(v, str) for k, v in mm.items()):
            raise AnalysisInputError("marker_map must map your marker names to model marker names", "marker_map")
        if len(set(mm.values())) != len(mm):
            raise AnalysisInputError("marker_map maps two markers onto the same model name", "marker_map")
        table = body.get("segment_parameters") or "de_leva_1996"
        if table not in anth.TABLES:
            raise AnalysisInputError(f"unknown segment_parameters {table!r}: use one of {', '.join(anth.TABLES)}",
                                     "segment_parameters")
        filt = body.get("filter") or {}
        cutoff = filt.get("cutoff_hz")
        order = filt.get("order", DEFAULT_ORDER)
        if cutoff is not None and not (isinstance(cutoff, (int, float)) and cutoff > 0 and math.isfinite(cutoff)):
            raise AnalysisInputError(f"filter.cutoff_hz must be a positive number, got {cutoff!r}", "filter.cutoff_hz")
        if not (isinstance(order, int) and 1 <= order <= 8):
            raise AnalysisInputError(f"filter.order must be an integer from 1 to 8, got {order!r}", "filter.order")
        surface = body.get("surface") or "track"
        if surface not in SURFACES:
            raise AnalysisInputError(f"surface must be one of {', '.join(SURFACES)}, got {surface!r}", "surface")
        ext = body.get("external_forces") or []
        for k, e in enumerate(ext):
            _check_external(e, k)
        rebuild = body.get("rebuild_hidden_joints", False)
        if not isinstance(rebuild, bool):
            raise AnalysisInputError(f"rebuild_hidden_joints must be true or false, got {rebuild!r}",
                                     "rebuild_hidden_joints")
        return cls(model=model, marker_map=dict(mm), segment_parameters=table,
                   cutoff_hz=None if cutoff is None else float(cutoff), order=order,
                   filter_forces=bool(filt.get("forces", True)), external_forces=list(ext),
                   surface=surface, rebuild_hidden_joints=rebuild)

    @property
    def is_custom(self) -> bool:
        return not isinstance(self.model, str)

    def model_name(self) -> str:
        return "custom" if self.is_custom else str(self.model)


def _check_custom(model: Mapping) -> None:
    segs = model.get("segments")
    if not isinstance(segs, list) or not segs:
        raise AnalysisInputError("a custom model needs a non-empty list \"segments\"", "model.segments")
    for d in segs:
        if not isinstance(d, Mapping):
            raise AnalysisInputError("each custom segment must be an object", "model.segments")
        for key in ("mass_kg", "com_from_proximal", "inertia_kg_m2"):
            v = d.get(key)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise AnalysisInputError(f"custom segment {d.get('name', '?')!r}: {key} must be a number",
                                         "model.segments")
        if not 0 <= d["com_from_proximal"] <= 1:
            raise AnalysisInputError(f"custom segment {d.get('name')!r}: com_from_proximal is a fraction "
                                     "of the length from 0 to 1", "model.segments")
    roots = [d for d in segs if d.get("parent") is None]
    if len(roots) != 1:
        raise AnalysisInputError(f"a custom chain needs exactly one segment without a parent, found {len(roots)}",
                                 "model.segments")
    try:
        custom_body(segs, {d.get("name"): 1.0 for d in segs})
    except (ValueError, KeyError, TypeError) as exc:
        raise AnalysisInputError(f"bad custom chain: {exc}", "model.segments") from None


def _check_external(e, k: int) -> None:
    where = f"external_forces[{k}]"
    if not isinstance(e, Mapping):
        raise AnalysisInputError(f"{where} must be an object", where)
    for key in ("segment", "t", "fx", "fy", "cop_x"):
        if key not in e:
            raise AnalysisInputError(f"{where} lacks {key!r}", where)
    n = len(e["t"])
    for key in ("fx", "fy", "cop_x", "cop_y"):
        if key in e and e[key] is not None and len(e[key]) != n:
            raise AnalysisInputError(f"{where}.{key} has {len(e[key])} values but t has {n}", where)
    for key in ("t", "fx", "fy", "cop_x", "cop_y"):
        if key in e and e[key] is not None:
            a = np.asarray(e[key], dtype=float)
            if not np.isfinite(a).all():
                raise AnalysisInputError(f"{where}.{key} holds a missing or non-finite value at sample "
                                         f"{int(np.flatnonzero(~np.isfinite(a))[0])}", where)
    if n < 2 or not (np.diff(np.asarray(e["t"], dtype=float)) > 0).all():
        raise AnalysisInputError(f"{where}.t must hold at least two increasing times", where)


# --------------------------------------------------------------------------------------------
# Markers


@dataclass(frozen=True)
class MarkerSet:
    """Marker trajectories on one uniform time base: t (n,) s, fs Hz, xy name -> (n, 2) m (NaN gaps)."""

    t: np.ndarray
    fs: float
    xy: Mapping[str, np.ndarray]

    @classmethod
    def from_contract(cls, data: Mapping, marker_map: Mapping[str, str] | None = None) -> "MarkerSet":
        """From the contract's markers JSON (``GET /jumps/{id}/markers``), renamed by ``marker_map``."""
        if not isinstance(data, Mapping) or not isinstance(data.get("markers"), Mapping) or not data["markers"]:
            raise AnalysisInputError("the marker set holds no markers", "markers")
        marker_map = dict(marker_map or {})
        xy: dict[str, np.ndarray] = {}
        t_ref = None
        for name, m in data["markers"].items():
            model_name = marker_map.get(name, name)
            if model_name in xy:
                raise AnalysisInputError(f"two markers end up named {model_name!r}; check marker_map", "marker_map")
            try:
                x, y = (np.array([np.nan if v is None else v for v in m[k]], dtype=float) for k in ("x_m", "y_m"))
            except (KeyError, TypeError, ValueError):
                raise AnalysisInputError(f"marker {name!r} has no x_m/y_m coordinates in metres; "
                                         "calibrate the marker set first", f"markers.{name}") from None
            raw = [v for k in ("x_m", "y_m") for v in m[k]]
            if any(isinstance(v, float) and not math.isfinite(v) for v in raw):
                raise AnalysisInputError(f"marker {name!r} holds NaN or infinite coordinates; use null for a "
                                         "frame where the marker was not seen", f"markers.{name}")
            if x.shape != y.shape:
                raise AnalysisInputError(f"marker {name!r}: x_m and y_m differ in length", f"markers.{name}")
            if t_ref is None:
                t_ref = m.get("t")
            xy[model_name] = np.stack([x, y], axis=1)
        if not any(np.isfinite(v).any() for v in xy.values()):
            pixels = any(any(v is not None for v in m.get("x_px") or []) for m in data["markers"].values())
            raise AnalysisInputError("the marker set has no positions in metres" + (
                " (only pixels): give it a calibration" if pixels else ""), "markers")
        n = {v.shape[0] for v in xy.values()}
        if len(n) != 1:
            raise AnalysisInputError("the markers have different numbers of frames", "markers")
        n = n.pop()
        fps = data.get("capture_fps")
        t = None
        if t_ref is not None and len(t_ref) == n and all(v is not None for v in t_ref):
            t = np.asarray(t_ref, dtype=float)
        if fps is None:
            if t is None or n < 2:
                raise AnalysisInputError("the marker set gives neither capture_fps nor times", "capture_fps")
            fps = (n - 1) / (t[-1] - t[0])
        if not (isinstance(fps, (int, float)) and fps > 0 and math.isfinite(fps)):
            raise AnalysisInputError(f"capture_fps must be a positive number, got {fps!r}", "capture_fps")
        t0 = float(t[0]) if t is not None else 0.0
        return cls.from_arrays(t0 + np.arange(n) / float(fps), xy)

    @classmethod
    def from_arrays(cls, t: np.ndarray, xy: Mapping[str, np.ndarray]) -> "MarkerSet":
        """From a uniform time base t (s) and name -> (n, 2) positions (m)."""
        t = np.asarray(t, dtype=float)
        if t.size < 2:
            raise AnalysisInputError(f"too few frames: {t.size}; an analysis needs at least {MIN_FRAMES}", "markers")
        fs = (t.size - 1) / (t[-1] - t[0])
        return cls(t, float(fs), {k: np.asarray(v, dtype=float) for k, v in xy.items()})


# --------------------------------------------------------------------------------------------
# Result


def _list(a: np.ndarray, decimals: int = 6) -> list:
    """JSON list of floats rounded to ``decimals``, ``None`` (null) where not finite."""
    a = np.round(np.asarray(a, dtype=float), decimals)
    out = a.tolist()
    for i in np.flatnonzero(~np.isfinite(a)):
        out[i] = None
    return out


@dataclass
class AnalysisResult:
    """Everything an analysis finds; :meth:`to_contract` gives the GET /analysis JSON.

    joints: contract joint names in output order; joint_force (n, J, 2) N, joint_moment (n, J) N m,
    joint_power (n, J) W — the load of the proximal on the distal segment (for a custom chain the
    last "joint" is the root's proximal end, e.g. the hip of a leg).
    ground_force (n, 2) N and cop_x (n,) m: the total ground reaction on the body and its centre of
    pressure (NaN while unloaded); ground_moment (n,) N m: its moment about the origin.
    residual_force/_moment: what the root of a whole body is left with (zero for perfect data; in
    flight a measure of data quality).
    body_alpha_correction (n,) rad/s²: the whole-body angular acceleration added to the segments'
    for the inverse dynamics where the ground reaction is the smoothed leftover
    (:func:`sim.inverse.reconciled_accelerations`); zero elsewhere.  ``kinematics`` is as filtered.
    """

    model: str
    body: Body
    t: np.ndarray
    markers: dict[str, np.ndarray]
    kinematics: Kinematics
    joints: list[str]
    joint_force: np.ndarray
    joint_moment: np.ndarray
    joint_power: np.ndarray
    ground_force: np.ndarray
    ground_moment: np.ndarray
    cop_x: np.ndarray
    ground_y: float
    contact: np.ndarray
    phases: list[Phase]
    metrics: dict
    filter: dict
    segment_lengths: dict
    residual_force: np.ndarray | None
    residual_moment: np.ndarray | None
    warnings: list[str]
    body_weight_n: float = 0.0
    body_alpha_correction: np.ndarray | None = None

    def joint(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(force (n, 2), moment (n,)) at the joint ``name``."""
        k = self.joints.index(name)
        return self.joint_force[:, k], self.joint_moment[:, k]

    def to_contract(self) -> dict:
        k = self.kinematics
        out = {
            "model": self.model,
            "t": _list(self.t),
            "com": {"x": _list(k.body_com[:, 0]), "y": _list(k.body_com[:, 1]),
                    "vx": _list(k.body_com_vel[:, 0]), "vy": _list(k.body_com_vel[:, 1]),
                    "ax": _list(k.body_com_acc[:, 0]), "ay": _list(k.body_com_acc[:, 1])},
            "segments": {s.name: {"tail": s.tail, "tip": s.tip,
                                  "angle": _list(k.angle[:, i]), "omega": _list(k.omega[:, i]),
                                  "alpha": _list(k.alpha[:, i]), "com_x": _list(k.com[:, i, 0]),
                                  "com_y": _list(k.com[:, i, 1]), "mass_kg": s.mass_kg,
                                  "inertia_kg_m2": s.inertia_kg_m2, "length_m": s.length_m}
                         for i, s in enumerate(self.body.segments)},
            "joints": {j: {"fx": _list(self.joint_force[:, i, 0]), "fy": _list(self.joint_force[:, i, 1]),
                           "moment": _list(self.joint_moment[:, i]), "power": _list(self.joint_power[:, i])}
                       for i, j in enumerate(self.joints)},
            "ground_reaction": {"fx": _list(self.ground_force[:, 0]), "fy": _list(self.ground_force[:, 1]),
                                "cop_x": _list(self.cop_x), "ground_y": self.ground_y,
                                "body_alpha_correction": _list(self.body_alpha_correction
                                                               if self.body_alpha_correction is not None
                                                               else np.zeros(self.t.size))},
            "points": {p: {"x": _list(v[:, 0]), "y": _list(v[:, 1])} for p, v in k.points.items()},
            "body_weight_n": self.body_weight_n,
            "contact": [bool(c) for c in self.contact],
            "phases": [p.to_contract() for p in self.phases],
            "metrics": self.metrics,
            "filter": self.filter,
            "segment_lengths": self.segment_lengths,
            "warnings": list(self.warnings),
        }
        if self.residual_force is not None:
            out["residual"] = {"fx": _list(self.residual_force[:, 0]), "fy": _list(self.residual_force[:, 1]),
                               "moment": _list(self.residual_moment)}
        return out


# --------------------------------------------------------------------------------------------
# The analysis


def _body_for(options: AnalysisOptions, athlete: Athlete | None, lengths: Mapping[str, float] | None) -> Body:
    if options.is_custom:
        segs = options.model["segments"]
        return custom_body(segs, lengths or {d["name"]: 1.0 for d in segs})
    if athlete is None:
        raise AnalysisInputError("the built-in models need the athlete's mass, height and sex", "athlete")
    if not (athlete.mass_kg is not None and athlete.mass_kg > 0 and math.isfinite(athlete.mass_kg)):
        raise AnalysisInputError(f"the athlete's mass must be positive, got {athlete.mass_kg!r} kg; "
                                 "correct the athlete's mass_kg", "athlete.mass_kg")
    if athlete.height_m is None or not 0.5 < athlete.height_m < 2.6:
        raise AnalysisInputError(f"the athlete's height must be between 0.5 and 2.6 m, got {athlete.height_m!r}",
                                 "athlete.height_m")
    if athlete.sex not in anth.SEXES:
        raise AnalysisInputError(f"the athlete's sex must be one of {anth.SEXES}, got {athlete.sex!r}", "athlete.sex")
    return build_body(str(options.model), mass_kg=athlete.mass_kg, height_m=athlete.height_m, sex=athlete.sex,
                      table=options.segment_parameters, lengths_m=lengths)


def check_athlete(options: AnalysisOptions | Mapping, athlete: Athlete | None) -> None:
    """Raise :class:`AnalysisInputError` where the athlete cannot carry the model (mass, height, sex)."""
    if not isinstance(options, AnalysisOptions):
        options = AnalysisOptions.from_request(options)
    _body_for(options, athlete, None)


def _probe_body(options: AnalysisOptions) -> Body:
    """The options' body with placeholder athlete figures: for its names, not its inertias."""
    if options.is_custom:
        segs = options.model["segments"]
        return custom_body(segs, {d["name"]: 1.0 for d in segs})
    return build_body(str(options.model), mass_kg=70.0, height_m=1.75, sex="male", table=options.segment_parameters)


def required_markers(options: AnalysisOptions | Mapping) -> list[str]:
    """The model marker names an analysis with these options reads."""
    if not isinstance(options, AnalysisOptions):
        options = AnalysisOptions.from_request(options)
    if options.is_custom:
        names: list[str] = []
        for d in options.model["segments"]:
            names += [m for m in (d["proximal"], d["distal"]) if m not in names]
        return names
    return marker_reads(_probe_body(options))


def check_request(options: AnalysisOptions | Mapping, marker_names: Iterable[str] | None = None,
                  fs_hz: float | None = None) -> AnalysisOptions:
    """Options checked, and where the marker names and frame rate are known, checked against them.

    Raises :class:`AnalysisInputError` naming what is missing (e.g. the far-side markers of
    ``segments12``) or out of range (a cut-off above half the frame rate), before any work is queued.
    """
    if not isinstance(options, AnalysisOptions):
        options = AnalysisOptions.from_request(options)
    if fs_hz and options.cutoff_hz is not None and options.cutoff_hz >= fs_hz / 2:
        raise AnalysisInputError(f"filter.cutoff_hz {options.cutoff_hz:g} must be below half the frame rate "
                                 f"({fs_hz / 2:g} Hz)", "filter.cutoff_hz")
    if options.external_forces:
        segments = _probe_body(options).segment_names
        for k, e in enumerate(options.external_forces):
            if e["segment"] not in segments:
                raise AnalysisInputError(f"external_forces[{k}].segment {e['segment']!r} is not a segment of the "
                                         f"model; segments: {', '.join(segments)}", f"external_forces[{k}]")
    if marker_names is not None:
        have = {options.marker_map.get(n, n) for n in marker_names}
        missing = [m for m in required_markers(options) if m not in have]
        if missing:
            hint = (" (segments12 needs both sides: the far-side markers end in _far; use hominoid6 for "
                    "camera-side markers only)" if any(m.endswith("_far") for m in missing) else "")
            raise AnalysisInputError(f"model {options.model_name()} needs markers that the marker set lacks: "
                                     f"{', '.join(missing)}{hint}; add them or rename yours with marker_map",
                                     "markers")
    return options


def _external_loads(options: AnalysisOptions, body: Body, t: np.ndarray, fs: float, cutoff: float) -> list[ExternalLoad]:
    """Measured loads resampled to the marker times (zero outside their record), optionally filtered."""
    out = []
    for k, e in enumerate(options.external_forces):
        te = np.asarray(e["t"], dtype=float)

        def at(key, default=0.0):
            v = e.get(key)
            if v is None:
                return np.full_like(t, default)
            return np.interp(t, te, np.asarray(v, dtype=float), left=0.0, right=0.0)

        fx, fy = at("fx"), at("fy")
        cx = at("cop_x")
        cy = at("cop_y") if e.get("cop_y") is not None else np.zeros_like(t)
        moment = cx * fy - cy * fx  # about the origin: filtered like the forces, then split again
        if options.filter_forces:
            fx, fy, moment = (lowpass(v, fs, cutoff, options.order) for v in (fx, fy, moment))
        out.append(ExternalLoad(e["segment"], np.stack([fx, fy], 1), np.zeros((t.size, 2)), moment))
    return out


def _feet(body: Body) -> dict[str, list[str]]:
    """Foot segment -> its points that touch the ground (built-in: heel/toe; custom: leaf segments)."""
    if body.model == "custom":
        parents = {s.parent for s in body.segments}
        return {s.name: [s.tail, s.tip] for s in body.segments if s.name not in parents}
    return {s.name: [p for p in s.points if p.startswith(("heel", "toe"))]
            for s in body.segments if s.name.startswith("foot")}


def analyse_markers(markers: Mapping | MarkerSet, athlete: Athlete | None, options: Mapping | AnalysisOptions,
                    progress: Callable[[float, str], None] | None = None) -> AnalysisResult:
    """The whole analysis (module docstring) of one marker set.

    markers: the contract's markers JSON or a :class:`MarkerSet`.
    athlete: mass (kg), height (m) and sex; for a custom chain the mass alone (body weight for the
        metrics) or ``None`` (then the chain's mass).
    options: the API request body or :class:`AnalysisOptions`.
    progress: optional callback (fraction 0-1, stage name).
    """
    report = progress or (lambda f, s: None)
    opts = options if isinstance(options, AnalysisOptions) else AnalysisOptions.from_request(options)
    ms = markers if isinstance(markers, MarkerSet) else MarkerSet.from_contract(markers, opts.marker_map)
    if isinstance(markers, MarkerSet) and opts.marker_map:
        ms = MarkerSet(ms.t, ms.fs, {opts.marker_map.get(k, k): v for k, v in ms.xy.items()})
    n = ms.t.size
    if n < MIN_FRAMES:
        raise AnalysisInputError(f"too few frames: {n}; an analysis needs at least {MIN_FRAMES}", "markers")
    check_request(opts, ms.xy.keys())
    warnings: list[str] = []
    report(0.05, "filtering")

    probe = _body_for(opts, athlete, None)
    used = [m for m in marker_reads(probe) + optional_markers(probe) if m in ms.xy]
    for m in used:
        if not np.isfinite(ms.xy[m]).all(axis=1).any():
            raise AnalysisInputError(f"marker {m!r} has no position in any frame; track it or leave it out "
                                     "of the model", f"markers.{m}")
    if opts.rebuild_hidden_joints:
        xy, rebuilt = rebuilt_joint_markers(probe, ms.xy)
        ms = MarkerSet(ms.t, ms.fs, xy)
        warnings += [f"marker {m!r} was hidden in {k} frames and rebuilt there from the two segments it "
                     "joins (their lengths where all three are seen)" for m, k in rebuilt.items()]
    raw = np.concatenate([ms.xy[m] for m in used], axis=1)
    gaps = int((~np.isfinite(raw)).any(axis=1).sum())
    if gaps:
        warnings.append(f"{gaps} frames have a marker missing: no filtering across a gap, and no "
                        "derivatives next to one")
    if opts.cutoff_hz is None:
        # Winter's residual analysis judges the cut-off for his filter (2nd order, both ways); a
        # sharper filter asked for is run at that cut-off (judged with its own response, the
        # residual meets the noise lower down: 16-17 Hz instead of 18.7 at order 3-4 on the
        # simulator round trip, and the joint moments miss by more; at the reference's cut-off they
        # miss by less, tests/analysis/test_simulator_round_trip.py)
        ra = residual_cutoff(raw, ms.fs, DEFAULT_ORDER)
        cutoff = ra.cutoff_hz
        filt = {"method": "residual_analysis", "cutoff_hz": cutoff, "order": opts.order,
                "noise_rms_m": float(np.median(ra.noise_rms))}
    else:
        cutoff = opts.cutoff_hz
        if cutoff >= ms.fs / 2:
            raise AnalysisInputError(f"filter.cutoff_hz {cutoff} must be below half the frame rate "
                                     f"({ms.fs / 2:g} Hz)", "filter.cutoff_hz")
        filt = {"method": "given", "cutoff_hz": cutoff, "order": opts.order}
    filt["forces_filtered"] = bool(opts.external_forces) and opts.filter_forces
    smooth = lowpass(raw, ms.fs, cutoff, opts.order)
    fm = {m: smooth[:, 2 * i:2 * i + 2] for i, m in enumerate(used)}
    report(0.35, "kinematics")

    if opts.is_custom:
        lengths = chain_lengths(opts.model["segments"], fm)
        body = _body_for(opts, athlete, lengths)
    else:
        lengths = measured_lengths(fm)
        warnings += length_warnings(lengths, athlete.sex, athlete.height_m)
        body = _body_for(opts, athlete, lengths)
    dt = 1.0 / ms.fs
    kin = segment_kinematics(body, fm, dt)
    mass = athlete.mass_kg if athlete is not None and athlete.mass_kg else body.mass_kg
    if not mass > 0:
        raise AnalysisInputError(f"the athlete's mass must be positive, got {mass!r} kg", "athlete.mass_kg")
    weight = mass * G
    report(0.55, "phases")

    feet = _feet(body)
    foot_pts = {f: {p: kin.points[p] for p in pts} for f, pts in feet.items()}
    measured = _external_loads(opts, body, ms.t, ms.fs, cutoff)
    if opts.external_forces:  # the force plate's surface, where its centre of pressure lies
        ground_y = float(np.mean([np.mean(e.get("cop_y") or [0.0]) for e in opts.external_forces]))
    else:
        ground_y = ground_level({f"{f}.{p}": v for f, d in foot_pts.items() for p, v in d.items()})
    measured_segments = {e.segment for e in measured}
    foot_contact = {}
    supported = None
    if not opts.is_custom and not measured:
        supported = _supported(mass * (kin.body_com_acc[:, 1] + G) / weight, SUPPORT_EDGE_PERIODS * ms.fs / cutoff)
    lowest = {f: np.min([p[:, 1] for p in pts.values()], axis=0) for f, pts in foot_pts.items()}
    lowest_all = np.min(list(lowest.values()), axis=0)
    for f, pts in foot_pts.items():
        if f in measured_segments:
            fy = sum(e.force[:, 1] for e in measured if e.segment == f)
            foot_contact[f] = contact_from_force(fy, weight)
        else:
            foot_contact[f] = _foot_contact(pts, kin.point_vel, ground_y, glide=opts.surface == "ice")
            if supported is not None:
                foot_contact[f] |= supported & _foot_supports(lowest[f], lowest_all, ground_y)
    contact = np.zeros(n, bool)
    for c in foot_contact.values():
        contact |= c
    if supported is not None:   # a body held up by some other part of it near the ground (a hand, a knee)
        body_low = np.nanmin(np.stack([p[:, 1] for p in kin.points.values()], 1), axis=1)
        contact |= supported & np.nan_to_num(body_low - ground_y < SUPPORT_DEPTH_M, nan=0.0).astype(bool)
    for e in measured:
        if e.segment not in feet:
            contact |= contact_from_force(e.force[:, 1], weight)
    phases = jump_phases(ms.t, contact)
    report(0.7, "inverse dynamics")

    loads = list(measured)
    com_acc, alpha, body_alpha = kin.com_acc, kin.alpha, np.zeros(n)
    unknown_ground = {}   # support foot -> frames in contact where the leftover is unknown (a gap)
    if not opts.is_custom:
        support = [f for f in feet if f not in measured_segments]
        if support:
            support_contact = {f: foot_contact[f] for f in support}
            leftover = _leftover_on_feet(body, kin, measured, support_contact, {f: foot_pts[f] for f in support})
            ground_cutoff = GROUND_MOMENT_CUTOFF_FRACTION * cutoff
            leftover, moment_change = _smoothed_ground_moment(body, kin, leftover, support_contact, ms.fs,
                                                              ground_cutoff, opts.order)
            com_acc, alpha, body_alpha = reconciled_accelerations(body, kin.com, kin.com_acc, kin.alpha,
                                                                  kin.body_com, moment_change)
            filt["ground_moment_cutoff_hz"] = ground_cutoff
            loads += leftover
            known = np.isfinite(kin.com_acc).all(axis=(1, 2)) & np.isfinite(kin.alpha).all(axis=1)
            unknown_ground = {f: c & ~known for f, c in support_contact.items() if (c & ~known).any()}
            both = np.sum([foot_contact[f] for f in support], axis=0) > 1
            if both.any():
                warnings.append(f"both feet touch the ground in {int(both.sum())} frames without force data: "
                                "the ground reaction is split equally between them")
    elif not measured and any(c.any() for c in foot_contact.values()):
        warnings.append("the chain seems to touch the ground but no external_forces were given: its loads "
                        "are computed as if it were free")
    joint_pts = np.stack([kin.points[j.name] for j in body.joints], axis=1) if body.joints else np.zeros((n, 0, 2))
    root = body.segments[0]
    root_pt = kin.points[root.tip] if opts.is_custom else kin.com[:, 0]
    jl = joint_loads(body, kin.com, com_acc, alpha, joint_pts, root_pt, loads)
    powers = joint_powers(body, jl.moment, kin.omega)
    names = body.joint_names
    force, moment, power = jl.force, jl.moment, powers
    gf = sum((e.force for e in loads), np.zeros((n, 2)))
    gm = sum((cross2(e.point, e.force) + e.moment for e in loads), np.zeros(n))
    for foot, frames in unknown_ground.items():  # no ground load known: nor the loads it reaches
        for k in _joints_to_root(body, foot):
            force[frames, k], moment[frames, k], power[frames, k] = np.nan, np.nan, np.nan
        jl.root_force[frames], jl.root_moment[frames] = np.nan, np.nan
        gf[frames], gm[frames] = np.nan, np.nan
    residual_f = residual_m = None
    if opts.is_custom:  # the root's proximal end is a joint of the athlete (e.g. the hip)
        names = names + [root.tip]
        force = np.concatenate([force, jl.root_force[:, None]], axis=1)
        moment = np.concatenate([moment, jl.root_moment[:, None]], axis=1)
        power = np.concatenate([power, np.full((n, 1), np.nan)], axis=1)
    else:
        residual_f, residual_m = jl.root_force, jl.root_moment
        in_air = ~contact
        if in_air.sum() > 10:
            rms = float(np.sqrt(np.nanmean(np.sum(residual_f[in_air] ** 2, axis=1)))) / weight
            if rms > 0.1:
                warnings.append(f"in flight the body's equations of motion leave {rms:.2f} body weights "
                                "unexplained: check the calibration, the frame rate and the marker tracks")
    with np.errstate(invalid="ignore", divide="ignore"):
        cop = np.where(gf[:, 1] > 0.02 * weight, (gm + ground_y * gf[:, 0]) / gf[:, 1], np.nan)
    report(0.9, "metrics")

    metrics = jump_metrics(ms.t, kin.body_com, kin.body_com_vel, contact,
                           {j: force[:, i] for i, j in enumerate(names)}, weight, ground_y=ground_y,
                           joint_moments={j: moment[:, i] for i, j in enumerate(names)},
                           ground_reaction=gf, phases=phases)
    seg_lengths = {"measured_m": lengths}
    if not opts.is_custom:
        seg_lengths["estimate_m"] = {k: anth.de_leva_length_m(athlete.sex, k, athlete.height_m) for k in lengths}
    report(1.0, "done")
    return AnalysisResult(model=opts.model_name(), body=body, t=ms.t, markers=fm, kinematics=kin, joints=names,
                          joint_force=force, joint_moment=moment, joint_power=power, ground_force=gf, ground_moment=gm, cop_x=cop,
                          ground_y=ground_y, contact=contact, phases=phases, metrics=metrics, filter=filt,
                          segment_lengths=seg_lengths, residual_force=residual_f, residual_moment=residual_m,
                          warnings=warnings, body_weight_n=weight, body_alpha_correction=body_alpha)


def _joints_to_root(body: Body, segment: str) -> list[int]:
    """Indices (``body.joints`` order) of the joints from ``segment`` up to the root segment."""
    parent_joint = {j.child: k for k, j in enumerate(body.joints)}
    out = []
    while segment in parent_joint:
        k = parent_joint[segment]
        out.append(k)
        segment = body.joints[k].parent
    return out


def _foot_contact(points: Mapping[str, np.ndarray], velocities: Mapping[str, np.ndarray], ground_y: float,
                  glide: bool) -> np.ndarray:
    """Per-frame contact of one foot: some point of it low, slow (unless gliding on ice) and
    moving up or down slower than :data:`FOOT_CONTACT_VERTICAL_SPEED_M_S`."""
    out = np.zeros(next(iter(points.values())).shape[0], bool)
    for p, xy in points.items():
        one, v = {p: xy}, {p: velocities[p]}
        vertical = contact_from_feet(one, v, ground_y, speed_limit_m_s=FOOT_CONTACT_VERTICAL_SPEED_M_S, glide=True)
        out |= vertical if glide else vertical & contact_from_feet(one, v, ground_y)
    return out


def _supported(load_bw: np.ndarray, edge_frames: float) -> np.ndarray:
    """Per frame, whether the body stands on something: the ground load its CoM's acceleration asks
    for (``load_bw``, body weights) above :data:`SUPPORT_LOAD_FRACTION_BW`, except in runs that
    start or end the record and are shorter than ``edge_frames`` (:data:`SUPPORT_EDGE_PERIODS`)."""
    out = np.nan_to_num(load_bw, nan=0.0) > SUPPORT_LOAD_FRACTION_BW
    for value, i0, i1 in runs(out):
        if value and (i0 == 0 or i1 == out.size) and i1 - i0 < edge_frames:
            out[i0:i1] = False
    return out


def _foot_supports(foot_low: np.ndarray, body_low: np.ndarray, ground_y: float) -> np.ndarray:
    """Per frame, whether a foot whose lowest point is at ``foot_low`` (m) would carry a supported
    body whose lowest foot point is at ``body_low``: it is (nearly) the lowest foot and near the
    ground level (:data:`SUPPORT_FOOT_SPREAD_M`, :data:`SUPPORT_DEPTH_M`)."""
    with np.errstate(invalid="ignore"):
        out = (foot_low - body_low <= SUPPORT_FOOT_SPREAD_M) & (foot_low - ground_y < SUPPORT_DEPTH_M)
    return np.nan_to_num(out, nan=0.0).astype(bool)


def _smoothed_ground_moment(body: Body, kin: Kinematics, loads: list[ExternalLoad],
                            contact: Mapping[str, np.ndarray], fs: float, cutoff_hz: float,
                            order: int) -> tuple[list[ExternalLoad], np.ndarray]:
    """The leftover loads with their moment about the ankles low-passed inside each contact, and
    the change of moment (n,) N m.

    The reference point is the mean ankle of the feet in contact; the moment of all the feet's
    loads about it is filtered (:func:`sim.filters.lowpass` at ``cutoff_hz``) over each stretch
    with the same feet down (:data:`GROUND_MOMENT_CUTOFF_FRACTION`), the forces as they are.  The
    change is shared by the feet in contact as the leftover is; the segment accelerations are then
    reconciled with it (:func:`sim.inverse.reconciled_accelerations`).
    """
    ankle = {j.child: kin.points[j.name] for j in body.joints}
    down = {e.segment: contact[e.segment].astype(float) for e in loads}
    k = sum(down.values())
    share = np.where(k > 0, 1.0 / np.maximum(k, 1.0), 0.0)
    ref = sum(ankle[f] * (share * c)[:, None] for f, c in down.items())
    about_ref = sum(cross2(e.point - ref, e.force) + e.moment for e in loads)
    key = sum((2 ** i) * c.astype(int) for i, c in enumerate(down.values()))
    smooth = np.array(about_ref, dtype=float)
    for value in np.unique(key[key > 0]):
        for a, b in finite_runs((key == value) & np.isfinite(about_ref)):
            if b - a >= min_run_samples(order):
                smooth[a:b] = lowpass(about_ref[a:b], fs, cutoff_hz, order)
    change = np.nan_to_num(smooth - about_ref)
    return [ExternalLoad(e.segment, e.force, e.point, e.moment + change * share * down[e.segment])
            for e in loads], change


def _leftover_on_feet(body: Body, kin: Kinematics, measured: list[ExternalLoad],
                      contact: Mapping[str, np.ndarray], points: Mapping[str, Mapping[str, np.ndarray]]) -> list[ExternalLoad]:
    """The whole-body leftover load, shared equally by the feet in contact, near each foot's lowest point.

    Each foot's share acts at the mean of its points weighted by ``exp(-(y - y_lowest) / s)``,
    ``s`` = :data:`LOW_POINT_SCALE_M`: the lowest point, or between heel and toe while both are
    down.  With one foot down the point does not matter (the free moment makes up for it); with
    two it sets how the moment is shared, and a point that jumps from toe to heel as their
    heights cross (in the noise, at heel-off) would throw a frame's moment from one leg to the other.
    """
    n = kin.angle.shape[0]
    F, H = ground_reaction_leftover(body, kin.com, kin.com_acc, kin.alpha, np.zeros((n, 2)), measured)
    k = sum(c.astype(float) for c in contact.values())
    share = np.where(k > 0, 1.0 / np.maximum(k, 1), 0.0)
    out = []
    lows = {}
    for f, pts in points.items():
        stack = np.stack(list(pts.values()), axis=1)  # (n, P, 2)
        y = np.where(np.isfinite(stack).all(axis=-1), stack[..., 1], np.inf)
        with np.errstate(invalid="ignore"):
            weight = np.exp(-(y - y.min(axis=1, keepdims=True)) / LOW_POINT_SCALE_M)  # NaN: no point seen
        weight = np.nan_to_num(weight)
        total = weight.sum(axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            lows[f] = np.einsum("np,npk->nk", weight, np.nan_to_num(stack)) / total
    moment_total = H - sum(cross2(lows[f], F * (share * contact[f])[:, None]) for f in contact)
    for f in contact:
        w = share * contact[f]
        out.append(ExternalLoad(f, np.nan_to_num(F * w[:, None]), lows[f],
                                np.nan_to_num(moment_total * w)))
    return out
