"""Forecasting metrics, masked: unobserved future joints never count.

- ``mpjpe``: mean per-joint position error, the mean l2 distance between predicted and true
  joints in the data's global frame, so it includes the error of where the body went. The paper
  calls this 'MSE' ("the average l2 distance between the ground-truth and the predicted poses at
  each time step"); it is not a squared error, so it is named for what it is.
- ``rr_mpjpe``: root-relative mpjpe, the pose error with the trajectory removed: each predicted
  and each true pose has its own root (joint 0) subtracted before the l2 distance, as the
  Human3.6M literature reports it. Counted over the 15 non-root joints (the root's own error is 0
  by construction), where both the joint and the root are observed.
- ``mse``: the squared l2 distance per joint, averaged: ``|pred - true|^2`` summed over the C
  coordinates. That is C times the per-coordinate mean squared error that training minimises
  (which also works in normalised units).
- ``ade`` / ``fde``: average / final l2 error of the root trajectory.
Units are those of the data (metres for 3D, pixels for 2D).
"""
from __future__ import annotations

import torch

# the sums per future step that ``per_step_errors`` returns, in order
ERROR_SUMS = ("l2", "sq", "root", "n", "n_root", "rr", "n_rr")


def per_step_errors(pred: torch.Tensor, true: torch.Tensor, mask: torch.Tensor):
    """Sums and counts per future step, named by ``ERROR_SUMS``: (l2 sum, squared sum, root l2 sum,
    joint count, root count, root-relative l2 sum, root-relative count), each of shape (T_pred,),
    so batches and processes can be accumulated before dividing."""
    d = torch.linalg.vector_norm(pred - true, dim=-1)             # (N, T, J)
    m = mask.float()
    rel = torch.linalg.vector_norm((pred[..., 1:, :] - pred[..., :1, :]) - (true[..., 1:, :] - true[..., :1, :]),
                                   dim=-1)                        # (N, T, J - 1)
    m_rel = (mask[..., 1:] & mask[..., :1]).float()
    return ((d * m).sum((0, 2)), ((d ** 2) * m).sum((0, 2)), (d[..., 0] * m[..., 0]).sum(0),
            m.sum((0, 2)), m[..., 0].sum(0), (rel * m_rel).sum((0, 2)), m_rel.sum((0, 2)))
