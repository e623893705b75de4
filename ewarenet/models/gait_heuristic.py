"""``gait_heuristic``: the baseline every learned emotion model must beat (as zero-velocity is for
forecasting). No gradient training: ``fit`` sets it from the training split once.

Emotion: a nearest class-centroid rule on a handful of scalar gait measures (``features``,
default: cadence, stride length, hand and foot speed, head inclination, trunk flexion, arm swing;
``ewarenet.models.affect``), each standardised by the training split's mean and standard deviation.
``fit`` stores those and one centroid per emotion (the mean standardised measures of its training
gaits). A gait's emotion probabilities are ``softmax(-|z - centroid|^2 / 2)`` (equal-variance
Gaussians, equal priors: no class is favoured for being frequent), mixed with ``smoothing`` of
uniform so that no probability is 0.

View group: from the facing direction alone, no learning. The heading ``a`` (``body_heading``'s
convention, the one ``ViewDataset`` rotates by) lies in group ``floor(a / 90)``
(``embedding.view_group``); probabilities ``softmax(kappa cos(a - centre_g))`` over the groups'
centres ``45 + 90 g`` degrees, whose largest is always ``a``'s own group.

Logits: ``log p(emotion) + log p(view)``, so the 16-way softmax (ecn.pt's) returns exactly these
probabilities, and summing it over either factor the other's.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import List

import torch
from torch import nn

from ewarenet.models.affect import HEADING, feature_index, gait_features
from ewarenet.models.embedding import DEGREES_PER_GROUP, NUM_VIEW_GROUPS
from ewarenet.models.emotion_registry import EmotionInput, EmotionModel, register_emotion_model
from ewarenet.data.skeleton import EMOTIONS, NUM_EMOTIONS

log = logging.getLogger(__name__)

MEASURES = ["cadence", "stride_length", "speed_left_hand", "speed_right_hand", "speed_left_foot",
            "speed_right_foot", "angle_head_vertical", "trunk_flexion", "arm_swing"]


@dataclass
class GaitHeuristicConfig(EmotionInput):
    fps: float = 30.0                # frame rate of the gaits: speeds and cadence
    features: List[str] = field(default_factory=lambda: list(MEASURES))
    smoothing: float = 0.01          # share of uniform mixed into the emotion probabilities
    kappa: float = 4.0               # sharpness of the view-group probabilities
    chunk: int = 1024                # gaits per feature batch in fit (memory only)

    def __post_init__(self):
        super().__post_init__()
        self.features = [str(f) for f in self.features]
        feature_index(self.features)        # unknown names fail here
        if not self.features or self.fps <= 0 or not 0.0 < self.smoothing < 1.0 or self.kappa <= 0 or self.chunk < 1:
            raise ValueError(f"gait_heuristic needs features, fps > 0, smoothing in (0, 1), kappa > 0, chunk >= 1; got "
                             f"{self.features}, {self.fps}, {self.smoothing}, {self.kappa}, {self.chunk}")


@register_emotion_model("gait_heuristic", config=GaitHeuristicConfig)
class GaitHeuristic(EmotionModel):
    """Raw gaits ``(N, T, 16, C)`` -> 16 logits: nearest emotion centroid x heading's view group."""

    fitted_from_data = True

    def __init__(self, cfg: GaitHeuristicConfig):
        super().__init__(cfg)                # no gait image
        self.fps = float(cfg.fps)
        self.smoothing, self.kappa, self.chunk = float(cfg.smoothing), float(cfg.kappa), int(cfg.chunk)
        self.feature_names = list(cfg.features)
        self.selected: List[int] = feature_index(cfg.features)
        self.heading: List[int] = list(HEADING)
        k = len(self.selected)
        self.register_buffer("mean", torch.zeros(k))
        self.register_buffer("std", torch.ones(k))
        self.register_buffer("centroids", torch.zeros(NUM_EMOTIONS, k))
        centres = torch.deg2rad((torch.arange(NUM_VIEW_GROUPS) + 0.5) * DEGREES_PER_GROUP)
        self.register_buffer("group_centres", torch.stack([centres.sin(), centres.cos()], -1))   # (4, 2)

    def _features(self, gaits: torch.Tensor) -> torch.Tensor:
        return gait_features(gaits, self.gait_length, self.center_root, self.fps)

    @torch.jit.unused
    def fit(self, gaits: torch.Tensor, targets: torch.Tensor) -> None:
        """Set mean, std and the emotion centroids from the training split (targets 4 x emotion + group)."""
        with torch.no_grad():
            feats = torch.cat([self._features(g)[:, self.selected] for g in gaits.split(self.chunk)])
            emotions = targets.to(feats.device) // NUM_VIEW_GROUPS
            missing = [EMOTIONS[e] for e in range(NUM_EMOTIONS) if not bool((emotions == e).any())]
            if missing:
                raise ValueError(f"gait_heuristic.fit: the training split has no gait of emotion(s) {missing}; "
                                 "a centroid needs at least one")
            mean, std = feats.mean(0), feats.std(0, unbiased=False)
            std = torch.where(std > 1e-8, std, torch.ones_like(std))    # a constant measure carries no vote
            z = (feats - mean) / std
            self.mean.copy_(mean)
            self.std.copy_(std)
            self.centroids.copy_(torch.stack([z[emotions == e].mean(0) for e in range(NUM_EMOTIONS)]))
        log.info("gait_heuristic: fitted on %d gaits; centroids (standardised %s):\n%s", len(feats),
                 ", ".join(self.feature_names), self.centroids.cpu().numpy().round(2))

    def forward(self, gaits: torch.Tensor) -> torch.Tensor:
        f = self._features(gaits)
        z = (f[:, self.selected] - self.mean) / self.std
        d2 = (z[:, None, :] - self.centroids[None]).pow(2).sum(-1)          # (N, emotions)
        p_emotion = (1.0 - self.smoothing) * torch.softmax(-0.5 * d2, -1) + self.smoothing / 4.0
        # cos(a - centre_g) = sin a sin c_g + cos a cos c_g
        view_logits = self.kappa * f[:, self.heading] @ self.group_centres.t()
        log_view = torch.log_softmax(view_logits, -1)
        return (p_emotion.log()[:, :, None] + log_view[:, None, :]).reshape(-1, 16)


assert NUM_EMOTIONS == 4 and NUM_VIEW_GROUPS == 4 and math.isclose(DEGREES_PER_GROUP, 90.0)  # literals in forward
