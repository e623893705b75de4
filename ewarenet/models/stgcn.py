"""A spatial-temporal graph convolution classifier (ST-GCN, Yan et al. 2018; STEP's classifier family).

The graph is the canonical 16-joint skeleton (``ewarenet.data.skeleton.PARENTS``): one node per joint,
an edge per bone plus a self-loop. Its normalised adjacency ``D^-1 (A + I)`` (each joint averages
itself and its neighbours) is split into ``K`` partitions by ``partition``:

- ``spatial`` (ST-GCN's spatial configuration partitioning, the default, K = 3): for each joint
  ``i``, the joint itself (and, as in ST-GCN, any neighbour as far from the centre as ``i``; none
  in a tree), its *centripetal* neighbours (closer to the body centre than ``i``) and its
  *centrifugal* neighbours (farther). The centre is ``center`` (default the spine: of the 16
  joints, the nearest to the body's centre of gravity), distances are hops along bones.
- ``distance`` (K = 2): the joint itself, its neighbours at one hop.
- ``uniform`` (K = 1): the whole normalised adjacency.

The partitions sum to the normalised full graph. Each block multiplies them by a learnable edge
importance (ST-GCN's, initialised to one; ``edge_importance: false`` keeps it fixed at one).

A block is ST-GCN's: graph conv (a 1x1 conv to ``K x C_out`` channels, then each partition mixes
joints) -> BN, ReLU -> temporal conv (kernel ``temporal_kernel`` along time, stride ``strides[i]``)
-> BN, dropout -> + residual (none in the first block, 1x1 conv + BN where the shape changes) ->
ReLU. Then a global average over time and joints and a linear head to the 16 logits.

Input preprocessing happens inside the module, so training and ``ecn.pt`` share it:
the gait is brought to ``gait_length`` frames (``fit_length``: looped or centre-cropped), the root
optionally subtracted in every frame (``center_root``), and, with ``scale: bone``, divided by the
gait's mean bone length (over all bones and frames). That makes the logits invariant (to rounding) to
the body's size and the data's units (``f(c x) = f(x)`` for any ``c > 0``: metres, millimetres or
EWalk's ~0.75-scale retarget look alike), while leaving proportions, posture and motion, which
carry the emotion, untouched. The gait is *not* rotated to a canonical heading: the view group is
one of the 16 classes, so the heading must stay visible. ST-GCN's input batch norm over
``(joint, coordinate)`` follows.
"""
from dataclasses import asdict, dataclass, field
from typing import List

import numpy as np
import torch
from torch import nn

from ewarenet.models.embedding import NUM_VIEW_GROUPS, fit_length
from ewarenet.models.emotion_registry import EmotionInput, EmotionModel, register_emotion_model
from ewarenet.data.skeleton import BONES, JOINT_INDEX, NUM_EMOTIONS, NUM_JOINTS, PARENTS

PARTITIONS = ("spatial", "distance", "uniform")
SCALES = ("bone", "none")


@dataclass
class STGCNConfig(EmotionInput):
    channels: List[int] = field(default_factory=lambda: [16, 32, 32])   # one ST-GCN block per entry
    strides: List[int] = field(default_factory=lambda: [1, 2, 2])       # temporal stride of each block
    temporal_kernel: int = 9
    partition: str = "spatial"       # spatial | distance | uniform (see the module docstring)
    center: str = "spine"            # the joint the spatial partition measures distances from
    edge_importance: bool = True
    dropout: float = 0.0             # after each block's temporal conv, and before the head
    scale: str = "bone"              # bone: divide each gait by its mean bone length; none

    def __post_init__(self):
        super().__post_init__()
        self.channels = [int(c) for c in self.channels]
        self.strides = [int(s) for s in self.strides]
        if not self.channels or len(self.strides) != len(self.channels) or min(self.channels + self.strides) < 1:
            raise ValueError(f"channels and strides must be equally long lists of positive ints (one per block), "
                             f"got channels={self.channels}, strides={self.strides}")
        if self.temporal_kernel < 1 or self.temporal_kernel % 2 == 0:
            raise ValueError(f"temporal_kernel must be odd and positive (centred padding), got {self.temporal_kernel}")
        if self.partition not in PARTITIONS:
            raise ValueError(f"partition must be one of {PARTITIONS}, got {self.partition!r}")
        if self.center not in JOINT_INDEX:
            raise ValueError(f"center must be a canonical joint ({', '.join(JOINT_INDEX)}), got {self.center!r}")
        if self.scale not in SCALES:
            raise ValueError(f"scale must be one of {SCALES}, got {self.scale!r}")

    def to_dict(self) -> dict:
        return asdict(self)


def bone_links(parents=PARENTS) -> np.ndarray:
    """``(V, V)`` boolean: True where two joints share a bone (symmetric, no self-loops)."""
    v = len(parents)
    links = np.zeros((v, v), dtype=bool)
    for child, parent in enumerate(parents):
        if parent >= 0:
            links[child, parent] = links[parent, child] = True
    return links


def hop_distances(parents=PARENTS) -> np.ndarray:
    """``(V, V)`` number of bones between every two joints of the tree ``parents``."""
    v = len(parents)
    step = (bone_links(parents) | np.eye(v, dtype=bool)).astype(np.int64)
    hops = np.where(np.eye(v, dtype=bool), 0, -1)
    reached = np.eye(v, dtype=bool)
    for d in range(1, v):
        now = (reached.astype(np.int64) @ step) > 0
        hops[now & ~reached] = d
        reached = now
    return hops


def adjacency(partition: str = "spatial", center: str = "spine", parents=PARENTS) -> np.ndarray:
    """``(K, V, V)`` float32 partitions of the normalised adjacency ``D^-1 (A + I)``; entry ``[k, i, j]``
    is the weight of joint ``j`` in joint ``i``'s aggregate over partition ``k`` (rows of the sum
    over ``k`` sum to one). Partitions as in the module docstring."""
    v = len(parents)
    full = bone_links(parents) | np.eye(v, dtype=bool)
    norm = full / full.sum(1, keepdims=True)
    if partition == "uniform":
        parts = [full]
    elif partition == "distance":
        parts = [np.eye(v, dtype=bool), full & ~np.eye(v, dtype=bool)]
    elif partition == "spatial":
        to_center = hop_distances(parents)[JOINT_INDEX[center]]
        farther = to_center[None, :] - to_center[:, None]      # [i, j] > 0: j is farther out than i
        parts = [full & (farther == 0), full & (farther < 0), full & (farther > 0)]   # self, in, out
    else:
        raise ValueError(f"partition must be one of {PARTITIONS}, got {partition!r}")
    return np.stack([np.where(p, norm, 0.0) for p in parts]).astype(np.float32)


def mean_bone_length(gaits: torch.Tensor, child: torch.Tensor, parent: torch.Tensor) -> torch.Tensor:
    """``(N, T, V, C)`` -> ``(N, 1, 1, 1)``: each gait's bone length (bones ``child[b]``-``parent[b]``)
    averaged over bones and frames."""
    lengths = (gaits[:, :, child] - gaits[:, :, parent]).pow(2).sum(-1).sqrt()
    # a gait with every joint in one place (no body to measure) keeps its scale instead of dividing by 0
    return lengths.mean(dim=(1, 2)).clamp(min=1e-6).view(-1, 1, 1, 1)


class GraphConv(nn.Module):
    """ST-GCN's spatial graph conv: a 1x1 conv to ``K x C_out`` channels, then partition ``k`` mixes
    the joints of its ``C_out`` channels: ``(N, C_in, T, V) -> (N, C_out, T, V)``."""

    def __init__(self, c_in: int, c_out: int, partitions: int):
        super().__init__()
        self.partitions, self.c_out = partitions, c_out
        self.conv = nn.Conv2d(c_in, partitions * c_out, 1)

    def forward(self, x: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        n, _, t, v = x.shape
        k = self.partitions
        y = self.conv(x).view(n, k, self.c_out, t, v)
        # sum_k y_k A_k^T as one matmul over (partition, joint): on a CPU about twice as fast as einsum
        y = y.permute(0, 2, 3, 1, 4).reshape(n, self.c_out, t, k * v)
        return torch.matmul(y, a.transpose(1, 2).reshape(k * v, v))


class STGCNBlock(nn.Module):
    """Graph conv -> BN, ReLU -> temporal conv -> BN, dropout -> + residual -> ReLU, with the block's
    own edge importance (``(K, V, V)``, multiplied into the shared adjacency)."""

    def __init__(self, c_in: int, c_out: int, a: torch.Tensor, kernel: int, stride: int, dropout: float,
                 residual: bool, learn_importance: bool):
        super().__init__()
        self.gcn = GraphConv(c_in, c_out, a.shape[0])
        self.tcn = nn.Sequential(
            nn.BatchNorm2d(c_out), nn.ReLU(),
            nn.Conv2d(c_out, c_out, (kernel, 1), (stride, 1), ((kernel - 1) // 2, 0)),
            nn.BatchNorm2d(c_out), nn.Dropout(dropout))
        self.use_residual = residual
        if residual and (c_in != c_out or stride != 1):
            self.residual = nn.Sequential(nn.Conv2d(c_in, c_out, 1, (stride, 1)), nn.BatchNorm2d(c_out))
        else:
            self.residual = nn.Sequential()          # identity (unused without a residual)
        ones = torch.ones_like(a)
        if learn_importance:
            self.importance = nn.Parameter(ones)
        else:
            self.register_buffer("importance", ones)

    def forward(self, x: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        y = self.tcn(self.gcn(x, a * self.importance))
        if self.use_residual:
            y = y + self.residual(x)
        return torch.relu(y)


assert NUM_EMOTIONS * NUM_VIEW_GROUPS == 16


@register_emotion_model("stgcn", config=STGCNConfig)
class STGCN(EmotionModel):
    """Raw gaits ``(N, T, 16, C)`` -> 16 logits (class = 4 * emotion + view group); see the module docstring."""

    def __init__(self, cfg: STGCNConfig):
        super().__init__(cfg)        # no gait image
        self.bone_scale = cfg.scale == "bone"
        self.register_buffer("bone_child", torch.tensor([c for c, _ in BONES]), persistent=False)
        self.register_buffer("bone_parent", torch.tensor([p for _, p in BONES]), persistent=False)
        a = torch.from_numpy(adjacency(cfg.partition, cfg.center))
        self.register_buffer("adjacency", a)
        self.data_bn = nn.BatchNorm1d(NUM_JOINTS * self.in_channels)
        widths = [self.in_channels] + list(cfg.channels)
        self.blocks = nn.ModuleList([
            STGCNBlock(widths[i], widths[i + 1], a, cfg.temporal_kernel, cfg.strides[i], cfg.dropout,
                       residual=i > 0, learn_importance=cfg.edge_importance)
            for i in range(len(cfg.channels))])
        self.dropout = nn.Dropout(cfg.dropout)
        self.head = nn.Linear(widths[-1], NUM_EMOTIONS * NUM_VIEW_GROUPS)

    def normalise(self, gaits: torch.Tensor) -> torch.Tensor:
        """Fitted to ``gait_length``, optionally root-centred per frame and divided by the mean bone length."""
        g = fit_length(gaits.float(), self.gait_length)
        if self.center_root:
            g = g - g[:, :, :1, :]
        if self.bone_scale:
            g = g / mean_bone_length(g, self.bone_child, self.bone_parent)
        return g

    def forward(self, gaits: torch.Tensor) -> torch.Tensor:
        g = self.normalise(gaits)
        n, t, v, c = g.shape
        # ST-GCN's input norm: one BN channel per (joint, coordinate)
        x = self.data_bn(g.reshape(n, t, v * c).transpose(1, 2)).view(n, v, c, t).permute(0, 2, 3, 1)
        for block in self.blocks:
            x = block(x, self.adjacency)
        return self.head(self.dropout(x.mean(dim=(2, 3))))
