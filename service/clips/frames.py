"""One frame of a stored clip, decoded with OpenCV (served as PNG, or read to check seeds)."""
from __future__ import annotations

import cv2
import numpy as np

from service.storage import Storage


def frame_image(storage: Storage, key: str, n: int) -> np.ndarray | None:
    """Frame ``n`` (0-based) of the stored video as a BGR image, or None where it does not decode."""
    with storage.local_path(key) as path:
        cap = cv2.VideoCapture(str(path))
        try:
            cap.set(cv2.CAP_PROP_POS_FRAMES, n)
            ok, image = cap.read()
        finally:
            cap.release()
    return image if ok else None


def frame_png(storage: Storage, key: str, n: int) -> bytes | None:
    """Frame ``n`` (0-based) of the stored video as PNG bytes, or None where it does not decode."""
    image = frame_image(storage, key, n)
    if image is None:
        return None
    ok, png = cv2.imencode(".png", image)
    return png.tobytes() if ok else None
