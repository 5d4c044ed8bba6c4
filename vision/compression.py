"""The encoder's lag: how far heavy compression may put a moving marker's centre behind it.

An H.264 encoder at a high quantiser codes a moving marker's macroblock as its reference frame's
pixels moved by a motion vector, with the difference left after quantisation dropped: the blob in
the decoded frame sits where the reference put it, behind the marker along its path, smoothly from
frame to frame (no track check sees it). The coarser the quantiser (QP) and the faster the marker
(px per frame), the farther behind.

``QuantiserRecord`` keeps, for each tracked sample, the QP of the macroblock under the marker's
centre (``yuv.block_quantisers``, exported by FFmpeg's decoder), and the clip's compression (codec
parameter type).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from vision.yuv import H264_MACROBLOCK_PX


#: The codec whose lag is measured (``LAG_TABLE``), as FFmpeg names its decoder: only its clips'
#: quantisers are asked of the decoder and read.
LAG_MEASURED_CODEC = "h264"


@njit(cache=True, nogil=True)
def _gather_block_values(blocks, xy, out):
    """``out[k]`` = the value of the 16x16 px block of ``blocks`` under ``xy[k]`` (px, pixel
    centres at integers), for each found marker (``xy`` not NaN); the others left as they are."""
    rows, cols = blocks.shape
    for k in range(xy.shape[0]):
        x, y = xy[k, 0], xy[k, 1]
        if x == x and y == y:
            r = min(max(int((y + 0.5) // H264_MACROBLOCK_PX), 0), rows - 1)
            c = min(max(int((x + 0.5) // H264_MACROBLOCK_PX), 0), cols - 1)
            out[k] = blocks[r, c]


class QuantiserRecord:
    """Per sample (frame, marker) the quantiser of the block under the marker's centre (NaN where
    the marker was not found or the frame carried none)."""

    def __init__(self, frames: int, markers: int):
        self.sample_qp = np.full((frames, markers), np.nan)
        self.kind: str | None = None  # "H264" or "MPEG2" (MPEG-1/2, MPEG-4 Part 2: qscale 1-31)

    def note(self, row: int, quantisers: tuple[str, np.ndarray] | None, xy: np.ndarray) -> None:
        """Record frame ``row``: its ``quantisers`` (``yuv.block_quantisers``) under the markers'
        centres ``xy`` (markers, 2) px of the stored (decoded, unturned) frame (NaN: not found). Cheap: one compiled gather per frame."""
        if quantisers is None:
            return
        if row >= self.sample_qp.shape[0]:
            self.sample_qp = self.resized(2 * row + 1).sample_qp
        self.kind, blocks = quantisers
        _gather_block_values(blocks, xy, self.sample_qp[row])

    def resized(self, frames: int) -> "QuantiserRecord":
        """The first ``frames`` rows, padded with NaN."""
        out = QuantiserRecord(frames, self.sample_qp.shape[1])
        n = min(frames, self.sample_qp.shape[0])
        out.sample_qp[:n], out.kind = self.sample_qp[:n], self.kind
        return out


#: A sample whose expected spread about its corrected position exceeds this (px) is uncertain.
#: Chosen: the 2 px goal (issue 12) less a margin for the 1 % of each cell's samples beyond its
#: 99th percentile (on the measurement's clips 1.7 left 3 of 5550 CRF-35 samples unflagged over
#: 2 px, 2.0 left 28).
MAX_SPREAD_PX = 1.7

#: An expected lag smaller than this (px) is not taken off: it is within the centre's own scatter.
#: Measured: taking off every lag raised the RMS error on bench/markers.py's 1920x1080 CRF-23 clip
#: (QP under 34, lags of 0.02-0.2 px) from 0.191 to 0.199 px.
MIN_LAG_PX = 0.2

#: Cells of the measured relation (``LAG_TABLE``): H.264 QP (the quantiser step doubles every 6)
#: and the marker's speed along its path (px/frame). Chosen: the QP range of libx264 CRF 23-35
#: on noisy footage (29-47), in steps of 3 (a step of 1.26 in quantiser step size).
QP_EDGES = (0, 31, 34, 37, 40, 43, 46, 52)
SPEED_EDGES = (0.0, 0.5, 1.5, 3.0, 6.0, np.inf)


#: Measured (bench/compression_lag.py, seed 11: libx264 veryfast CRF 23-35, 30-500 frames/s, noise
#: 2 and 8 grey levels, the default extraction): per QP cell (rows, ``QP_EDGES``) and speed cell
#: (columns, ``SPEED_EDGES``) the median error along the path (px, negative: behind the marker)
#: and the 99th percentile of the error left once it is taken off (px); None: under 20 samples.
LAG_TABLE: tuple[tuple[tuple[float, float] | None, ...], ...] = (
    ((-0.12, 0.8), (-0.07, 0.95), (-0.01, 0.9), (-0.06, 0.9), (-0.04, 0.9)),
    ((-0.27, 0.99), (-0.19, 1.09), (-0.02, 1.21), (-0.05, 1.14), (-0.04, 1.01)),
    ((-0.46, 1.21), (-0.29, 1.33), (-0.11, 1.33), (-0.04, 1.34), (0.01, 1.29)),
    ((-0.66, 1.46), (-0.45, 1.57), (-0.11, 1.56), (-0.08, 1.64), (-0.07, 1.42)),
    ((-0.88, 1.54), (-0.68, 1.79), (-0.23, 1.97), (-0.14, 1.85), (-0.06, 1.53)),
    ((-0.9, 2.0), (-0.73, 1.96), (-0.39, 2.15), (-0.1, 2.38), (0.01, 1.65)),
    ((-0.95, 1.63), (-0.55, 1.86), (-0.42, 2.3), (-0.3, 2.08), (-0.12, 2.47)),
)


def path_velocity(xy: np.ndarray) -> np.ndarray:
    """(frames, markers, 2) velocity along each measured path (px/frame): the central difference
    over 2 frames on either side where both are measured, else over 1, else NaN (``xy`` NaN where
    not measured)."""
    out = np.full(xy.shape, np.nan)
    for span in (1, 2):
        if xy.shape[0] > 2 * span:
            step = (xy[2 * span :] - xy[: -2 * span]) / (2 * span)
            inner = out[span:-span]
            np.copyto(inner, step, where=np.isfinite(step))
    return out


def cell_of(edges: tuple[float, ...], values: np.ndarray) -> np.ndarray:
    """The cell of each value between ``edges`` (0 .. len(edges) - 2; NaN values: -1)."""
    cells = np.searchsorted(np.asarray(edges, float), values, side="right") - 1
    return np.where(np.isfinite(values), np.clip(cells, 0, len(edges) - 2), -1)


def _dense(table: tuple) -> np.ndarray:
    """``LAG_TABLE`` as a (QP cells, speed cells, 2) array; a cell not measured takes its QP row's
    nearest measured speed cell (the relation is flat in speed above 3 px/frame)."""
    out = np.full((len(QP_EDGES) - 1, len(SPEED_EDGES) - 1, 2), np.nan)
    for q, row in enumerate(table):
        measured = [s for s, cell in enumerate(row) if cell is not None]
        for s in range(len(row)):
            out[q, s] = row[min(measured, key=lambda m: abs(m - s))]
    return out


def lag_and_spread(qp: np.ndarray, speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The expected lag (px along the path, negative: behind) and the spread left about it (px,
    99th percentile) of H.264 samples of quantiser ``qp`` moving at ``speed`` px/frame
    (``LAG_TABLE``). A sample of unknown speed gets no lag and the largest spread of its QP row; a
    sample of unknown QP neither."""
    table = _dense(LAG_TABLE)
    q, s = cell_of(QP_EDGES, qp), cell_of(SPEED_EDGES, speed)
    lag, spread = np.zeros(qp.shape), np.zeros(qp.shape)
    known = (q >= 0) & (s >= 0)
    lag[known], spread[known] = table[q[known], s[known], 0], table[q[known], s[known], 1]
    no_speed = (q >= 0) & (s < 0)
    spread[no_speed] = table[q[no_speed], :, 1].max(axis=-1)
    return lag, spread


def compression_corrected(xy: np.ndarray, record: QuantiserRecord | None) -> tuple[np.ndarray, np.ndarray]:
    """``xy`` (frames, markers, 2) px, NaN where not measured, with each H.264 sample moved forwards
    along its path by its expected lag, and where the spread left may put it more than
    ``MAX_SPREAD_PX`` off (``uncertain``); lags under ``MIN_LAG_PX`` are left. A sample without a
    quantiser of its own (tracked backwards from the seed, or its block not read) takes its marker's median over the clip;
    a clip whose codec exports no H.264 QP (MPEG-4 Part 2's qscale is on another scale, MJPEG and
    HEVC export none) is left as it is, nothing flagged."""
    uncertain = np.zeros(xy.shape[:2], bool)
    if record is None or record.kind != "H264" or not np.isfinite(record.sample_qp).any():
        return xy, uncertain
    qp = record.resized(xy.shape[0]).sample_qp
    with np.errstate(all="ignore"):
        typical = np.nanmedian(qp, axis=0)  # per marker; NaN for a marker never read
        typical = np.where(np.isfinite(typical), typical, np.nanmedian(qp))
    qp = np.where(np.isfinite(qp), qp, typical[None, :])
    velocity = path_velocity(xy)
    speed = np.linalg.norm(velocity, axis=2)
    lag, spread = lag_and_spread(qp, speed)
    lag[np.abs(lag) < MIN_LAG_PX] = 0.0
    with np.errstate(all="ignore"):
        along = np.nan_to_num(velocity / speed[..., None])  # unit vector; (0, 0) where still or unknown
    measured = np.isfinite(xy[..., 0])
    return xy - lag[..., None] * along, measured & (spread > MAX_SPREAD_PX)


COMPRESSION_SAMPLE_FRAMES = 150  # frames decoded from the start to describe a clip's compression (5 s at 30 frames/s)


def clip_compression(path: str, frames: int = COMPRESSION_SAMPLE_FRAMES) -> dict:
    """The compression of the clip at ``path`` from its first ``frames`` frames: the codec, the
    kind of quantiser its decoder exports ("H264": QP 0-51; "MPEG2": MPEG-1/2 and MPEG-4 Part 2's
    qscale 1-31; None: none, as for MJPEG and HEVC), and the median and 90th percentile over
    those frames of each frame's mean block quantiser (None without quantisers)."""
    import av

    from vision.yuv import block_quantisers

    means: list[float] = []
    kind = codec = None
    try:
        with av.open(str(path)) as container:
            stream = container.streams.video[0]
            codec = stream.codec_context.name
            stream.codec_context.options = {"export_side_data": "venc_params"}
            for n, frame in enumerate(container.decode(stream)):
                if n >= frames:
                    break
                if (quantisers := block_quantisers(frame)) is not None:
                    kind, blocks = quantisers
                    means.append(float(blocks.mean()))
    except (av.FFmpegError, IndexError, OSError):
        pass
    return {
        "codec": codec,
        "quantiser": kind,
        "frames_read": len(means),
        "qp_median": round(float(np.median(means)), 2) if means else None,
        "qp_p90": round(float(np.percentile(means, 90)), 2) if means else None,
    }


def quantisers_under(path: str, xy: np.ndarray, start: int = 0) -> QuantiserRecord:
    """A ``QuantiserRecord`` of the clip at ``path`` for the markers at ``xy`` (frames, markers, 2)
    px, frames ``start`` on, decoded once more by PyAV: for tracks read through OpenCV, whose frames
    carry no quantisers, so that both readers give the same tracks. The positions are of the upright
    picture, as OpenCV turns a clip with a display rotation; the blocks of the stored frame
    (``yuv.stored_xy``). A clip of another codec than :data:`LAG_MEASURED_CODEC` gets an empty
    record without being decoded."""
    import av

    from vision.yuv import block_quantisers, display_rotation_deg, stored_xy

    record = QuantiserRecord(xy.shape[0], xy.shape[1])
    try:
        with av.open(str(path)) as container:
            stream = container.streams.video[0]
            if stream.codec_context.name != LAG_MEASURED_CODEC:  # nothing would be corrected: no second decode
                return record
            stream.codec_context.options = {"export_side_data": "venc_params"}
            for row, frame in enumerate(container.decode(stream)):
                if row >= xy.shape[0]:
                    break
                if row >= start:
                    at = stored_xy(xy[row], display_rotation_deg(frame), frame.width, frame.height)
                    record.note(row, block_quantisers(frame), at)
    except (av.FFmpegError, IndexError, OSError):
        pass
    return record
