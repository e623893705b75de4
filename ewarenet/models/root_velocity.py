"""Baseline: the last observed pose, carried along the root's mean velocity over the observed window."""
from __future__ import annotations

from typing import Optional

import torch
from torch import nn

from ewarenet.models.masks import last_observed
from ewarenet.models.registry import register_forecaster


def _at_frame(x: torch.Tensor, frame: torch.Tensor) -> torch.Tensor:
    """``x[n, frame[n]]`` for ``x`` of shape (N, T, C)."""
    return torch.gather(x, 1, frame.view(-1, 1, 1).expand(-1, 1, x.shape[-1])).squeeze(1)


class RootVelocity(nn.Module):
    """The last observed pose, translated along the root's mean velocity over the observed window.

    The whole body moves as one: limbs keep their last pose (no per-joint extrapolation, which
    turns swinging arms and legs into straight lines) while the body travels as the walker did.
    The velocity is the root's displacement between its first and last sighting in the window,
    divided by the frames between them; a root seen fewer than twice gives zero velocity.
    """

    def __init__(self, pred_frames: int):
        super().__init__()
        self.pred_frames = int(pred_frames)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor,
                future: Optional[torch.Tensor] = None) -> torch.Tensor:
        t = obs.shape[1]
        idx = torch.arange(t, device=obs.device).view(1, t)
        seen = mask[:, :, 0]                                                              # (N, T)
        first = torch.where(seen, idx, torch.full_like(idx, t)).amin(dim=1).clamp(max=t - 1)
        last = torch.where(seen, idx, torch.zeros_like(idx)).amax(dim=1)
        root = obs[:, :, 0]                                                               # (N, T, C)
        span = (last - first).clamp(min=0).to(obs.dtype).unsqueeze(-1)                   # (N, 1)
        moved = _at_frame(root, last) - _at_frame(root, first)
        vel = torch.where(span > 0, moved / span.clamp(min=1.0), torch.zeros_like(moved))
        # each joint travels from its own last sighting (frame ``seen_at``) to future frame t - 1 + k
        seen_at = torch.where(mask, idx.unsqueeze(-1), torch.zeros_like(idx).unsqueeze(-1)).amax(dim=1)   # (N, J)
        seen_at = torch.where(mask.any(dim=1), seen_at, last.unsqueeze(1))   # never seen: it sits at the root
        k = torch.arange(1, self.pred_frames + 1, device=obs.device).view(1, -1, 1)
        steps = (t - 1 + k - seen_at.unsqueeze(1)).to(obs.dtype).unsqueeze(-1)                          # (N, P, J, 1)
        return last_observed(obs, mask)[:, None] + steps * vel[:, None, None, :]


@register_forecaster("root_velocity")
def build(obs_frames: int, pred_frames: int, channels: int) -> RootVelocity:
    return RootVelocity(pred_frames)
