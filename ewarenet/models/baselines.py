"""Forecasting baselines that any learned forecaster must beat (plain, scriptable nn.Modules).

All share the forecasters' interface: observed gaits ``(N, T_obs, J, C)``, their mask
``(N, T_obs, J)`` and emotion probabilities ``(N, 4)`` (ignored here) -> the future ``(N, T_pred, J, C)``.
"""
from __future__ import annotations

from typing import Optional

import torch
from torch import nn


def last_observed(obs: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Per joint, the most recent observed position ``(N, J, C)``. A joint never observed in the
    window takes the root's (so fill values never matter, as long as the root is seen once)."""
    t = obs.shape[1]
    idx = torch.arange(t, device=obs.device).view(1, t, 1).expand_as(mask)
    last = torch.where(mask, idx, torch.zeros_like(idx)).amax(dim=1)                  # (N, J)
    pos = torch.gather(obs, 1, last[:, None, :, None].expand(-1, 1, -1, obs.shape[-1])).squeeze(1)
    seen = mask.any(dim=1).unsqueeze(-1)                                               # (N, J, 1)
    return torch.where(seen, pos, pos[:, :1])


class ZeroVelocity(nn.Module):
    """Everyone freezes at their last observed pose (strong at short horizons)."""

    def __init__(self, pred_frames: int):
        super().__init__()
        self.pred_frames = int(pred_frames)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        return last_observed(obs, mask)[:, None].expand(-1, self.pred_frames, -1, -1).contiguous()


class ConstantVelocity(nn.Module):
    """Every joint keeps the mean velocity of its last ``window`` observed frames."""

    def __init__(self, pred_frames: int, window: int = 5):
        super().__init__()
        self.pred_frames, self.window = int(pred_frames), int(window)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        w = min(self.window, obs.shape[1] - 1)
        recent = obs[:, -w - 1:]
        ok = (mask[:, -w - 1:][:, 1:] & mask[:, -w - 1:][:, :-1]).unsqueeze(-1).float()
        vel = ((recent[:, 1:] - recent[:, :-1]) * ok).sum(1) / ok.sum(1).clamp(min=1.0)   # (N, J, C)
        steps = torch.arange(1, self.pred_frames + 1, device=obs.device, dtype=obs.dtype).view(1, -1, 1, 1)
        return last_observed(obs, mask)[:, None] + steps * vel[:, None]


def fill_unobserved(obs: torch.Tensor, mask: torch.Tensor, last: Optional[torch.Tensor] = None) -> torch.Tensor:
    """Unobserved joints take their latest observed position (``last``, computed when not given),
    so nothing downstream (an embedding, the emotion network's per-sample min-max) sees fill values."""
    if last is None:
        last = last_observed(obs, mask)
    return torch.where(mask.unsqueeze(-1), obs, last.unsqueeze(1))
