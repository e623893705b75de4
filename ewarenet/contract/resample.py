"""Resampling gaits in time to an artifact's frame rate (its manifest's ``fps``), numpy only.

The same arithmetic as the training windows (``ewarenet.training.datamodules.forecast.resample``; a parity
test holds the two equal), so a consumer feeds an artifact what training saw.
"""
from __future__ import annotations

import math

import numpy as np


def resample(gait: np.ndarray, mask: np.ndarray | None, src_fps: float, dst_fps: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """``(..., T, J, C)`` gaits at ``src_fps`` (+ mask ``(..., T, J)``, None: all observed) ->
    the same span at ``dst_fps``: gaits in float64 when given float64 (world coordinates stay exact,
    as the artifacts' float64 path needs), else float32, and a bool mask; frame 0 kept.

    Linear interpolation in time; a resampled joint is observed only where both source frames it
    is interpolated from are (the one source frame where they coincide). The last frame is the
    last one at ``dst_fps`` that falls inside the source's span.
    """
    g = np.asarray(gait)
    if g.ndim < 3:
        raise ValueError(f"expected gaits (..., T, J, C), got shape {g.shape}")
    for name, fps in (("src_fps", src_fps), ("dst_fps", dst_fps)):
        if not (isinstance(fps, (int, float, np.number)) and math.isfinite(fps) and fps > 0):
            raise ValueError(f"{name} must be a positive frame rate, got {fps!r}")
    m = np.ones(g.shape[:-1], bool) if mask is None else np.asarray(mask, dtype=bool)
    if m.shape != g.shape[:-1]:
        raise ValueError(f"mask must have shape {g.shape[:-1]} (gaits without C), got {m.shape}")
    t = g.shape[-3]
    dtype = np.float64 if g.dtype == np.float64 else np.float32
    if abs(src_fps - dst_fps) < 1e-9 or t < 2:
        return g.astype(dtype), m.copy()
    n = int(np.floor((t - 1) / src_fps * dst_fps + 1e-9)) + 1
    src = np.arange(n) * (src_fps / dst_fps)                  # resampled frames in source frames
    i0 = np.minimum(np.floor(src).astype(int), t - 1)
    i1 = np.minimum(i0 + 1, t - 1)
    w = (src - i0)[:, None, None]
    out = (1 - w) * g[..., i0, :, :] + w * g[..., i1, :, :]
    exact = np.isclose(w[:, 0, 0], 0.0)[:, None]
    seen = np.where(exact, m[..., i0, :], m[..., i0, :] & m[..., i1, :])
    return out.astype(dtype), seen
