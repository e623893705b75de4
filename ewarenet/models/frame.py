"""The forecasting frame: one definition of the coordinates a forecaster sees and of their
normalisation, used by the training task and inside every exported artifact (TorchScript and ONNX).

Coordinates (``coords``), relative to an origin found in the observed window:

- ``global``: as the caller has them (no origin);
- ``last_frame``: minus the root where it was last observed - translation-invariant, but the
  trajectory over the window is kept (what a forecaster needs);
- ``root_relative``: minus the root in every frame where it is observed, else where it was last
  observed - pose only (the 2s-AGCN / mmaction2 preprocessing; root ADE / FDE become meaningless).
  The future is placed back at the last observed root.

Unobserved joints (mask False) are zeroed before anything else, so whatever they hold (NaN, fill
values) never reaches a network, which ignores them by the mask. The origin is found and
subtracted in the input's precision (float64 stays float64, anything else is float32); only the
relative coordinates are cast to float32 and normalised with the training split's per-joint
``mean`` / ``std``; ``decode`` adds the origin back in the input's precision.
"""
from __future__ import annotations

from typing import Tuple

import torch
from torch import nn

from ewarenet.models.masks import fill_unobserved, last_observed

COORDS = ("global", "last_frame", "root_relative")


def working_precision(gaits: torch.Tensor) -> torch.Tensor:
    """float64 input stays float64 (so a world origin can be subtracted exactly); anything else is float32."""
    return gaits if gaits.dtype == torch.float64 else gaits.float()


class ForecastFrame(nn.Module):
    """``coords`` + the normalisation buffers ``mean`` / ``std`` ``(J, C)`` (float32).

    ``encode(gaits, mask) -> (network input, origin)``, ``decode(network output, origin) -> future``;
    ``relative`` / ``future_relative`` give the frame's coordinates (training targets and metrics),
    ``normalise`` / ``denormalise`` the network's. Scriptable (every method is exported), ``forward`` is
    ``encode``."""

    def __init__(self, coords: str, mean: torch.Tensor, std: torch.Tensor):
        super().__init__()
        if coords not in COORDS:
            raise ValueError(f"coords must be one of {COORDS}, got {coords!r}")
        self.coords = coords
        self.register_buffer("mean", mean.detach().clone().float())
        self.register_buffer("std", std.detach().clone().float())

    @classmethod
    def identity(cls, coords: str, joints: int, channels: int) -> "ForecastFrame":
        """No normalisation yet (mean 0, std 1): the task's frame before the training statistics arrive."""
        return cls(coords, torch.zeros(joints, channels), torch.ones(joints, channels))

    @staticmethod
    def observed(gaits: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """The gaits in their working precision with unobserved joints zeroed."""
        g = working_precision(gaits)
        return torch.where(mask.unsqueeze(-1), g, torch.zeros_like(g))

    @staticmethod
    def last_root(g: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """The root where it was last observed, ``(N, 1, 1, C)``."""
        return last_observed(g[:, :, :1], mask[:, :, :1]).unsqueeze(1)

    @torch.jit.export
    def origins(self, g: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        """(origin subtracted from the observed gaits ``g``, origin added to the future), in ``g``'s precision."""
        last_root = self.last_root(g, mask)
        if self.coords == "last_frame":
            return last_root, last_root
        if self.coords == "root_relative":
            return torch.where(mask[:, :, :1].unsqueeze(-1), g[:, :, :1], last_root), last_root
        zero = torch.zeros_like(last_root)
        return zero, zero

    @torch.jit.export
    def relative(self, gaits: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        """Observed gaits -> (their frame coordinates, the future's origin), in the input's precision."""
        g = self.observed(gaits, mask)
        origin_in, origin_out = self.origins(g, mask)
        return g - origin_in, origin_out

    @torch.jit.export
    def future_relative(self, future: torch.Tensor, future_mask: torch.Tensor, origin: torch.Tensor) -> torch.Tensor:
        """A true future -> the frame's coordinates (training targets, metrics); ``origin`` from ``relative``.
        root_relative: each frame minus its own root where observed, else the last observed root."""
        f = working_precision(future)
        if self.coords == "root_relative":
            return f - torch.where(future_mask[:, :, :1].unsqueeze(-1), f[:, :, :1], origin)
        return f - origin

    @torch.jit.export
    def normalise(self, rel: torch.Tensor) -> torch.Tensor:
        return (rel.float() - self.mean) / self.std

    @torch.jit.export
    def denormalise(self, y: torch.Tensor) -> torch.Tensor:
        return y * self.std + self.mean

    @torch.jit.export
    def encode(self, gaits: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        """Observed gaits ``(N, T, J, C)`` + mask -> (normalised float32 network input, the future's origin)."""
        rel, origin = self.relative(gaits, mask)
        return self.normalise(rel), origin

    def forward(self, gaits: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        return self.encode(gaits, mask)

    @torch.jit.export
    def decode(self, y: torch.Tensor, origin: torch.Tensor) -> torch.Tensor:
        """Normalised network output -> the future in the caller's coordinates and precision."""
        return self.denormalise(y).to(origin.dtype) + origin

    @torch.jit.export
    def emotion_input(self, gaits: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """What the emotion network sees: the gaits relative to the last observed root (subtracted in the
        input's precision; the network is blind to a constant shift), unobserved joints filled with
        their last sighting, float32."""
        g = self.observed(gaits, mask)
        return fill_unobserved(g - self.last_root(g, mask), mask).float()
