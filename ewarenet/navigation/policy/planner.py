"""The trained PPO policy as a planner (method kind ``learned``: ``ppo_ewarenet``, ``ppo_crowdmove``).

``LearnedPolicy(path, policy, intent)`` loads ``policy.pt`` (``export.ExportedPolicy``: torch only)
and drives the benchmark's world as the training environment drove it: the world's observation
is turned into the policy's by the training wrapper's own function (``vec_env``), with the intent
model called on this world's visible pedestrians (one batch) for the ewarenet policy, and the
[-1, 1]^2 action mapped to ``(v, w)`` by the training wrapper's mapping (``actions``).
``path`` None: the newest ``<outputs>/navigation_policy/<policy>/**/export/policy.pt``. ``label``
(the table row's note) states the training budget from the manifest.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ewarenet.navigation.policy.export import ExportedPolicy

POLICIES = ("ewarenet", "crowdmove")


def latest_policy(policy: str, outputs: str | Path = "outputs") -> Path:
    """The newest ``<outputs>/navigation_policy/<policy>/**/export/policy.pt`` (by modification time)."""
    root = Path(outputs) / "navigation_policy" / policy
    found = sorted(root.glob("**/export/policy.pt"), key=lambda p: p.stat().st_mtime) if root.is_dir() else []
    if not found:
        raise FileNotFoundError(f"no {root}/**/export/policy.pt: run `python -m ewarenet.navigation.train_policy "
                                f"policy={policy}` first or pass overrides={{ppo_{policy}:{{path:<run>/export/policy.pt}}}}")
    return found[-1]


class LearnedPolicy:
    def __init__(self, path: str | Path | None = None, policy: str = "ewarenet", intent=None,
                 outputs: str | Path = "outputs"):
        if policy not in POLICIES:
            raise ValueError(f"learned planner: params.policy must be one of {POLICIES}, got {policy!r}")
        self.path = Path(path) if path else latest_policy(policy, outputs)
        self.net = ExportedPolicy(self.path)
        m = self.net.manifest
        if m["policy"] != policy:
            raise ValueError(f"{self.path}: a {m['policy']!r} policy, but the method asks for {policy!r} (params.policy)")
        if policy == "ewarenet" and intent is None:
            raise ValueError(f"{self.path}: the ewarenet policy reads intent.pt; give the benchmark an artifact")
        self.policy, self.intent = policy, intent
        steps, wall = m.get("total_timesteps"), m.get("wall_s")
        self.label = (f"PPO {'(EWareNet)' if policy == 'ewarenet' else '(CrowdMove)'}, {steps:,} training steps"
                      + (f", {wall / 60:.1f} min" if wall else "") + f", seed {m.get('seed')}")
        self.last: dict = {}

    def reset(self, env) -> None:
        from ewarenet.navigation.policy import observation

        self.scenario = env.unwrapped.scenario
        self.observer = observation.build              # stand-in; the training wrapper's function after the merge

    def act(self, observation: dict, info: dict) -> np.ndarray:
        from ewarenet.navigation.policy import actions

        obs = self.observer(observation, self.scenario)
        a = self.net(obs)
        self.last = {"action": a}
        return actions.to_world(a, self.scenario)
