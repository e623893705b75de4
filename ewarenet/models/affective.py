"""``affective``: the gait-affect literature's posture and movement features into a small MLP.

gaits -> ``ewarenet.models.affect.gait_features`` (STEP's and Randhavane et al.'s features, scale-free,
plus the facing direction for the view group) -> standardisation -> MLP (``hidden``: widths of its
hidden layers; ``[]`` is multinomial logistic regression) -> 16 logits, 4 x emotion + view group.
Trained by gradient descent through EmotionTask like the ECN.

Standardisation uses running statistics of the training data, kept as buffers so the checkpoint
and ``ecn.pt`` carry them: in training mode every batch's features are added to exact running
sums (count, sum, sum of squares, float64) before it is standardised with them, so after the first
epoch the mean and standard deviation are those of every training view seen, i.e. the training
split (with its angle jitter). Unlike batch norm the statistics do not depend on the batch and
train and eval standardise alike; evaluation never updates them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List

import torch
from torch import nn

from ewarenet.models.affect import NUM_FEATURES, gait_features
from ewarenet.models.embedding import NUM_VIEW_GROUPS
from ewarenet.models.emotion_registry import EmotionInput, EmotionModel, register_emotion_model
from ewarenet.data.skeleton import NUM_EMOTIONS


@dataclass
class AffectiveConfig(EmotionInput):
    fps: float = 30.0                # frame rate of the gaits: speeds, accelerations, cadence
    hidden: List[int] = field(default_factory=lambda: [64])    # [] = logistic regression
    dropout: float = 0.1

    def __post_init__(self):
        super().__post_init__()
        self.hidden = [int(h) for h in self.hidden]
        if self.fps <= 0 or any(h < 1 for h in self.hidden) or not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"fps must be > 0, hidden widths >= 1 and dropout in [0, 1); got fps={self.fps}, "
                             f"hidden={self.hidden}, dropout={self.dropout}")


class RunningStandardize(nn.Module):
    """``(N, F)`` -> ``(x - mean) / std`` with mean and std of all the training inputs seen so far."""

    def __init__(self, features: int, eps: float = 1e-6):
        super().__init__()
        self.eps = eps
        self.register_buffer("count", torch.zeros((), dtype=torch.float64))
        self.register_buffer("total", torch.zeros(features, dtype=torch.float64))
        self.register_buffer("squares", torch.zeros(features, dtype=torch.float64))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.training:
            with torch.no_grad():
                xd = x.detach().double()
                self.count += float(x.size(0))
                self.total += xd.sum(0)
                self.squares += (xd * xd).sum(0)
        n = self.count.clamp(min=1.0)
        mean = self.total / n
        var = (self.squares / n - mean * mean).clamp(min=0.0)
        std = torch.where(self.count > 0, var.sqrt(), torch.ones_like(var))
        return (x - mean.float()) / (std.float() + self.eps)


@register_emotion_model("affective", config=AffectiveConfig)
class AffectiveNet(EmotionModel):
    """Raw gaits ``(N, T, 16, C)`` -> 16 logits from the affective features."""

    def __init__(self, cfg: AffectiveConfig):
        super().__init__(cfg)                # no gait image
        self.fps = float(cfg.fps)
        self.standardize = RunningStandardize(NUM_FEATURES)
        layers: List[nn.Module] = []
        width = NUM_FEATURES
        for h in cfg.hidden:
            layers += [nn.Linear(width, h), nn.ReLU(), nn.Dropout(cfg.dropout)]
            width = h
        layers.append(nn.Linear(width, NUM_EMOTIONS * NUM_VIEW_GROUPS))
        self.mlp = nn.Sequential(*layers)

    def features(self, gaits: torch.Tensor) -> torch.Tensor:
        return gait_features(gaits, self.gait_length, self.center_root, self.fps)

    def forward(self, gaits: torch.Tensor) -> torch.Tensor:
        return self.mlp(self.standardize(self.features(gaits)))
