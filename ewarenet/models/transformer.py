"""The emotion-gated transformer forecaster (the paper's Pedestrian Trajectory Forecasting Network).

Each observed pose (flattened joints x channels, plus its observation mask) is linearly embedded,
given a sinusoidal position, and encoded by a transformer encoder. The encoder output ("memory")
is **gated by emotion**: the 4 emotion probabilities are projected to the model width by a learned
linear map and multiply the memory element-wise, one gate per pedestrian, constant over all
predicted steps (the paper's "emotion probabilities ... multiplied element-wise with the encoder
outputs"; the paper does not say how a 4-vector meets a d_model-vector, so the projection is our
reading). The projection starts as the constant 1 (zero weight, unit bias), so an untrained gate is
the identity and ``gating="none"`` is exactly the plain Trajectory-Transformer-style model.
``gating="film"`` (opt-in, FiLM: Perez et al. 2018) adds a second projection, a shift, after the scale:
``memory * gate(e) + shift(e)``. Why: the layer-normed memory starts near zero-mean per channel, so
the scale's gradient (memory times the upstream gradient) largely averages out, and in the gate
check (``scripts/gate_check.py``, 10 epochs) the trained scale moved by 3-4 % between emotions; a
shift gets the upstream gradient itself (there the film gate moved by 5-6 % and leaned on emotion
about twice as much).

The decoder predicts every future pose as an **offset from the last observed pose** (the output
layer starts at zero, so an untrained model is the zero-velocity baseline; offsets keep the
target scale the same at every horizon). Two decodings:

- ``parallel`` (default): one query per future step (its position encoding plus the embedded last
  pose), all steps decoded at once. Training and inference run the same computation, so there is
  no teacher-forcing gap, and it is one decoder pass instead of T_pred.
- ``autoregressive``: step k reads the pose predicted at step k - 1 (causal self-attention).
  Training uses teacher forcing with scheduled sampling (a no-grad pass supplies the model's own
  predictions, mixed in with probability ``sampling_prob``); inference runs the encoder once and
  decodes step by step with cached keys and values, so each step costs one token, not a prefix.

Plain, scriptable ``nn.Module``s in the style of nanoGPT: pre-norm layers written out here.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import List, Optional, Tuple

import torch
import torch.nn.functional as F
from torch import nn

from ewarenet.models.masks import last_observed
from ewarenet.models.registry import ForecasterSizes, keep_sizes, register_forecaster


GATINGS = ("multiply", "film", "none")


@dataclass
class ForecasterConfig(ForecasterSizes):
    d_model: int = 128
    heads: int = 4
    enc_layers: int = 3
    dec_layers: int = 3
    ff: int = 256
    dropout: float = 0.1
    gating: str = "multiply"          # "multiply" (the paper) | "film" (scale and shift) | "none"
    decoding: str = "parallel"        # "parallel" | "autoregressive"
    sampling_prob: float = 0.5        # autoregressive training: share of own predictions fed back

    def __post_init__(self):
        super().__post_init__()
        if self.gating not in GATINGS:
            raise ValueError(f"gating must be one of {GATINGS}, got {self.gating!r}")
        if self.decoding not in ("parallel", "autoregressive"):
            raise ValueError(f"decoding must be 'parallel' or 'autoregressive', got {self.decoding!r}")
        if self.d_model % self.heads:
            raise ValueError(f"d_model {self.d_model} is not divisible by heads {self.heads}")

    def to_dict(self) -> dict:
        return asdict(self)


def sinusoid(n: int, d: int) -> torch.Tensor:
    pos = torch.arange(n, dtype=torch.float32)[:, None]
    div = torch.exp(torch.arange(0, d, 2, dtype=torch.float32) * (-math.log(10000.0) / d))
    pe = torch.zeros(n, d)
    pe[:, 0::2] = torch.sin(pos * div)
    pe[:, 1::2] = torch.cos(pos * div)[:, : d // 2]
    return pe


class Attention(nn.Module):
    def __init__(self, d: int, heads: int, dropout: float):
        super().__init__()
        self.heads, self.dropout = heads, dropout
        self.q = nn.Linear(d, d)
        self.kv = nn.Linear(d, 2 * d)
        self.out = nn.Linear(d, d)

    def split(self, x: torch.Tensor) -> torch.Tensor:
        n, t, d = x.shape
        return x.view(n, t, self.heads, d // self.heads).transpose(1, 2)

    def keys_values(self, x: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        k, v = self.kv(x).chunk(2, dim=-1)
        return self.split(k), self.split(v)

    def attend(self, x: torch.Tensor, k: torch.Tensor, v: torch.Tensor, causal: bool) -> torch.Tensor:
        q = self.split(self.q(x))
        if self.training or causal:
            p = self.dropout if self.training else 0.0
            y = F.scaled_dot_product_attention(q, k, v, dropout_p=p, is_causal=causal)
        else:
            # inference, no mask: softmax(q k^T / sqrt(d)) v as two batched matrix products. For these
            # short sequences (30 tokens, 16-wide heads) that is about 1.7x faster on a CPU than
            # scaled_dot_product_attention's flash kernel, and the same up to float rounding (~1e-6)
            n, h, t, dh = q.shape
            w = torch.matmul(q * (1.0 / math.sqrt(dh)), k.transpose(-2, -1)).softmax(-1)
            y = torch.matmul(w, v)
        n, h, t, dh = y.shape
        return self.out(y.transpose(1, 2).reshape(n, t, h * dh))

    def forward(self, x: torch.Tensor, context: torch.Tensor, causal: bool = False) -> torch.Tensor:
        k, v = self.keys_values(context)
        return self.attend(x, k, v, causal)


def feed_forward(d: int, ff: int, dropout: float) -> nn.Sequential:
    return nn.Sequential(nn.Linear(d, ff), nn.GELU(), nn.Linear(ff, d), nn.Dropout(dropout))


class EncoderLayer(nn.Module):
    def __init__(self, cfg: ForecasterConfig):
        super().__init__()
        d = cfg.d_model
        self.ln1, self.ln2 = nn.LayerNorm(d), nn.LayerNorm(d)
        self.attn = Attention(d, cfg.heads, cfg.dropout)
        self.ff = feed_forward(d, cfg.ff, cfg.dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.ln1(x)
        x = x + self.attn(h, h)
        return x + self.ff(self.ln2(x))


class DecoderLayer(nn.Module):
    def __init__(self, cfg: ForecasterConfig):
        super().__init__()
        d = cfg.d_model
        self.ln1, self.ln2, self.ln3 = nn.LayerNorm(d), nn.LayerNorm(d), nn.LayerNorm(d)
        self.self_attn = Attention(d, cfg.heads, cfg.dropout)
        self.cross_attn = Attention(d, cfg.heads, cfg.dropout)
        self.ff = feed_forward(d, cfg.ff, cfg.dropout)

    def forward(self, x: torch.Tensor, memory: torch.Tensor, causal: bool) -> torch.Tensor:
        h = self.ln1(x)
        x = x + self.self_attn(h, h, causal)
        x = x + self.cross_attn(self.ln2(x), memory)
        return x + self.ff(self.ln3(x))

    def step(self, x: torch.Tensor, mem_k: torch.Tensor, mem_v: torch.Tensor,
             cache_k: Optional[torch.Tensor], cache_v: Optional[torch.Tensor]
             ) -> Tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """One new token ``x (N, 1, d)`` against this layer's cached keys/values."""
        h = self.ln1(x)
        k, v = self.self_attn.keys_values(h)
        if cache_k is not None and cache_v is not None:
            k = torch.cat([cache_k, k], dim=2)
            v = torch.cat([cache_v, v], dim=2)
        x = x + self.self_attn.attend(h, k, v, False)     # the new token sees every earlier one
        x = x + self.cross_attn.attend(self.ln2(x), mem_k, mem_v, False)
        return x + self.ff(self.ln3(x)), k, v


@register_forecaster("transformer", config=ForecasterConfig)
class EmotionForecaster(nn.Module):
    """``forward(obs (N, T_obs, J, C), mask (N, T_obs, J), emotion (N, 4), future=None) -> (N, T_pred, J, C)``,
    in whatever (normalised) coordinates ``obs`` is given."""

    def __init__(self, cfg: ForecasterConfig):
        super().__init__()
        keep_sizes(self, cfg)
        d, jc = cfg.d_model, cfg.joints * cfg.channels
        self.gated = cfg.gating != "none"
        self.autoregressive = cfg.decoding == "autoregressive"
        self.sampling_prob = float(cfg.sampling_prob)
        self.embed_obs = nn.Linear(jc + cfg.joints, d)
        self.embed_pose = nn.Linear(jc, d)
        self.register_buffer("pos_obs", sinusoid(cfg.obs_frames, d), persistent=False)
        self.register_buffer("pos_pred", sinusoid(cfg.pred_frames, d), persistent=False)
        self.encoder = nn.ModuleList([EncoderLayer(cfg) for _ in range(cfg.enc_layers)])
        self.decoder = nn.ModuleList([DecoderLayer(cfg) for _ in range(cfg.dec_layers)])
        self.ln_mem, self.ln_out = nn.LayerNorm(d), nn.LayerNorm(d)
        self.gate = nn.Linear(4, d)
        nn.init.zeros_(self.gate.weight)
        nn.init.ones_(self.gate.bias)
        self.head = nn.Linear(d, jc)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)
        self.drop = nn.Dropout(cfg.dropout)
        # film: an emotion-dependent shift after the scale (zero at init: an untrained film gate is the
        # identity too). Built last and only for film, so the other gatings keep their init bit for bit.
        self.shift = nn.ModuleList([nn.Linear(4, d)] if cfg.gating == "film" else [])
        for lin in self.shift:
            nn.init.zeros_(lin.weight)
            nn.init.zeros_(lin.bias)

    def encode(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        n, t = obs.shape[0], obs.shape[1]
        x = (obs * mask.unsqueeze(-1).to(obs.dtype)).reshape(n, t, -1)
        x = self.embed_obs(torch.cat([x, mask.to(obs.dtype)], dim=-1)) + self.pos_obs[:t]
        x = self.drop(x)
        for layer in self.encoder:
            x = layer(x)
        memory = self.ln_mem(x)
        if self.gated:
            memory = memory * self.gate(emotion).unsqueeze(1)
        for lin in self.shift:
            memory = memory + lin(emotion).unsqueeze(1)
        return memory

    def _decode_all(self, tokens: torch.Tensor, memory: torch.Tensor, causal: bool) -> torch.Tensor:
        x = tokens
        for layer in self.decoder:
            x = layer(x, memory, causal)
        return self.head(self.ln_out(x))

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor,
                future: Optional[torch.Tensor] = None) -> torch.Tensor:
        """``future`` (the teacher signal: the true future, same coordinates) enables teacher forcing
        when training an autoregressive model; it is ignored otherwise."""
        n = obs.shape[0]
        last = last_observed(obs, mask).reshape(n, 1, -1)         # (N, 1, J*C): each joint's latest sighting
        memory = self.encode(obs, mask, emotion)
        if not self.autoregressive:
            queries = self.embed_pose(last) + self.pos_pred.unsqueeze(0)
            offsets = self._decode_all(self.drop(queries), memory, False)
        elif future is not None and self.training:
            offsets = self._teacher_forced(last, future.reshape(n, self.pred_frames, -1), memory)
        else:
            offsets = self._generate(last, memory)
        return (last + offsets).reshape(n, self.pred_frames, self.joints, self.channels)

    def _teacher_forced(self, last: torch.Tensor, future: torch.Tensor, memory: torch.Tensor) -> torch.Tensor:
        inputs = torch.cat([last, future[:, :-1]], dim=1)         # step k reads pose k - 1
        if self.sampling_prob > 0:
            with torch.no_grad():                                 # scheduled sampling: own predictions
                own = last + self._decode_all(self.embed_pose(inputs) + self.pos_pred, memory, True)
            use_own = torch.rand(inputs.shape[0], inputs.shape[1], 1, device=inputs.device) < self.sampling_prob
            use_own[:, 0] = False
            inputs = torch.where(use_own, torch.cat([last, own[:, :-1]], dim=1), inputs)
        return self._decode_all(self.drop(self.embed_pose(inputs) + self.pos_pred), memory, True)

    def _generate(self, last: torch.Tensor, memory: torch.Tensor) -> torch.Tensor:
        """Free-running decoding: encoder once, one token per step with cached keys/values."""
        mem_kv: List[Tuple[torch.Tensor, torch.Tensor]] = [layer.cross_attn.keys_values(memory)
                                                           for layer in self.decoder]
        cache_k: List[Optional[torch.Tensor]] = [None for _ in self.decoder]
        cache_v: List[Optional[torch.Tensor]] = [None for _ in self.decoder]
        pose = last
        outs: List[torch.Tensor] = []
        for k in range(self.pred_frames):
            x = self.embed_pose(pose) + self.pos_pred[k:k + 1]
            for i, layer in enumerate(self.decoder):
                x, ck, cv = layer.step(x, mem_kv[i][0], mem_kv[i][1], cache_k[i], cache_v[i])
                cache_k[i] = ck
                cache_v[i] = cv
            off = self.head(self.ln_out(x))
            outs.append(off)
            pose = last + off
        return torch.cat(outs, dim=1)

    def generate_reencoding(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        """The Trajectory Transformer's way, for the benchmark only: re-run the encoder and the whole
        decoder prefix at every step (no cache). Same result as ``forward`` in eval mode."""
        n = obs.shape[0]
        last = last_observed(obs, mask).reshape(n, 1, -1)
        inputs = last
        offsets = last
        for k in range(self.pred_frames):
            memory = self.encode(obs, mask, emotion)
            offsets = self._decode_all(self.embed_pose(inputs) + self.pos_pred[:k + 1], memory, True)
            inputs = torch.cat([last, last + offsets], dim=1)
        return (last + offsets).reshape(n, self.pred_frames, self.joints, self.channels)
