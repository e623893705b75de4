"""The artifacts' modules: pure-tensor cores and the checking wrappers that ``ecn.pt``, ``intent.pt``
and ``forecaster.pt`` are scripted from.

Each artifact is a checking wrapper (``EmotionArtifact``, ``IntentArtifact``, ``ForecasterArtifact``:
shapes, NaN, precision, a non-finite result raise a readable error) around a pure-tensor core
(``EmotionCore``, ``IntentCore``, ``ForecasterCore``); the ``.onnx`` twins (``ewarenet.export.onnx``)
hold the same cores, their checks done by the consumer's loader. Every module here is built from
plain ``nn.Module``s and tensors (a trained network, its normalisation statistics), never from a
LightningModule.
"""
from __future__ import annotations

from typing import Optional, Tuple

import torch
from torch import nn

from ewarenet.models.ecn import split_probabilities
from ewarenet.models.frame import ForecastFrame, working_precision


# float spacing at 1.0: a coordinate x is resolved to about |x| * eps
EPS_FLOAT32 = torch.finfo(torch.float32).eps
EPS_FLOAT64 = torch.finfo(torch.float64).eps
# the coarsest input spacing intent.pt / forecaster.pt accept, as a share of the spread of the
# coordinates the forecaster was trained on (the mean of the normalisation's position_std)
RESOLUTION_SHARE = 0.01


def spacing(x: torch.Tensor) -> float:
    """Float spacing of the largest coordinate in ``x`` in its own dtype (float32 or float64)."""
    # literals: TorchScript can neither call torch.finfo nor close over globals (EPS_FLOAT64, EPS_FLOAT32)
    eps = 2.220446049250313e-16 if x.dtype == torch.float64 else 1.1920928955078125e-07
    return float(x.abs().amax()) * eps


class EmotionCore(nn.Module):
    """The emotion artifact's pure-tensor computation (no checks: what ``ecn.onnx`` holds): gaits
    ``(N, T, 16, C)`` -> (emotion probabilities, view-group probabilities). Each gait is first moved
    to its first frame's root in the input's precision (the embedding's per-sample min-max makes the
    network blind to a constant shift), so world coordinates far from the origin keep their detail
    when the network casts to float32."""

    def __init__(self, net: nn.Module):
        super().__init__()
        self.net = net

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        g = working_precision(gaits)
        return split_probabilities(self.net((g - g[:, :1, :1]).float()))


class EmotionArtifact(nn.Module):
    """``ecn.pt``: raw gaits ``(N, T, 16, C)`` -> (emotion probabilities ``(N, 4)``, view-group
    probabilities ``(N, 4)``); float32 or float64 input (see ``EmotionCore``).

    Validates its input and raises a readable RuntimeError instead of failing deep inside a conv."""

    def __init__(self, net: nn.Module):
        super().__init__()
        self.core = EmotionCore(net)
        self.channels = net.in_channels

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        if gaits.dim() != 4 or gaits.size(2) != 16 or gaits.size(3) != self.channels:
            raise RuntimeError("ecn.pt expects gaits of shape (N, T, 16, " + str(self.channels)
                               + ") (16 canonical joints), got " + str(list(gaits.shape)))
        if gaits.size(0) < 1 or gaits.size(1) < 1:
            raise RuntimeError("ecn.pt needs at least one gait of at least one frame, got " + str(list(gaits.shape)))
        if not bool(torch.isfinite(gaits).all()):
            raise RuntimeError("ecn.pt: gaits contain NaN or inf coordinates; fill or drop unobserved joints first")
        emotion, view = self.core(gaits)
        if not bool(torch.isfinite(emotion).all()) or not bool(torch.isfinite(view).all()):
            raise RuntimeError("ecn.pt produced NaN or inf probabilities: coordinates too large for float32 "
                               "(largest " + str(float(gaits.abs().amax())) + "); use metres or pixels")
        return emotion, view



class IntentCore(nn.Module):
    """The intent artifact's pure-tensor computation (no checks: what ``intent.onnx`` and
    ``forecaster.onnx`` hold; ``intent.pt`` and ``forecaster.pt`` wrap it in their checks).

    ``forward(gaits, mask) -> (emotion, view, future)``; ``forecast(gaits, mask, emotion) -> future``.
    The forecaster's coordinate frame and normalisation are ``frame`` (``ewarenet.models.frame``, as in
    training): the origin is found, subtracted and added back in the input's precision; the
    networks see float32 coordinates relative to it. The emotion network (any module mapping gaits to
    (emotion, view) probabilities) sees the gaits relative to the last observed root."""

    def __init__(self, forecaster: nn.Module, frame: ForecastFrame, emotion_net: nn.Module | None):
        super().__init__()
        self.forecaster, self.frame = forecaster, frame
        self.has_ecn = emotion_net is not None
        self.emotion_net = emotion_net if self.has_ecn else NoEmotion()

    def forecast(self, gaits: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        x, origin = self.frame.encode(gaits, mask)
        return self.frame.decode(self.forecaster(x, mask, emotion), origin)

    def forward(self, gaits: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        emotion, view = self.emotion_net(self.frame.emotion_input(gaits, mask))
        return emotion, view, self.forecast(gaits, mask, emotion)


class ForecasterCore(nn.Module):
    """``forecaster.onnx``'s computation: (gaits, mask, emotion) -> future (an IntentCore without its ECN)."""

    def __init__(self, intent: IntentCore):
        super().__init__()
        self.intent = intent

    def forward(self, gaits: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        return self.intent.forecast(gaits, mask, emotion)


class IntentArtifact(nn.Module):
    """``intent.pt``: observed gaits ``(N, T_obs, 16, C)`` (+ optional mask ``(N, T_obs, 16)``) ->
    (emotion probabilities ``(N, 4)``, view-group probabilities ``(N, 4)``, future gaits
    ``(N, T_pred, 16, C)``), in the coordinates the gaits were given in.

    Inside (``core``, an ``IntentCore``): the emotion network (``ecn.pt``'s, or any module mapping
    gaits to (emotion, view) probabilities) when there is one for these coordinates, the
    forecaster's coordinate frame with its normalisation (``ewarenet.models.frame``, as in training) and
    the forecaster. Without an emotion network (``emotion_net=None``, e.g. 2D data) emotion and view
    are uniform and the forecaster gets a uniform emotion.

    Precision: float64 gaits give a float64 future, any other dtype a float32 one. The origin of the
    forecaster's frame (the last observed root) is found and subtracted in the input's precision and
    added back to the future in it; only the relative coordinates are cast to float32 for the
    networks, so a walker 10^6 m from the world origin is forecast as well as one at the origin
    (pass float64 there: float32 itself resolves 10^6 m only to 6 cm). Input whose float spacing is
    coarser than 1 % of the trained coordinates' spread (e.g. float32 beyond a few km, float64 near
    10^13 m), and a non-finite result, are errors, not silent garbage.
    """

    def __init__(self, forecaster: nn.Module, norm_mean: torch.Tensor, norm_std: torch.Tensor, *,
                 obs_frames: int, channels: int, coords: str, emotion_net: nn.Module | None):
        super().__init__()
        self.core = IntentCore(forecaster, ForecastFrame(coords, norm_mean, norm_std), emotion_net)
        self.resolution = RESOLUTION_SHARE * float(norm_std.float().mean())
        self.obs_frames, self.channels = int(obs_frames), int(channels)
        self.coords = coords
        self.has_ecn = emotion_net is not None

    def _check(self, gaits: torch.Tensor, mask: Optional[torch.Tensor]) -> torch.Tensor:
        if gaits.dim() != 4 or gaits.size(2) != 16 or gaits.size(3) != self.channels:
            raise RuntimeError("expected observed gaits of shape (N, T_obs, 16, " + str(self.channels) + "), got "
                               + str(list(gaits.shape)))
        if gaits.size(1) != self.obs_frames:
            raise RuntimeError("this model observes exactly T_obs = " + str(self.obs_frames) + " frames, got "
                               + str(gaits.size(1)) + "; pass the last " + str(self.obs_frames) + " frames")
        if gaits.size(0) < 1:
            raise RuntimeError("need at least one pedestrian")
        if mask is None:
            m = torch.ones(gaits.shape[:3], dtype=torch.bool, device=gaits.device)
            if not bool(torch.isfinite(gaits).all()):
                raise RuntimeError("gaits contain NaN or inf; pass a mask marking unobserved joints False")
        else:
            if list(mask.shape) != list(gaits.shape[:3]):
                raise RuntimeError("mask must have shape " + str(list(gaits.shape[:3])) + ", got " + str(list(mask.shape)))
            m = mask.to(torch.bool)
        finite = torch.isfinite(gaits).all(-1)
        if bool((m & ~finite).any()):
            raise RuntimeError("observed joints contain NaN or inf; mark unobserved joints False in the mask")
        if not bool(m.any(2).any(1).all()):
            raise RuntimeError("a pedestrian has no observed joint in any frame")
        if self.coords != "global" and not bool(m[:, :, 0].any(1).all()):
            raise RuntimeError("a pedestrian's root (joint 0) is unobserved in every frame; the forecaster's "
                               "coordinates are relative to it")
        g = ForecastFrame.observed(gaits, m)
        self._check_resolution(g, "the observed gaits", "subtract a local origin first" if gaits.dtype == torch.float64
                               else "pass float64 gaits (or subtract a local origin first)")
        if self.coords == "global":             # the network sees the coordinates themselves, in float32
            self._check_resolution(g.float(), "the coordinates the forecaster sees (coords=global: the input "
                                   "itself, in float32)", "subtract a local origin first")
        return m

    def _check_resolution(self, x: torch.Tensor, what: str, fix: str) -> None:
        """Refuse coordinates too large for their precision: past this they round to meaningless values."""
        step = spacing(x)
        if step > self.resolution:
            raise RuntimeError(what + " reach |x| = " + str(float(x.abs().amax())) + ", where "
                               + ("float64" if x.dtype == torch.float64 else "float32") + " resolves coordinates "
                               "only to " + str(step) + "; this model needs " + str(self.resolution)
                               + " (1 % of its training coordinates' spread): " + fix)

    @staticmethod
    def _check_future(future: torch.Tensor, gaits: torch.Tensor) -> torch.Tensor:
        if not bool(torch.isfinite(future).all()):
            raise RuntimeError("the forecaster produced NaN or inf (largest input coordinate "
                               + str(float(working_precision(gaits).abs().amax())) + "); check the input's units and scale")
        return future

    def forward(self, gaits: torch.Tensor, mask: Optional[torch.Tensor] = None
                ) -> Tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        m = self._check(gaits, mask)
        emotion, view, future = self.core(gaits, m)
        return emotion, view, self._check_future(future, gaits)


class ForecasterArtifact(nn.Module):
    """``forecaster.pt``: observed gaits + emotion probabilities (+ optional mask) -> future gaits."""

    def __init__(self, intent: IntentArtifact):
        super().__init__()
        self.intent = intent

    def forward(self, gaits: torch.Tensor, emotion: torch.Tensor, mask: Optional[torch.Tensor] = None) -> torch.Tensor:
        m = self.intent._check(gaits, mask)
        if emotion.dim() != 2 or emotion.size(0) != gaits.size(0) or emotion.size(1) != 4:
            raise RuntimeError("emotion must be (N, 4) probabilities in the manifest's order, got " + str(list(emotion.shape)))
        if not bool(torch.isfinite(emotion).all()) or bool((emotion < 0).any()) or \
                bool(((emotion.sum(1) - 1.0).abs() > 1e-3).any()):
            raise RuntimeError("emotion must hold probabilities: finite, >= 0, each row summing to 1")
        return self.intent._check_future(self.intent.core.forecast(gaits, m, emotion.float()), gaits)


class NoEmotion(nn.Module):
    """Stands in for the emotion network where there is none: uniform emotion and view."""

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        u = torch.full((gaits.size(0), 4), 0.25, device=gaits.device)
        return u, u
