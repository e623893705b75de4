"""The gait-image embedding (ProxEmo's) in numpy, for consumers without torch: the same image as the
training package's ``gait_to_image`` for the same gait (a test holds the two equal).

A gait ``(N, T, 16, C)`` becomes ``(N, C, H, W)``, rows = time, columns = joints, channels = the
coordinates:

1. brought to ``length`` frames: looped when shorter, centre-cropped when longer;
2. optionally root-centred (the root joint subtracted per frame);
3. per sample and channel, min-max normalised over all frames and joints with ProxEmo's inversion,
   ``v' = (max_c - v) * 255 / (max_c - min_c)`` (a constant channel maps to 0);
4. resized bilinearly with half-pixel centres, clamped at the borders (``cv2.INTER_LINEAR``,
   ``F.interpolate(align_corners=False)``), as two separable matrix products.

Values lie in [0, 255]; divide by 255 for [0, 1].
"""
from __future__ import annotations

import numpy as np


def fit_length(gaits: np.ndarray, length: int) -> np.ndarray:
    """Gaits ``(..., T, J, C)`` (one gait or a batch) looped to ``length`` frames when shorter,
    centre-cropped when longer. The one numpy implementation (``ewarenet.models.embedding.fit_length``
    is its TorchScript twin, held equal by a test)."""
    t = gaits.shape[-3]
    if t < length:
        reps = [1] * gaits.ndim
        reps[-3] = -(-length // t)
        return np.tile(gaits, reps)[..., :length, :, :]
    start = (t - length) // 2
    return gaits[..., start:start + length, :, :]


def resize_matrix(n_in: int, n_out: int) -> np.ndarray:
    """``(n_out, n_in)`` weights of 1-D linear interpolation with half-pixel centres, clamped at
    the borders (source index ``(i + 0.5) n_in / n_out - 0.5``, at least 0)."""
    src = np.maximum((np.arange(n_out, dtype=np.float64) + 0.5) * (n_in / n_out) - 0.5, 0.0)
    i0 = np.minimum(np.floor(src).astype(np.int64), n_in - 1)
    i1 = np.minimum(i0 + 1, n_in - 1)
    w1 = src - i0
    m = np.zeros((n_out, n_in))
    rows = np.arange(n_out)
    np.add.at(m, (rows, i0), 1.0 - w1)
    np.add.at(m, (rows, i1), w1)
    return m


def gait_to_image(gaits, size=(32, 32), length: int = 75, center_root: bool = True) -> np.ndarray:
    """``(N, T, J, C)`` gaits -> ``(N, C, H, W)`` float32 images in [0, 255] (``size`` = (H, W))."""
    g = np.asarray(gaits, dtype=np.float32)
    if g.ndim != 4 or g.shape[1] < 1:
        raise ValueError(f"gaits must be (N, T >= 1, joints, channels), got {list(g.shape)}")
    h, w = (int(s) for s in size)
    if h < 1 or w < 1 or length < 1:
        raise ValueError(f"image size and length must be positive, got size {list(size)}, length {length}")
    g = fit_length(g, int(length))
    if center_root:
        g = g - g[:, :, :1, :]
    x = g.transpose(0, 3, 1, 2)                               # N, C, T, J
    hi = x.max(axis=(2, 3), keepdims=True)
    lo = x.min(axis=(2, 3), keepdims=True)
    span = np.where(hi - lo > 1e-12, hi - lo, np.float32(1.0))
    img = (hi - x) * (np.float32(255.0) / span)
    rows = resize_matrix(img.shape[2], h).astype(np.float32)
    cols = resize_matrix(img.shape[3], w).astype(np.float32)
    return (rows @ img @ cols.T).astype(np.float32)
