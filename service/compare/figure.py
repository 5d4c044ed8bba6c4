"""The comparison picture (PNG): CoM paths and joint angles of several jumps or simulations overlaid,
time-aligned at take-off (t = 0) and with every take-off CoM at x = 0.

Drawn with matplotlib's object API on the Agg canvas (no pyplot state: safe in threads).  The
compare endpoint serves it, and the worker draws it for a variant against its baseline.
"""

from __future__ import annotations

import io
from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def _png(fig: Figure) -> bytes:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def comparison_png(curves: Sequence[Mapping[str, Any]], labels: Sequence[str]) -> bytes:
    """CoM paths and joint angles of several results overlaid, take-off at t = 0 and x = 0.

    curves: :func:`sim.whatif.compare.aligned_curves` of each result; labels: one per result.
    """
    joints: list[str] = []
    for c in curves:
        joints += [j for j in c["joint_angles_deg"] if j not in joints]
    n_rows = 1 + (len(joints) + 1) // 2
    fig = Figure(figsize=(8, 2.6 * n_rows))
    ax = fig.add_subplot(n_rows, 1, 1)
    for c, label in zip(curves, labels):
        x, y = (np.array([np.nan if v is None else v for v in c[k]], float) for k in ("com_x", "com_y"))
        ax.plot(x, y, label=label)
    ax.axvline(0, c="grey", lw=0.8, ls=":")
    ax.set_xlabel("CoM x from take-off (m)")
    ax.set_ylabel("CoM height (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    for k, joint in enumerate(joints):
        ax = fig.add_subplot(n_rows, 2, 3 + k)
        for c, label in zip(curves, labels):
            if joint in c["joint_angles_deg"]:
                t = np.array([np.nan if v is None else v for v in c["t"]], float)
                a = np.array([np.nan if v is None else v for v in c["joint_angles_deg"][joint]], float)
                ax.plot(t, a, label=label)
        ax.axvline(0, c="grey", lw=0.8, ls=":")
        ax.set_title(f"{joint} angle (°)", fontsize=8)
        ax.set_xlabel("t from take-off (s)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return _png(fig)
