"""Training callbacks (stable-baselines3): the paper's curriculum and the reward terms' logging.

- ``CurriculumCallback(stages, threshold, window)``: trains on ``stages[0]`` (scenario names, e.g.
  ``policy_empty`` -> ``policy_obstacles`` -> ``policy_crowd``: empty world, static obstacles,
  pedestrians, as the paper) and moves every world to the next stage (``vec_env.set_scenario``,
  from each world's next episode on) once the success rate over the last ``window`` finished
  episodes of the stage (``info["outcome"] == "success"``) exceeds ``threshold``. Logs
  ``curriculum/stage`` and ``curriculum/success_rate`` (TensorBoard through SB3's logger) and
  prints each change. ``state_dict()`` / ``load_state_dict()`` carry the stage across a resume.
- ``RewardTermsCallback()``: per finished episode the sum of each reward term
  (``info["reward_terms"]``), logged as ``reward/goal``, ``reward/collision``, ``reward/turn``,
  ``reward/emotion`` (means over the episodes that ended since the last log), ``reward/comfort``
  where the optional comfort-space term is on, and ``reward/emotion_turns`` (pedestrians turned
  negative per episode).
"""
from __future__ import annotations

from collections import deque

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from ewarenet.navigation.policy.vec_env import set_scenario

TERMS = ("goal", "collision", "turn", "emotion", "comfort")     # comfort: only where switched on


class CurriculumCallback(BaseCallback):
    """See the module docstring; ``switch(vec_env, scenario)`` is the hook (default ``set_scenario``)."""

    def __init__(self, stages, threshold: float = 0.8, window: int = 50, switch=set_scenario, verbose: int = 1):
        super().__init__(verbose)
        self.stages = [s for s in stages] if not isinstance(stages, str) else [stages]
        if not self.stages:
            raise ValueError("CurriculumCallback: stages must name at least one scenario")
        if not 0 <= threshold <= 1 or window < 1:
            raise ValueError(f"CurriculumCallback: threshold in [0, 1] and window >= 1 needed, got {threshold}, {window}")
        self.threshold, self.window, self.switch = float(threshold), int(window), switch
        self.stage = 0
        self.outcomes: deque = deque(maxlen=self.window)
        self.history: list[dict] = []          # one entry per change: stage, timestep, success_rate

    @property
    def success_rate(self) -> float:
        return float(np.mean(self.outcomes)) if self.outcomes else 0.0

    def _on_training_start(self) -> None:
        # the worlds start (or resume) in the current stage's scenario: where that changes a world,
        # the episodes PPO's setup has just begun are begun again there
        if self.switch(self.training_env, self.stages[self.stage]):
            self.model._last_obs = self.training_env.reset()

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                self.outcomes.append(info.get("outcome") == "success")
        if (self.stage + 1 < len(self.stages) and len(self.outcomes) >= self.window
                and self.success_rate > self.threshold):
            self.advance()
        return True

    def advance(self) -> None:
        rate = self.success_rate
        self.stage += 1
        self.switch(self.training_env, self.stages[self.stage])
        self.history.append({"stage": self.stage, "timestep": int(self.num_timesteps), "success_rate": rate})
        self.outcomes.clear()                # the new stage's episodes only
        if self.verbose:
            print(f"curriculum: success {rate:.0%} over the last {self.window} episodes > {self.threshold:.0%}: "
                  f"stage {self.stage} ({self.stages[self.stage]}) at step {self.num_timesteps}")
        self._record()

    def _record(self) -> None:
        self.logger.record("curriculum/stage", self.stage)
        self.logger.record("curriculum/success_rate", self.success_rate)

    def _on_rollout_end(self) -> None:
        self._record()

    def state_dict(self) -> dict:
        return {"stage": self.stage, "outcomes": [bool(o) for o in self.outcomes], "history": list(self.history)}

    def load_state_dict(self, state: dict) -> None:
        stage = int(state["stage"])
        if not 0 <= stage < len(self.stages):
            raise ValueError(f"curriculum state: stage {stage} is outside the {len(self.stages)} stages {self.stages}")
        self.stage, self.history = stage, list(state.get("history", []))
        self.outcomes = deque((bool(o) for o in state.get("outcomes", [])), maxlen=self.window)


class RewardTermsCallback(BaseCallback):
    """See the module docstring."""

    def __init__(self, verbose: int = 0):
        super().__init__(verbose)
        self._running: np.ndarray | None = None        # (n_envs, terms + 1) sums of the running episodes
        self._finished: list[np.ndarray] = []
        self._comfort = False                           # whether the comfort term was ever reported

    def _on_step(self) -> bool:
        infos, dones = self.locals["infos"], self.locals["dones"]
        if self._running is None:
            self._running = np.zeros((len(infos), len(TERMS) + 1))
        for i, (done, info) in enumerate(zip(dones, infos)):
            terms = info.get("reward_terms")
            if terms is not None:
                self._running[i, :-1] += [terms.get(k, 0.0) for k in TERMS]
                self._comfort |= "comfort" in terms
                self._running[i, -1] += info.get("emotion_turns", 0)
            if done:
                self._finished.append(self._running[i].copy())
                self._running[i] = 0.0
        return True

    def _on_rollout_end(self) -> None:
        if not self._finished:
            return
        mean = np.mean(self._finished, axis=0)
        for k, v in zip(TERMS, mean[:-1]):
            if k != "comfort" or self._comfort:
                self.logger.record(f"reward/{k}", float(v))
        self.logger.record("reward/emotion_turns", float(mean[-1]))
        self._finished = []
