"""sensor_msgs/Image fields <-> numpy, without cv_bridge (8-bit encodings only)."""
from __future__ import annotations

import numpy as np

CHANNELS = {"rgb8": 3, "bgr8": 3, "mono8": 1}


def image_fields_to_array(encoding: str, height: int, width: int, step: int, data) -> np.ndarray:
    """A (H, W, 3) or (H, W) uint8 view of an image's data; ValueError naming what is inconsistent."""
    if encoding not in CHANNELS:
        raise ValueError(f"unsupported encoding {encoding!r} (supported: {', '.join(CHANNELS)})")
    h, w, c = int(height), int(width), CHANNELS[encoding]
    if h <= 0 or w <= 0:
        raise ValueError(f"empty image {w}x{h}")
    if step < w * c:
        raise ValueError(f"step {step} < width*channels {w * c}")
    buf = np.frombuffer(data, dtype=np.uint8) if not isinstance(data, np.ndarray) else data.reshape(-1)
    if buf.dtype != np.uint8:
        buf = buf.astype(np.uint8)
    if buf.size != step * h:
        raise ValueError(f"data has {buf.size} bytes, expected step*height = {step * h}")
    rows = buf.reshape(h, step)[:, :w * c]
    return rows.reshape(h, w, c) if c > 1 else rows


__all__ = ["CHANNELS", "image_fields_to_array"]
