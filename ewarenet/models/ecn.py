"""The Emotion Context Network: ProxEmo's grouped-convolution classifier over gait images.

Layer list (ProxEmo's, with per-group widths ``channels = (c0, c1, c2)`` and ``g`` view groups):

    conv 3->c0, relu, conv c0->g*c0, relu, maxpool(3, 2),
    grouped conv g*c0->g*c0, relu, maxpool, batchnorm, dropout,
    grouped conv g*c0->g*c1, relu, maxpool, grouped conv g*c1->g*c1, relu, maxpool, batchnorm, dropout,
    grouped conv g*c1->g*c2, relu, head -> 16 logits (4 emotions x 4 view groups)

(each "relu, maxpool" is computed as "maxpool, relu", the same values; see ``ECN.__init__``).

At ``channels=(32, 64, 16)``, 244 x 244 and ``head="proxemo"`` this is ProxEmo's network with its
334,849 parameters: the head is a 3x3 stride-2 conv to one channel whose 4 x 4 map *is* the 16
logits. Two deliberate differences: no ReLU on the logits (ProxEmo's would make every logit >= 0,
which cross-entropy cannot train properly), and the input image is scaled by ``input_scale``
(1/255 by default, a fixed affine with no parameters) so Adam sees unit-range inputs.

For CPU-sized images the proxemo head degenerates (its map is no longer 4 x 4), so
``head="pooled"`` uses a 1x1 conv to 16 channels and a global average: size-independent.
``padding=1`` keeps small images from shrinking to nothing through the unpadded 3x3 convs.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import List, Tuple

import torch
import torch.nn.functional as F
from torch import nn

from ewarenet.models.embedding import NUM_VIEW_GROUPS, gait_to_image, resize_matrix
from ewarenet.models.emotion_registry import EmotionInput, EmotionModel, register_emotion_model
from ewarenet.data.skeleton import NUM_EMOTIONS, NUM_JOINTS


@dataclass
class ECNConfig(EmotionInput):
    image_size: List[int] = field(default_factory=lambda: [244, 244])   # H (time), W (joints)
    channels: List[int] = field(default_factory=lambda: [32, 64, 16])
    groups: int = NUM_VIEW_GROUPS
    dropout: float = 0.2
    padding: int = 0
    head: str = "proxemo"            # "proxemo" (ProxEmo's conv head) or "pooled" (any size)
    input_scale: float = 1.0 / 255.0

    def __post_init__(self):
        super().__post_init__()
        self.image_size = [int(s) for s in (self.image_size if isinstance(self.image_size, (list, tuple))
                                            else [self.image_size, self.image_size])]
        self.channels = [int(c) for c in self.channels]
        if len(self.channels) != 3:
            raise ValueError(f"channels must be three per-group widths (c0, c1, c2), got {self.channels}")
        if self.head not in ("proxemo", "pooled"):
            raise ValueError(f"head must be 'proxemo' or 'pooled', got {self.head!r}")
        final = [feature_map_size(s, self.padding) for s in self.image_size]
        if min(final) < (3 if self.head == "proxemo" else 1):
            raise ValueError(f"image_size {self.image_size} with padding {self.padding} leaves a {final} feature map "
                             "after the four max-pools; use a larger image or padding=1")

    def to_dict(self) -> dict:
        return asdict(self)


def feature_map_size(size: int, padding: int) -> int:
    """Side of the feature map entering the head, for an input side ``size``."""
    def conv(s: int) -> int:
        return s + 2 * padding - 2

    def pool(s: int) -> int:
        return (s - 3) // 2 + 1 if s >= 3 else 0

    s = pool(conv(conv(size)))
    s = pool(conv(s))
    s = pool(conv(s))
    s = pool(conv(s))
    return conv(s)


assert NUM_EMOTIONS == 4 and NUM_VIEW_GROUPS == 4  # split_probabilities hard-codes the 4 x 4 layout


class ECN(nn.Module):
    """Gait image ``(N, 3, H=time, W=joints)`` -> 16 logits, class = 4 * emotion + view group."""

    def __init__(self, cfg: ECNConfig):
        super().__init__()
        c0, c1, c2 = cfg.channels
        g, p = cfg.groups, cfg.padding
        self.input_scale = float(cfg.input_scale)

        def conv(cin: int, cout: int, groups: int = 1) -> nn.Conv2d:
            return nn.Conv2d(cin, cout, 3, padding=p, groups=groups)

        pool = nn.MaxPool2d(3, 2)
        # ProxEmo's "relu, maxpool" pairs run as "maxpool, relu": the max commutes with the (monotone)
        # ReLU, so the values and the gradients are exactly the same, and the ReLU touches a map 4x
        # smaller. The modules keep their indices (neither has parameters): checkpoints are unchanged.
        self.features = nn.Sequential(
            conv(cfg.in_channels, c0), nn.ReLU(), conv(c0, g * c0), pool, nn.ReLU(),
            conv(g * c0, g * c0, g), pool, nn.ReLU(), nn.BatchNorm2d(g * c0), nn.Dropout(cfg.dropout),
            conv(g * c0, g * c1, g), pool, nn.ReLU(),
            conv(g * c1, g * c1, g), pool, nn.ReLU(), nn.BatchNorm2d(g * c1), nn.Dropout(cfg.dropout),
            conv(g * c1, g * c2, g), nn.ReLU(),
        )
        n_out = NUM_EMOTIONS * g
        if cfg.head == "proxemo":
            self.head = nn.Sequential(nn.Conv2d(g * c2, 1, 3, stride=2), nn.AdaptiveAvgPool2d((NUM_EMOTIONS, g)),
                                      nn.Flatten())
        else:
            self.head = nn.Sequential(nn.Conv2d(g * c2, n_out, 1), nn.AdaptiveAvgPool2d(1), nn.Flatten())

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        # ProxEmo convolves a joints x time image: transpose our rows-time layout to match it
        x = images.transpose(-1, -2) * self.input_scale
        if not self.training:
            # channels-last for inference: oneDNN's CPU convolutions and max-pools on these
            # few-channel maps run several times faster in that layout than in NCHW
            # (benchmarks/bench_intent_stages.py); the same values up to float rounding (~1e-6). Training
            # keeps NCHW, so trained weights stay bit for bit those of earlier runs.
            x = x.contiguous(memory_format=torch.channels_last)
        return self.head(self.features(x))


@register_emotion_model("ecn", config=ECNConfig)
class EmotionNet(EmotionModel):
    """Raw gaits ``(N, T, 16, 3)`` -> 16 logits: the embedding and the ECN in one module, so the
    exported model and training see exactly the same input (``ecn_cpu`` and ``ecn_paper``)."""

    def __init__(self, cfg: ECNConfig):
        super().__init__(cfg, image_size=cfg.image_size)
        self.ecn = ECN(cfg)
        # the embedding's resize matrices, made once (the gait is always gait_length x 16 there);
        # not in the state dict, so checkpoints are unchanged
        self.register_buffer("rows", resize_matrix(self.gait_length, self.image_size[0]), persistent=False)
        self.register_buffer("cols", resize_matrix(NUM_JOINTS, self.image_size[1]), persistent=False)

    def embed(self, gaits: torch.Tensor) -> torch.Tensor:
        return gait_to_image(gaits, self.image_size, self.gait_length, self.center_root, self.rows, self.cols)

    def forward(self, gaits: torch.Tensor) -> torch.Tensor:
        return self.ecn(self.embed(gaits))


def split_probabilities(logits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
    """16 logits -> (emotion probabilities (N, 4), view-group probabilities (N, 4)), each the
    16-way softmax summed over the other factor."""
    # literals, not the module constants: TorchScript cannot close over globals
    p = F.softmax(logits, dim=-1).view(-1, 4, 4)   # (N, emotion, view group)
    return p.sum(2), p.sum(1)
