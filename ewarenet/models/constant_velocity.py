"""Baseline: every joint keeps the mean velocity of its last ``window`` observed frames."""
from typing import Optional

import torch
from torch import nn

from ewarenet.models.masks import last_observed
from ewarenet.models.registry import register_forecaster


class ConstantVelocity(nn.Module):
    """Each joint moves on from its last observed position at its mean velocity over the last
    ``window`` frame pairs in which it was observed in both frames."""

    def __init__(self, pred_frames: int, window: int = 5):
        super().__init__()
        self.pred_frames, self.window = int(pred_frames), int(window)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor,
                future: Optional[torch.Tensor] = None) -> torch.Tensor:
        w = min(self.window, obs.shape[1] - 1)
        recent = obs[:, -w - 1:]
        ok = (mask[:, -w - 1:][:, 1:] & mask[:, -w - 1:][:, :-1]).unsqueeze(-1).float()
        vel = ((recent[:, 1:] - recent[:, :-1]) * ok).sum(1) / ok.sum(1).clamp(min=1.0)   # (N, J, C)
        steps = torch.arange(1, self.pred_frames + 1, device=obs.device, dtype=obs.dtype).view(1, -1, 1, 1)
        return last_observed(obs, mask)[:, None] + steps * vel[:, None]


@register_forecaster("constant_velocity")
def build(obs_frames: int, pred_frames: int, channels: int, window: int = 5) -> ConstantVelocity:
    return ConstantVelocity(pred_frames, window)
