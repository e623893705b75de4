"""The trained actor as TorchScript (``policy.pt``) with its manifest (``policy.json``), and a
loader that runs it with torch alone (no stable-baselines3).

What is exported is what ``PPO.predict(obs, deterministic=True)`` computes: SB3's observation
preprocessing for our spaces (Box and MultiBinary: a cast to float; no image scaling, the policy
is built with ``normalize_images=False``), the actor's features extractor, the policy half of the
MLP extractor, the action net (the Gaussian's mean) and the clip to the action space [-1, 1]^2.
The module takes the observation's tensors positionally, in the manifest's ``observation_keys``
order (sorted keys, the order SB3's Dict space holds), each batched ``(B, *shape)``; it returns
``(B, 2)``. The action is still the policy's [-1, 1]^2: the manifest's ``action_mapping`` says how
the environment turned it into ``(v, w)``, and the planner (``planner.py``) applies it.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
from torch import nn

from ewarenet.contract.integrity import record, verify

MANIFEST = "policy.json"
FORMAT = 1
# what export_policy writes (its own keys and the training's ``extra``): another key is refused
MANIFEST_KEYS = {"artifact", "format", "observation_keys", "observation", "action", "policy", "action_mapping",
                 "total_timesteps", "wall_s", "hardware", "seed", "n_envs", "observation_config", "slots",
                 "goal_tolerance", "stages", "final_stage", "curriculum", "world_overrides", "intent_artifact",
                 "gait_library", "intent_run", "body_fps", "window", "run_dir", "budget"}


class Actor(nn.Module):
    """``forward(*tensors)`` -> the deterministic action in [low, high]; tensors in ``keys`` order."""

    def __init__(self, policy, keys: list[str]):
        super().__init__()
        self.keys = list(keys)
        self.extractor = policy.pi_features_extractor
        self.policy_net = policy.mlp_extractor.policy_net
        self.action_net = policy.action_net
        space = policy.action_space
        self.register_buffer("low", torch.as_tensor(space.low, dtype=torch.float32))
        self.register_buffer("high", torch.as_tensor(space.high, dtype=torch.float32))

    def forward(self, *tensors: torch.Tensor) -> torch.Tensor:
        obs = {k: t.float() for k, t in zip(self.keys, tensors)}
        mean = self.action_net(self.policy_net(self.extractor(obs)))
        return torch.maximum(torch.minimum(mean, self.high), self.low)


def observation_spec(space) -> dict:
    """``{key: {"shape": [...], "dtype": ...}}`` of a gymnasium Dict space, keys sorted."""
    return {k: {"shape": list(s.shape), "dtype": str(np.dtype(s.dtype))} for k, s in sorted(space.spaces.items())}


def export_policy(model, out_dir: str | Path, extra: dict | None = None) -> Path:
    """Trace ``model``'s (an SB3 PPO with a Dict observation) actor into ``out_dir/policy.pt`` and
    write ``out_dir/policy.json`` (the observation keys and shapes, the action space, ``extra``:
    policy kind, action mapping, budget, wall time, seed, the intent artifact). Returns policy.pt."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec = observation_spec(model.observation_space)
    keys = list(spec)
    actor = Actor(model.policy, keys).eval()
    rng = np.random.default_rng(0)
    example = tuple(torch.as_tensor(_sample(model.observation_space[k], 2, rng)) for k in keys)
    with torch.no_grad():
        traced = torch.jit.trace(actor, example, check_trace=False)
    path = out / "policy.pt"
    traced.save(str(path))
    manifest = {"artifact": "navigation_policy", "format": FORMAT, "observation_keys": keys, "observation": spec,
                "action": {"shape": list(model.action_space.shape), "low": model.action_space.low.tolist(),
                           "high": model.action_space.high.tolist()},
                **(extra or {})}
    (out / MANIFEST).write_text(json.dumps(manifest, indent=2, default=str) + "\n")
    record(path)            # pinned in SHA256SUMS: ExportedPolicy loads only the file written here
    return path


def _sample(space, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` observations of ``space`` (finite, inside its bounds) for tracing and the parity test."""
    low = np.maximum(np.broadcast_to(getattr(space, "low", 0), space.shape), -10.0 if np.issubdtype(space.dtype, np.floating) else -1e6)
    high = np.minimum(np.broadcast_to(getattr(space, "high", 1), space.shape), 10.0 if np.issubdtype(space.dtype, np.floating) else 1e6)
    x = rng.uniform(low, high, (n, *space.shape))
    if not np.issubdtype(space.dtype, np.floating):
        x = np.round(x)
    return x.astype(space.dtype)


class ExportedPolicy:
    """``ExportedPolicy(path, sha256=None)``: ``policy.pt`` (loaded only if its SHA-256 is the one
    pinned by ``sha256`` or by the ``SHA256SUMS`` beside it) and its ``policy.json``; ``__call__(obs)``
    takes one observation dict (unbatched) or a batched one and returns the [-1, 1]^2 action(s) as numpy."""

    def __init__(self, path: str | Path, sha256: str | None = None):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"no policy file {self.path}")
        mpath = self.path.with_name(MANIFEST)
        if not mpath.is_file():
            raise FileNotFoundError(f"{self.path}: no {MANIFEST} beside it (export_policy writes both)")
        try:
            self.manifest = json.loads(mpath.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as ex:
            raise ValueError(f"{mpath}: not a JSON policy manifest ({type(ex).__name__}: "
                             f"{' '.join(str(ex).split())[:120]})") from None
        if not isinstance(self.manifest, dict):
            raise ValueError(f"{mpath}: the policy manifest must be a JSON object, got {type(self.manifest).__name__}")
        for key in ("observation_keys", "observation", "action", "policy"):
            if key not in self.manifest:
                raise ValueError(f"{mpath}: manifest lacks the key {key!r}")
        unknown = sorted(set(self.manifest) - MANIFEST_KEYS)
        if unknown:
            raise ValueError(f"{mpath}: unknown manifest keys {unknown[:5]} (a policy.json of this project has "
                             f"{sorted(MANIFEST_KEYS)})")
        self.keys = self.manifest["observation_keys"]
        self.shapes = {k: tuple(self.manifest["observation"][k]["shape"]) for k in self.keys}
        # TorchScript runs code as it loads: only the file pinned by ``sha256`` or the SHA256SUMS beside it
        verify(self.path, sha256, what="a policy.pt")
        self.module = torch.jit.load(str(self.path), map_location="cpu").eval()

    def __call__(self, obs: dict) -> np.ndarray:
        missing = [k for k in self.keys if k not in obs]
        if missing:
            raise KeyError(f"{self.path}: observation lacks {missing} (the policy reads {self.keys})")
        first = np.asarray(obs[self.keys[0]])
        single = first.shape == self.shapes[self.keys[0]]
        tensors = []
        for k in self.keys:
            a = np.asarray(obs[k], dtype=np.float32)
            a = a[None] if single else a
            if a.shape[1:] != self.shapes[k]:
                raise ValueError(f"{self.path}: observation {k!r} has shape {list(a.shape[1:])}, "
                                 f"the policy was trained on {list(self.shapes[k])}")
            tensors.append(torch.from_numpy(np.ascontiguousarray(a)))
        with torch.no_grad():
            action = self.module(*tensors).numpy()
        low, high = (np.asarray(self.manifest["action"].get(k, v), float) for k, v in (("low", -1.0), ("high", 1.0)))
        if action.shape[1:] != tuple(self.manifest["action"].get("shape", action.shape[1:])) or \
                not np.isfinite(action).all() or (action < low).any() or (action > high).any():
            raise ValueError(f"{self.path}: the policy returned {action.tolist()[:4]}, not a finite action of shape "
                             f"{self.manifest['action'].get('shape')} in [{low.tolist()}, {high.tolist()}] "
                             "(its policy.json's action space); refusing to act on it")
        return action[0] if single else action
