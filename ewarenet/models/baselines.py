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

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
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


def fill_unobserved(obs: torch.Tensor, mask: torch.Tensor, last: Optional[torch.Tensor] = None) -> torch.Tensor:
    """Unobserved joints take their latest observed position (``last``, computed when not given),
    so nothing downstream (an embedding, the emotion network's per-sample min-max) sees fill values."""
    if last is None:
        last = last_observed(obs, mask)
    return torch.where(mask.unsqueeze(-1), obs, last.unsqueeze(1))
