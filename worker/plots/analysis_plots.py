"""Pictures of an analysis (PNG bytes): the CoM path with its phases, joint angles, joint moments and
forces over time, the ground reaction in body weights, and the stick figure with its joint load
arrows at one instant.

Every function takes the analysis JSON in the contract's shape (``GET /jumps/{id}/analysis``), so
that a stored analysis can be drawn again without recomputing it.
"""
from __future__ import annotations

import io
from typing import Any, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PHASE_COLOURS = {"approach": "#9ecae1", "takeoff": "#fdae6b", "flight": "#c7e9c0", "landing": "#d9d9d9"}
#: Plot names, as stored and served (``.../analysis/plots/<name>.png``).
PLOT_NAMES = ("com_path", "joint_angles", "joint_moments", "joint_forces", "ground_reaction", "stick_figure")


def _a(values) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def _shade_phases(ax, analysis: Mapping[str, Any]) -> None:
    for p in analysis.get("phases", []):
        ax.axvspan(p["t_start"], p["t_end"], color=PHASE_COLOURS.get(p["name"], "#eeeeee"), alpha=0.5, lw=0)


def com_path_png(analysis: Mapping[str, Any]) -> bytes:
    """The CoM path (y against x), coloured by phase, with take-off marked."""
    t = _a(analysis["t"])
    x, y = _a(analysis["com"]["x"]), _a(analysis["com"]["y"])
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(x, y, color="#444444", lw=1, label="centre of mass")
    for p in analysis.get("phases", []):
        sel = (t >= p["t_start"]) & (t <= p["t_end"])
        ax.plot(x[sel], y[sel], lw=3, color=PHASE_COLOURS.get(p["name"]), label=p["name"])
    m = analysis.get("metrics", {})
    if m.get("takeoff_time_s") is not None:
        i = int(np.argmin(np.abs(t - m["takeoff_time_s"])))
        ax.plot(x[i], y[i], "ko")
        ax.annotate(f"take-off {m['takeoff_angle_deg']:.0f}°, {m['takeoff_speed_m_s']:.2f} m/s",
                    (x[i], y[i]), textcoords="offset points", xytext=(5, -15))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Centre of mass")
    fig.tight_layout()
    return _png(fig)


def joint_angles_png(analysis: Mapping[str, Any]) -> bytes:
    """Segment angles (deg) over time, phases shaded."""
    t = _a(analysis["t"])
    fig, ax = plt.subplots(figsize=(8, 4))
    _shade_phases(ax, analysis)
    for name, s in analysis["segments"].items():
        ax.plot(t, np.degrees(_a(s["angle"])), lw=1, label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("segment angle (deg, from +x)")
    ax.legend(loc="best", fontsize=7, ncol=3)
    ax.set_title("Segment angles")
    fig.tight_layout()
    return _png(fig)


def _joint_curves_png(analysis, key: str, ylabel: str, title: str) -> bytes:
    t = _a(analysis["t"])
    fig, ax = plt.subplots(figsize=(8, 4))
    _shade_phases(ax, analysis)
    for name, j in analysis["joints"].items():
        if key == "force":
            v = np.hypot(_a(j["fx"]), _a(j["fy"]))
        else:
            v = _a(j[key])
        ax.plot(t, v, lw=1, label=name)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.legend(loc="best", fontsize=7, ncol=3)
    ax.set_title(title)
    fig.tight_layout()
    return _png(fig)


def joint_moments_png(analysis: Mapping[str, Any]) -> bytes:
    """Net joint moments (N m, on the distal segment, counter-clockwise positive)."""
    return _joint_curves_png(analysis, "moment", "moment (N m, CCW +)", "Net joint moments")


def joint_forces_png(analysis: Mapping[str, Any]) -> bytes:
    """Magnitudes of the joint reaction forces (N)."""
    return _joint_curves_png(analysis, "force", "|force| (N)", "Joint reaction forces")


def ground_reaction_source(analysis: Mapping[str, Any]) -> str:
    """"estimated from the body's motion" (no force plate: the whole-body leftover) or "measured"."""
    return "estimated from the body's motion" if "ground_moment_cutoff_hz" in analysis.get("filter", {}) else "measured"


def peak_ground_reaction(analysis: Mapping[str, Any]) -> tuple[float, float] | None:
    """(t s, body weights) of the largest vertical ground reaction, or None where there is none."""
    fy = _a(analysis["ground_reaction"]["fy"])
    if not np.isfinite(fy).any() or np.nanmax(fy) <= 0:
        return None
    i = int(np.nanargmax(fy))
    return float(analysis["t"][i]), float(fy[i] / analysis["body_weight_n"])


def ground_reaction_png(analysis: Mapping[str, Any]) -> bytes:
    """The ground reaction on the body (body weights: vertical, horizontal) over time, phases shaded,
    its vertical peak marked; titled with where it comes from (measured, or estimated)."""
    t = _a(analysis["t"])
    g, bw = analysis["ground_reaction"], analysis["body_weight_n"]
    fig, ax = plt.subplots(figsize=(8, 4))
    _shade_phases(ax, analysis)
    ax.plot(t, _a(g["fy"]) / bw, color="#08519c", lw=1.5, label="vertical")
    ax.plot(t, _a(g["fx"]) / bw, color="#a63603", lw=1.5, label="horizontal (forward +)")
    peak = peak_ground_reaction(analysis)
    if peak is not None:
        ax.plot(*peak, "ko")
        ax.annotate(f"peak vertical {peak[1]:.1f} BW at {peak[0]:.3f} s", peak, textcoords="offset points",
                    xytext=(6, -4))
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("ground reaction (body weights)")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"Ground reaction, {ground_reaction_source(analysis)}")
    fig.tight_layout()
    return _png(fig)


def stick_figure_png(analysis: Mapping[str, Any], t_s: float | None = None) -> bytes:
    """The body at ``t_s`` (default: take-off, else the peak ground force) with joint load arrows.

    Each joint's arrow is the force of the proximal on the distal segment, scaled so that one body
    weight is 0.3 m; the moment is written beside it.
    """
    t = _a(analysis["t"])
    m = analysis.get("metrics", {})
    if t_s is None:
        fy = _a(analysis["ground_reaction"]["fy"])
        t_s = m.get("takeoff_time_s")
        if np.isfinite(fy).any() and np.nanmax(fy) > 0:
            t_s = float(t[int(np.nanargmax(fy))])
        t_s = float(t[len(t) // 2]) if t_s is None else t_s
    i = int(np.argmin(np.abs(t - t_s)))
    points = analysis.get("points") or {}
    fig, ax = plt.subplots(figsize=(6, 6))
    for seg in analysis["segments"].values():
        a, b = points.get(seg.get("tail")), points.get(seg.get("tip"))
        if a and b and None not in (a["x"][i], a["y"][i], b["x"][i], b["y"][i]):
            ax.plot([a["x"][i], b["x"][i]], [a["y"][i], b["y"][i]], "-", lw=3, color="#3182bd")
    for name, p in points.items():
        x, y = p["x"][i], p["y"][i]
        if x is not None and y is not None:
            ax.plot(x, y, "o", color="#08519c", ms=4)
    weight = float(analysis.get("body_weight_n") or 700.0)
    scale = 0.3 / weight
    for name, j in analysis["joints"].items():
        p = points.get(name)
        if not p or p["x"][i] is None or j["fx"][i] is None:
            continue
        x, y, fx, fy = p["x"][i], p["y"][i], j["fx"][i], j["fy"][i]
        ax.annotate("", (x + fx * scale, y + fy * scale), (x, y),
                    arrowprops=dict(arrowstyle="->", color="#de2d26", lw=1.5))
        if j["moment"][i] is not None:
            ax.text(x + 0.02, y + 0.02, f"{name} {j['moment'][i]:.0f} N m", fontsize=7)
    cx, cy = analysis["com"]["x"][i], analysis["com"]["y"][i]
    if cx is not None:
        ax.plot(cx, cy, "kx", ms=8)
    ax.axhline(analysis["ground_reaction"].get("ground_y", 0.0), color="#8c6d31", lw=1)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"t = {t[i]:.3f} s   (arrows: load of the proximal on the distal segment, "
                 "0.3 m = 1 BW)", fontsize=8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    return _png(fig)


def analysis_plots(analysis: Mapping[str, Any]) -> dict[str, bytes]:
    """Every plot of :data:`PLOT_NAMES` as PNG bytes."""
    return {"com_path": com_path_png(analysis), "joint_angles": joint_angles_png(analysis),
            "joint_moments": joint_moments_png(analysis), "joint_forces": joint_forces_png(analysis),
            "ground_reaction": ground_reaction_png(analysis), "stick_figure": stick_figure_png(analysis)}
