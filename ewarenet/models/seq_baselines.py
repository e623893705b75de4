"""Learned sequence baselines for full-body forecasting: a GRU seq2seq and a siMLPe-style DCT-MLP.

Both share the forecasters' interface, ``forward(obs (N, T_obs, J, C), mask (N, T_obs, J),
emotion (N, 4)) -> future (N, T_pred, J, C)``, in the caller's normalised coordinates, with
T_obs and T_pred fixed at construction. Both anchor the future at each joint's most recent
observed position (``last_observed``, as the zero-velocity baseline does) and start training
from the zero-velocity baseline exactly: their output layers are initialised to zero.

Unobserved inputs hold arbitrary values, so both models first replace them by the joint's most
recent observed position (the value the forecast is anchored at) and read the mask as extra
input features: the output does not depend on what fills an unobserved slot, but does depend on
*which* slots are unobserved.

Plain, scriptable ``nn.Module``s; the ideas are those of standard GRU seq2seq forecasters
(Martinez et al. 2017, residual velocities) and siMLPe (Guo et al. 2023, DCT + MLP over time).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import List

import torch
from torch import nn

from ewarenet.models.baselines import fill_unobserved, last_observed


def dct_matrix(n: int) -> torch.Tensor:
    """Orthonormal DCT-II matrix ``D`` (n, n): ``D @ x`` are the coefficients of ``x`` along its
    first axis, ``D.T @ c`` inverts it, ``D @ D.T == I``."""
    k = torch.arange(n, dtype=torch.float64)[:, None]
    t = torch.arange(n, dtype=torch.float64)[None, :]
    d = torch.cos(math.pi * (2 * t + 1) * k / (2 * n)) * math.sqrt(2.0 / n)
    d[0] = d[0] / math.sqrt(2.0)
    return d.float()


def num_parameters(module: nn.Module, trainable_only: bool = True) -> int:
    return sum(p.numel() for p in module.parameters() if p.requires_grad or not trainable_only)


def _check_sizes(joints: int, channels: int, obs_frames: int, pred_frames: int):
    if joints < 1 or channels < 1 or obs_frames < 1 or pred_frames < 1:
        raise ValueError(f"joints, channels, obs_frames and pred_frames must be >= 1, got "
                         f"{joints}, {channels}, {obs_frames}, {pred_frames}")


# ----------------------------------------------------------------------------------------- GRU


@dataclass
class GRUSeq2SeqConfig:
    joints: int = 16
    channels: int = 3
    obs_frames: int = 30
    pred_frames: int = 30
    hidden: int = 128
    layers: int = 1
    dropout: float = 0.0              # on the embedded inputs, and between GRU layers
    use_emotion: bool = False         # concatenate the 4 emotion probabilities to every decoder input
    offset_inputs: bool = True        # also feed each pose's displacement from the anchor (see below)

    def __post_init__(self):
        _check_sizes(self.joints, self.channels, self.obs_frames, self.pred_frames)
        if self.hidden < 1 or self.layers < 1:
            raise ValueError(f"hidden and layers must be >= 1, got {self.hidden}, {self.layers}")
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"dropout must be in [0, 1), got {self.dropout}")

    def to_dict(self) -> dict:
        return asdict(self)


class GRUSeq2Seq(nn.Module):
    """GRU encoder over the observed frames (each frame: the flattened pose and its mask, linearly
    embedded), whose final state starts a GRU decoder unrolled for T_pred steps from the last
    observed pose. Each step predicts a residual velocity, ``next = previous + Linear(hidden)``,
    and the decoder reads its own previous prediction: it is free-running in training as in
    inference (no teacher forcing), so there is no train/test gap and gradients flow through the
    fed-back predictions (full backpropagation through the rollout).

    With ``offset_inputs`` every encoder and decoder input also carries the pose minus the anchor
    (the last observed pose): a GRU learns slowly to difference two nearly equal, much larger
    inputs, and motion *is* that difference. On synthetic straight lines (T_obs = T_pred = 10,
    batch 64, Adam 3e-3, 200 steps) a 64-unit model reaches 8% of the zero-velocity error with
    it and 62% without."""

    def __init__(self, cfg: GRUSeq2SeqConfig):
        super().__init__()
        self.cfg = cfg
        jc = cfg.joints * cfg.channels
        self.joints, self.channels = cfg.joints, cfg.channels
        self.obs_frames, self.pred_frames = cfg.obs_frames, cfg.pred_frames
        self.use_emotion = bool(cfg.use_emotion)
        self.offset_inputs = bool(cfg.offset_inputs)
        pose_in = 2 * jc if self.offset_inputs else jc
        between = cfg.dropout if cfg.layers > 1 else 0.0          # nn.GRU warns on dropout with 1 layer
        self.embed_obs = nn.Linear(pose_in + cfg.joints, cfg.hidden)
        self.encoder = nn.GRU(cfg.hidden, cfg.hidden, cfg.layers, batch_first=True, dropout=between)
        self.embed_pose = nn.Linear(pose_in + (4 if self.use_emotion else 0), cfg.hidden)
        self.decoder = nn.GRU(cfg.hidden, cfg.hidden, cfg.layers, batch_first=True, dropout=between)
        self.head = nn.Linear(cfg.hidden, jc)
        # zero velocities at init: training starts from the zero-velocity baseline
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)
        self.drop = nn.Dropout(cfg.dropout)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        n, t = obs.shape[0], obs.shape[1]
        last = last_observed(obs, mask)                                    # (N, J, C)
        anchor = last.reshape(n, 1, -1)
        x = fill_unobserved(obs, mask, last).reshape(n, t, -1)
        if self.offset_inputs:
            x = torch.cat([x, x - anchor], dim=-1)
        x = torch.cat([x, mask.to(obs.dtype)], dim=-1)
        _, h = self.encoder(self.drop(self.embed_obs(x)))                  # h (layers, N, H)
        anchor = anchor.squeeze(1)
        pose = anchor
        outs: List[torch.Tensor] = []
        for k in range(self.pred_frames):
            inp = torch.cat([pose, pose - anchor], dim=-1) if self.offset_inputs else pose
            if self.use_emotion:
                inp = torch.cat([inp, emotion.to(obs.dtype)], dim=-1)
            y, h = self.decoder(self.drop(self.embed_pose(inp)).unsqueeze(1), h)
            pose = pose + self.head(y.squeeze(1))
            outs.append(pose)
        return torch.stack(outs, dim=1).reshape(n, self.pred_frames, self.joints, self.channels)


# ------------------------------------------------------------------------------------- DCT-MLP


@dataclass
class DCTMLPConfig:
    joints: int = 16
    channels: int = 3
    obs_frames: int = 30
    pred_frames: int = 30
    dim: int = 64                     # spatial width inside the blocks (input features: J*C + J)
    blocks: int = 4
    norm: str = "layernorm"           # "layernorm" (over the spatial features, as siMLPe) | "none"
    spatial_fc: bool = False          # also a spatial FC in every block (siMLPe's default: temporal only)

    def __post_init__(self):
        _check_sizes(self.joints, self.channels, self.obs_frames, self.pred_frames)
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


class DCTMLP(nn.Module):
    """siMLPe-style forecaster. The observed frames are padded with the last observed pose repeated
    T_pred times (T = T_obs + T_pred, as in LTD), so the future is read off a length-preserving
    network: DCT along time (an orthonormal (T, T) buffer), a spatial FC in, ``blocks`` residual
    temporal-FC blocks, a spatial FC out, inverse DCT; the last T_pred frames are offsets added to
    the last observed pose. The output FC starts at zero (the zero-velocity baseline). The mask is
    an input feature (padded frames count as unobserved); ``emotion`` is ignored."""

    def __init__(self, cfg: DCTMLPConfig):
        super().__init__()
        self.cfg = cfg
        jc = cfg.joints * cfg.channels
        self.joints, self.channels = cfg.joints, cfg.channels
        self.obs_frames, self.pred_frames = cfg.obs_frames, cfg.pred_frames
        frames = cfg.obs_frames + cfg.pred_frames
        self.register_buffer("dct", dct_matrix(frames), persistent=False)
        self.fc_in = nn.Linear(jc + cfg.joints, cfg.dim)
        self.blocks = nn.ModuleList([MLPBlock(frames, cfg.dim, cfg.norm, cfg.spatial_fc)
                                     for _ in range(cfg.blocks)])
        self.fc_out = nn.Linear(cfg.dim, jc)
        nn.init.zeros_(self.fc_out.weight)
        nn.init.zeros_(self.fc_out.bias)

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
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
