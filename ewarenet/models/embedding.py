"""Gait -> image (ProxEmo's embedding) and view groups. One definition for training, evaluation
and the exported model.

A gait ``(N, T, 16, 3)`` becomes an image ``(N, 3, H, W)`` with rows = time, columns = joints and
channels = x, y, z. Each sample and channel is min-max normalised over all frames and joints *with
ProxEmo's inversion*, ``v' = (max_c - v) * 255 / (max_c - min_c)``, then resized bilinearly
(``cv2.resize`` / ``F.interpolate(align_corners=False)``, 244 x 244 at paper size).

Two steps come before that, here so that every caller does them identically:
- the gait is brought to a fixed number of frames: looped when shorter (ProxEmo tiles short EWalk
  gaits), centre-cropped when longer;
- optionally the root joint is subtracted per frame. EWalk is already root-centred, so this is a
  no-op there, but it makes an observed window with a global trajectory (NTU, the synthetic walks)
  look like the data the emotion network is trained on.

The torch path is the implementation (the exported networks run it, so it must be TorchScript);
``ewarenet.contract.gait_image`` is its numpy twin for consumers without torch (the learned
policy's gait images), and ``gait_to_image_cv2`` the OpenCV reference (ProxEmo's own pipeline):
tests hold all three equal. ``fit_length`` is here in torch for the same reason; data pipelines use
the contract's numpy one.

Training embeds inside the model too (``EmotionNet.forward``, the module ``ecn.pt`` exports), not
in the data pipeline: no stage outside the exported network computes the embedding, so training
and deployment share one implementation. OpenCV one gait at a time looks faster
(``benchmarks/bench_emotion.py``), but only because each image reuses the same cache-resident
memory; stacked into a batch, the form the network needs, it is about as fast as the batched torch
path at 244 x 244 and several times slower at 32 x 32, so moving the embedding into the data
pipeline would buy no speed and cost a second code path.
"""
from __future__ import annotations

from typing import List, Optional

import numpy as np
import torch

from ewarenet.contract.gait_image import fit_length as fit_length_numpy

NUM_VIEW_GROUPS = 4
DEGREES_PER_GROUP = 90.0
PROXEMO_VIEW_ANGLES = (30.0, 110.0, 200.0, 300.0)  # one per group


def view_group(angle_deg):
    """View group of a heading/view angle in degrees: floor((angle mod 360) / 90)."""
    a = np.mod(np.asarray(angle_deg, dtype=np.float64), 360.0)
    return np.minimum((a // DEGREES_PER_GROUP).astype(np.int64), NUM_VIEW_GROUPS - 1)


def class_index(emotion, group):
    """16-class target: 4 x emotion + view group (ProxEmo's layout)."""
    return np.asarray(emotion, dtype=np.int64) * NUM_VIEW_GROUPS + np.asarray(group, dtype=np.int64)


def fit_length(gaits: torch.Tensor, length: int) -> torch.Tensor:
    """Loop ``(N, T, J, C)`` gaits shorter than ``length`` frames, centre-crop longer ones (the
    TorchScript twin of ``ewarenet.contract.gait_image.fit_length``)."""
    t = gaits.shape[1]
    if t < length:
        reps = (length + t - 1) // t
        gaits = gaits.repeat(1, reps, 1, 1)[:, :length]
    elif t > length:
        start = (t - length) // 2
        gaits = gaits[:, start:start + length]
    return gaits


def resize_matrix(n_in: int, n_out: int) -> torch.Tensor:
    """``(n_out, n_in)`` weights of 1-D linear interpolation with half-pixel centres, clamped at the
    borders: the same sampling as ``cv2.INTER_LINEAR`` and ``F.interpolate(align_corners=False)``."""
    src = (torch.arange(n_out, dtype=torch.float64) + 0.5) * (n_in / n_out) - 0.5
    src = src.clamp(min=0.0)
    i0 = src.floor().long().clamp(max=n_in - 1)
    i1 = (i0 + 1).clamp(max=n_in - 1)
    w1 = src - i0.double()
    m = torch.zeros(n_out, n_in, dtype=torch.float64)
    rows = torch.arange(n_out)
    m.index_put_((rows, i0), 1.0 - w1, accumulate=True)
    m.index_put_((rows, i1), w1, accumulate=True)
    return m.float()


def gait_to_image(gaits: torch.Tensor, size: List[int], length: int = 75,
                  center_root: bool = True, rows: Optional[torch.Tensor] = None,
                  cols: Optional[torch.Tensor] = None) -> torch.Tensor:
    """``(N, T, 16, C)`` gaits -> ``(N, C, H, W)`` images in [0, 255] (rows time, columns joints).
    ``rows`` / ``cols``: ``resize_matrix(length, H)`` / ``resize_matrix(16, W)`` made once by the caller
    (an emotion network keeps them as buffers: the gait is always ``length`` x 16 here); None: made now."""
    g = fit_length(gaits.float(), length)
    if center_root:
        g = g - g[:, :, :1, :]
    x = g.permute(0, 3, 1, 2)                      # N, C, T, J
    lo, hi = torch.aminmax(x.flatten(2), dim=-1)   # one pass over each channel (same values as amin, amax)
    lo, hi = lo[:, :, None, None], hi[:, :, None, None]
    span = hi - lo
    # a constant channel (e.g. 2D data padded with zeros) maps to 0 instead of dividing by zero
    span = torch.where(span > 1e-12, span, torch.ones_like(span))
    img = (hi - x) * (255.0 / span)
    # bilinear resize as two small matrix products (separable): several times faster on a CPU
    # than F.interpolate for these tall-thin inputs, and exactly the same sampling
    if rows is None or rows.shape[1] != img.shape[2]:
        rows = resize_matrix(img.shape[2], int(size[0]))
    if cols is None or cols.shape[1] != img.shape[3]:
        cols = resize_matrix(img.shape[3], int(size[1]))
    return torch.matmul(torch.matmul(rows.to(img.device), img), cols.to(img.device).t())


def gait_to_image_cv2(gait: np.ndarray, size=(244, 244), length: int = 75,
                      center_root: bool = True) -> np.ndarray:
    """Reference implementation with OpenCV for one ``(T, 16, 3)`` gait -> ``(H, W, 3)`` float32."""
    import cv2

    g = fit_length_numpy(np.asarray(gait, dtype=np.float32), length)
    if center_root:
        g = g - g[:, :1, :]
    hi = g.max(axis=(0, 1), keepdims=True)
    lo = g.min(axis=(0, 1), keepdims=True)
    span = np.where(hi - lo > 1e-12, hi - lo, 1.0)
    img = ((hi - g) * (255.0 / span)).astype(np.float32)    # T, J, C: rows time, cols joints
    return cv2.resize(img, (int(size[1]), int(size[0])), interpolation=cv2.INTER_LINEAR)
