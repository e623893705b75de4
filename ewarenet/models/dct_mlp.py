"""Learned baseline in the spirit of siMLPe (Guo et al. 2023): DCT over time, MLP blocks, inverse
DCT, offsets from the last observed pose.

Like the GRU (``gru.py``) it sees unobserved inputs replaced by the joint's last observed position,
reads the mask as input features, and starts from the zero-velocity baseline (its output layer is
zero at init). ``emotion`` and ``future`` are ignored.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Optional

import torch
from torch import nn

from ewarenet.models.masks import fill_unobserved, last_observed
from ewarenet.models.registry import ForecasterSizes, keep_sizes, register_forecaster


def dct_matrix(n: int) -> torch.Tensor:
    """Orthonormal DCT-II matrix ``D`` (n, n): ``D @ x`` are the coefficients of ``x`` along its
    first axis, ``D.T @ c`` inverts it, ``D @ D.T == I``."""
    k = torch.arange(n, dtype=torch.float64)[:, None]
    t = torch.arange(n, dtype=torch.float64)[None, :]
    d = torch.cos(math.pi * (2 * t + 1) * k / (2 * n)) * math.sqrt(2.0 / n)
    d[0] = d[0] / math.sqrt(2.0)
    return d.float()


@dataclass
class DCTMLPConfig(ForecasterSizes):
    dim: int = 64                     # spatial width inside the blocks (input features: J*C + J)
    blocks: int = 4
    norm: str = "layernorm"           # "layernorm" (over the spatial features, as siMLPe) | "none"
    spatial_fc: bool = False          # also a spatial FC in every block (siMLPe's default: temporal only)

    def __post_init__(self):
        super().__post_init__()
        if self.dim < 1 or self.blocks < 0:
            raise ValueError(f"dim must be >= 1 and blocks >= 0, got {self.dim}, {self.blocks}")
        if self.norm not in ("layernorm", "none"):
            raise ValueError(f"norm must be 'layernorm' or 'none', got {self.norm!r}")

    def to_dict(self) -> dict:
        return asdict(self)


class MLPBlock(nn.Module):
    """``x + norm(FC_time(x))`` (then optionally ``x + norm(FC_space(x))``) on ``x`` (N, T, D):
    siMLPe's block, no activation (LayerNorm is the only nonlinearity)."""

    def __init__(self, frames: int, dim: int, norm: str, spatial_fc: bool):
        super().__init__()
        self.temporal = nn.Linear(frames, frames)
        self.norm_t = nn.LayerNorm(dim) if norm == "layernorm" else nn.Identity()
        self.has_spatial = bool(spatial_fc)
        self.spatial = nn.Linear(dim, dim) if spatial_fc else nn.Identity()
        self.norm_s = nn.LayerNorm(dim) if norm == "layernorm" and spatial_fc else nn.Identity()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x + self.norm_t(self.temporal(x.transpose(1, 2)).transpose(1, 2))
        if self.has_spatial:
            x = x + self.norm_s(self.spatial(x))
        return x


@register_forecaster("dct_mlp", config=DCTMLPConfig)
class DCTMLP(nn.Module):
    """siMLPe-style forecaster. The observed frames are padded with the last observed pose repeated
    T_pred times (T = T_obs + T_pred, as in LTD), so the future is read off a length-preserving
    network: DCT along time (an orthonormal (T, T) buffer), a spatial FC in, ``blocks`` residual
    temporal-FC blocks, a spatial FC out, inverse DCT; the last T_pred frames are offsets added to
    the last observed pose. The output FC starts at zero (the zero-velocity baseline). The mask is
    an input feature (padded frames count as unobserved); ``emotion`` is ignored."""

    def __init__(self, cfg: DCTMLPConfig):
        super().__init__()
        keep_sizes(self, cfg)
        jc = cfg.joints * cfg.channels
        frames = cfg.obs_frames + cfg.pred_frames
        self.register_buffer("dct", dct_matrix(frames), persistent=False)
        self.fc_in = nn.Linear(jc + cfg.joints, cfg.dim)
        self.blocks = nn.ModuleList([MLPBlock(frames, cfg.dim, cfg.norm, cfg.spatial_fc)
                                     for _ in range(cfg.blocks)])
        self.fc_out = nn.Linear(cfg.dim, jc)
        nn.init.zeros_(self.fc_out.weight)
        nn.init.zeros_(self.fc_out.bias)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor,
                future: Optional[torch.Tensor] = None) -> torch.Tensor:
        n, t = obs.shape[0], obs.shape[1]
        last = last_observed(obs, mask)                                    # (N, J, C)
        x = torch.cat([fill_unobserved(obs, mask, last),
                       last.unsqueeze(1).expand(-1, self.pred_frames, -1, -1)], dim=1)
        m = torch.cat([mask.to(obs.dtype), obs.new_zeros(n, self.pred_frames, self.joints)], dim=1)
        x = torch.cat([x.reshape(n, t + self.pred_frames, -1), m], dim=-1)  # (N, T, J*C + J)
        z = self.fc_in(torch.matmul(self.dct, x))                          # DCT over time
        for block in self.blocks:
            z = block(z)
        y = torch.matmul(self.dct.t(), self.fc_out(z))                     # inverse DCT
        offsets = y[:, t:].reshape(n, self.pred_frames, self.joints, self.channels)
        return last.unsqueeze(1) + offsets
