"""Observation-mask helpers shared by the forecasters, the task and the artifacts.

Gaits are ``(N, T, J, C)`` with a boolean mask ``(N, T, J)``, True where observed; an unobserved
slot holds an arbitrary value, which these helpers keep from reaching anything downstream.
"""
from __future__ import annotations

from typing import Optional

import torch


def last_observed(obs: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Per joint, the most recent observed position ``(N, J, C)``. A joint never observed in the
    window takes the root's (so fill values never matter, as long as the root is seen once)."""
    t = obs.shape[1]
    idx = torch.arange(t, device=obs.device).view(1, t, 1).expand_as(mask)
    last = torch.where(mask, idx, torch.zeros_like(idx)).amax(dim=1)                  # (N, J)
    pos = torch.gather(obs, 1, last[:, None, :, None].expand(-1, 1, -1, obs.shape[-1])).squeeze(1)
    seen = mask.any(dim=1).unsqueeze(-1)                                               # (N, J, 1)
    return torch.where(seen, pos, pos[:, :1])


def fill_unobserved(obs: torch.Tensor, mask: torch.Tensor, last: Optional[torch.Tensor] = None) -> torch.Tensor:
    """Unobserved joints take their latest observed position (``last``, computed when not given),
    so nothing downstream (an embedding, the emotion network's per-sample min-max) sees fill values."""
    if last is None:
        last = last_observed(obs, mask)
    return torch.where(mask.unsqueeze(-1), obs, last.unsqueeze(1))
