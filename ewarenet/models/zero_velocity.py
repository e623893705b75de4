"""Baseline: everyone freezes at their last observed pose (strong at short horizons)."""
from typing import Optional

import torch
from torch import nn

from ewarenet.models.masks import last_observed
from ewarenet.models.registry import register_forecaster


class ZeroVelocity(nn.Module):
    """The last observed position of every joint, repeated ``pred_frames`` times."""

    def __init__(self, pred_frames: int):
        super().__init__()
        self.pred_frames = int(pred_frames)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor,
                future: Optional[torch.Tensor] = None) -> torch.Tensor:
        return last_observed(obs, mask)[:, None].expand(-1, self.pred_frames, -1, -1).contiguous()


@register_forecaster("zero_velocity")
def build(obs_frames: int, pred_frames: int, channels: int) -> ZeroVelocity:
    return ZeroVelocity(pred_frames)
