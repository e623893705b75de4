"""The policy's networks as stable-baselines3 features extractors over the Dict observation
(``observation.py``); f_act, the action MLP with one 128-unit hidden layer, is SB3's
``net_arch=dict(pi=[128], vf=[128])`` on top (``policy_kwargs``).

- f_enc (the paper's lidar encoder, "two 1x1 convolutions, then FC 256"): the three
  scans as 3 channels over the beams, divided by the lidar's range, ``Conv1d(3, c0, 1)`` ReLU
  ``Conv1d(c0, c1, 1)`` ReLU, flattened, ``Linear(c1 * beams, 256)`` ReLU;
- f_traj (the paper: four 5x5 Conv-BN-ReLU-MaxPool blocks over a 244 x 244 gait image): one block
  ``Conv2d(k x k, padding k // 2) GroupNorm(1) ReLU MaxPool(2)`` per entry of ``traj_channels``, then
  flattened and ``Linear(., traj_features)`` ReLU, the same network for every pedestrian slot,
  averaged over the slots the mask marks (zeros where none). The paper's size is
  ``traj_channels=(16, 32, 64, 64), traj_kernel=5`` on 244 x 244 images; the CPU default is two
  3x3 blocks ``(8, 16)`` on 16 x 16 (fewer and smaller: the image holds 18 x 16 numbers);
- the CrowdMove baseline's own scan encoder (Long et al. 2018: 32 filters of 5 with stride 2, 32
  of 3 with stride 2, a 256-unit layer), not the paper's f_enc: ``Conv1d(3, 32, 5, stride 2, padding 1)``
  ReLU ``Conv1d(32, 32, 3, stride 2, padding 1)`` ReLU, flattened, ``Linear(32 x 128, 256)`` ReLU on 512
  beams (padding 1 as the public PyTorch re-implementations, so 512 beams give 128 positions);
- the low-dimensional inputs ``goal``, ``velocity``, ``position`` concatenated as they are.

Gait images stored as bytes (``ObservationConfig.image_dtype="uint8"``) are divided by 255 here
(SB3 leaves a 4-D box alone: it is no image space to it).

``EWareNetExtractor`` = [f_enc, f_traj, goal, velocity, position]; ``CrowdMoveExtractor`` =
[CrowdMove's scan encoder, goal, velocity, position].
"""
from __future__ import annotations

import gymnasium
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

LOW_DIM = ("goal", "velocity", "position")


class LidarEncoder(nn.Module):
    """f_enc: ``(B, 3, beams)`` ranges in metres -> ``(B, features)``."""

    def __init__(self, beams: int, max_range: float, channels=(32, 16), features: int = 256):
        super().__init__()
        c0, c1 = channels
        self.scale = 1.0 / float(max_range)
        self.net = nn.Sequential(nn.Conv1d(3, c0, 1), nn.ReLU(), nn.Conv1d(c0, c1, 1), nn.ReLU(), nn.Flatten(),
                                 nn.Linear(c1 * beams, features), nn.ReLU())

    def forward(self, scans: torch.Tensor) -> torch.Tensor:
        return self.net(scans * self.scale)


class CrowdMoveScanEncoder(nn.Module):
    """CrowdMove's scan encoder: ``(B, 3, beams)`` ranges in metres -> ``(B, features)``, two strided
    1D convolutions ``channels`` with ``kernels`` and ``strides`` (CrowdMove: 32 x 5 / 2, 32 x 3 / 2),
    then ``features`` units."""

    def __init__(self, beams: int, max_range: float, channels=(32, 32), kernels=(5, 3), strides=(2, 2),
                 features: int = 256):
        super().__init__()
        if not len(channels) == len(kernels) == len(strides):
            raise ValueError(f"CrowdMove's scan encoder: channels {list(channels)}, kernels {list(kernels)} and "
                             f"strides {list(strides)} need one entry per convolution")
        self.scale = 1.0 / float(max_range)
        layers, c_in, length = [], 3, int(beams)
        for c, k, s in zip(channels, kernels, strides):
            layers += [nn.Conv1d(c_in, int(c), int(k), stride=int(s), padding=1), nn.ReLU()]
            c_in, length = int(c), (length + 2 - int(k)) // int(s) + 1
        if length < 1:
            raise ValueError(f"CrowdMove's scan encoder: {beams} beams are too few for kernels {list(kernels)}")
        self.net = nn.Sequential(*layers, nn.Flatten(), nn.Linear(c_in * length, features), nn.ReLU())

    def forward(self, scans: torch.Tensor) -> torch.Tensor:
        return self.net(scans * self.scale)


class TrajectoryEncoder(nn.Module):
    """f_traj: ``(B, K, 3, H, W)`` gait images and ``(B, K)`` mask -> ``(B, features)``, the masked
    mean over the K slots of one shared image network.

    Conv-Norm-ReLU-MaxPool blocks with GroupNorm (one group: each image normalised on its own), not
    the paper's BatchNorm: the curriculum's first stages have no pedestrians, so every slot is an
    empty image, and BatchNorm's running variance learnt there (6e-45 in the quick run's 75k-step
    checkpoint) scales the first real gait images by 1 / sqrt(eps), about 300, when the crowd stage
    begins (that run's success fell from 72 % to 17 % there); a per-image norm keeps no running
    statistics to go stale."""

    def __init__(self, image_size, channels=(8, 16), kernel: int = 3, features: int = 64):
        super().__init__()
        layers, c_in = [], 3
        for c in channels:
            layers += [nn.Conv2d(c_in, c, kernel, padding=kernel // 2), nn.GroupNorm(1, c), nn.ReLU(), nn.MaxPool2d(2)]
            c_in = c
        h, w = (int(s) for s in image_size)
        if min(h, w) < 2 ** len(channels):
            raise ValueError(f"f_traj: {len(channels)} pooling blocks leave nothing of a {[h, w]} image "
                             f"(each halves it; give fewer traj_channels or a larger image_size)")
        self.conv = nn.Sequential(*layers, nn.Flatten())
        flat = c_in * (h >> len(channels)) * (w >> len(channels))     # floor-halved per block
        self.head = nn.Sequential(nn.Linear(flat, features), nn.ReLU())

    def forward(self, images: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        b, k = images.shape[:2]
        per = self.head(self.conv(images.reshape(b * k, *images.shape[2:]))).reshape(b, k, -1)
        weight = mask.unsqueeze(-1)
        return (per * weight).sum(1) / weight.sum(1).clamp(min=1.0)


def _low_dim_size(space: gymnasium.spaces.Dict) -> int:
    missing = [k for k in LOW_DIM if k not in space.spaces]
    if missing:
        raise ValueError(f"the observation space lacks {missing} (build the environment with make_vec_env)")
    return sum(space[k].shape[0] for k in LOW_DIM)


def _low_dim(obs: dict) -> torch.Tensor:
    return torch.cat([obs[k] for k in LOW_DIM], dim=1)


class CrowdMoveExtractor(BaseFeaturesExtractor):
    """[CrowdMove's scan encoder(scans), goal, velocity, position]."""

    def __init__(self, observation_space: gymnasium.spaces.Dict, lidar_channels=(32, 32), lidar_kernels=(5, 3),
                 lidar_strides=(2, 2), lidar_features: int = 256):
        scans = observation_space["scans"]
        super().__init__(observation_space, lidar_features + _low_dim_size(observation_space))
        self.f_enc = CrowdMoveScanEncoder(scans.shape[1], float(scans.high.max()), tuple(lidar_channels),
                                          tuple(lidar_kernels), tuple(lidar_strides), lidar_features)

    def forward(self, obs: dict) -> torch.Tensor:
        return torch.cat([self.f_enc(obs["scans"]), _low_dim(obs)], dim=1)


class EWareNetExtractor(BaseFeaturesExtractor):
    """[f_enc(scans), f_traj(gaits, gaits_mask), goal, velocity, position]."""

    def __init__(self, observation_space: gymnasium.spaces.Dict, lidar_channels=(32, 16), lidar_features: int = 256,
                 traj_channels=(8, 16), traj_kernel: int = 3, traj_features: int = 64):
        if "gaits" not in observation_space.spaces:
            raise ValueError("EWareNetExtractor needs 'gaits' in the observation (make_vec_env(policy='ewarenet'))")
        scans, gaits = observation_space["scans"], observation_space["gaits"]
        super().__init__(observation_space, lidar_features + traj_features + _low_dim_size(observation_space))
        self.f_enc = LidarEncoder(scans.shape[1], float(scans.high.max()), tuple(lidar_channels), lidar_features)
        self.f_traj = TrajectoryEncoder(gaits.shape[2:], tuple(traj_channels), int(traj_kernel), traj_features)
        # images stored as bytes (ObservationConfig.image_dtype="uint8") come in 0..255: scaled to [0, 1] here
        self.image_scale = 1.0 / 255.0 if gaits.dtype == np.uint8 else 1.0

    def forward(self, obs: dict) -> torch.Tensor:
        images = obs["gaits"] * self.image_scale
        return torch.cat([self.f_enc(obs["scans"]), self.f_traj(images, obs["gaits_mask"]), _low_dim(obs)], dim=1)


EXTRACTORS = {"ewarenet": EWareNetExtractor, "crowdmove": CrowdMoveExtractor}


def policy_kwargs(policy: str, hidden: int = 128, log_std_init: float | None = None, **sizes) -> dict:
    """SB3 ``policy_kwargs`` for ``policy`` ("ewarenet" | "crowdmove"): its extractor with ``sizes``
    (the extractor's keyword arguments), f_act's ``net_arch`` (one ``hidden``-unit layer for the
    actor and the critic each, ReLU), ``normalize_images=False`` (the images are in [0, 1] already);
    ``log_std_init`` the Gaussian's initial log standard deviation (None: SB3's 0, i.e. std 1 on
    the [-1, 1] actions)."""
    if policy not in EXTRACTORS:
        raise ValueError(f"unknown policy {policy!r} (one of {', '.join(EXTRACTORS)})")
    out = {"features_extractor_class": EXTRACTORS[policy], "features_extractor_kwargs": dict(sizes),
           "net_arch": {"pi": [int(hidden)], "vf": [int(hidden)]}, "activation_fn": nn.ReLU,
           "normalize_images": False}
    if log_std_init is not None:
        out["log_std_init"] = float(log_std_init)
    return out
