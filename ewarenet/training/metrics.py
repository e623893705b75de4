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
Units are those of the data (metres for 3D, pixels for 2D). ``ForecastErrors`` accumulates them
over batches (and processes) as a torchmetrics ``Metric``.
"""
from __future__ import annotations

import torch
from torchmetrics import Metric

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


class ForecastErrors(Metric):
    """The metrics above over a whole split: per-step sums (``ERROR_SUMS``) added up per batch and
    across processes, divided once in ``compute``."""

    full_state_update = False

    def __init__(self, pred_frames: int):
        super().__init__()
        for name in ERROR_SUMS:
            self.add_state(name, default=torch.zeros(pred_frames, dtype=torch.float64), dist_reduce_fx="sum")

    def update(self, pred, true, mask):
        for name, v in zip(ERROR_SUMS, per_step_errors(pred, true, mask)):
            getattr(self, name).add_(v.double())

    def compute(self) -> dict:
        def ratio(a, b):        # NaN, not a perfect-looking 0, where nothing was observed
            return torch.where(b > 0, a / b.clamp(min=1), torch.full_like(a, float("nan")))

        return {"mpjpe_step": ratio(self.l2, self.n), "mse_step": ratio(self.sq, self.n),
                "rr_mpjpe_step": ratio(self.rr, self.n_rr),
                "mpjpe": ratio(self.l2.sum(), self.n.sum()), "mse": ratio(self.sq.sum(), self.n.sum()),
                "rr_mpjpe": ratio(self.rr.sum(), self.n_rr.sum()),
                "ade": ratio(self.root.sum(), self.n_root.sum()), "fde": ratio(self.root[-1], self.n_root[-1])}
