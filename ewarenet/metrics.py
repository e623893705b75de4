"""Forecasting metrics, masked: unobserved future joints never count.

- ``mpjpe``: mean per-joint position error, the mean l2 distance between predicted and true
  joints. The paper calls this 'MSE' ("the average l2 distance between the ground-truth and the
  predicted poses at each time step"); it is not a squared error, so it is named for what it is.
- ``mse``: the true mean squared error (squared l2 per joint, averaged).
- ``ade`` / ``fde``: average / final l2 error of the root (joint 0) trajectory.
Units are those of the data (metres for 3D, pixels for 2D).
"""
from __future__ import annotations

import torch


def per_step_errors(pred: torch.Tensor, true: torch.Tensor, mask: torch.Tensor):
    """Sums and counts per future step: returns (l2 sum, squared sum, root l2 sum, joint count, root count),
    each of shape (T_pred,), so batches and processes can be accumulated before dividing."""
    d = torch.linalg.vector_norm(pred - true, dim=-1)             # (N, T, J)
    m = mask.float()
    return ((d * m).sum((0, 2)), ((d ** 2) * m).sum((0, 2)), (d[..., 0] * m[..., 0]).sum(0),
            m.sum((0, 2)), m[..., 0].sum(0))
