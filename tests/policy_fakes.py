"""Test doubles for the policy's environment: a counting stand-in for ``IntentModel`` (no artifact,
no torch) and a small gait library, so the vectorised policy environment runs in tests in seconds."""
from __future__ import annotations

import numpy as np

from ewarenet.navigation.intent import IntentPrediction, gait_to_plane


class CountingIntent:
    """``IntentModel``'s interface (``fps``, ``window``, ``T_obs``, ``T_pred``, ``model_fps``,
    ``predict``): every pedestrian continues its window's last root motion (at ``model_fps``), the
    same emotion probabilities for all (``emotion``) and view group 0 (facing the camera).
    ``calls`` counts the calls, ``batch_sizes`` the pedestrians in each."""

    def __init__(self, fps: float = 10.0, window: int = 5, T_pred: int = 6, model_fps: float = 10.0,
                 emotion=(0.0, 0.0, 0.0, 1.0)):
        self.fps, self.window, self.T_obs, self.T_pred, self.model_fps = fps, window, window, T_pred, model_fps
        self.emotion = np.asarray(emotion, float)
        self.calls, self.batch_sizes = 0, []

    def predict(self, gaits, mask=None) -> IntentPrediction:
        g = np.asarray(gaits, np.float32)
        assert g.ndim == 4 and g.shape[1:] == (self.window, 16, 3), g.shape
        self.calls += 1
        self.batch_sizes.append(len(g))
        step = (g[:, -1, 0] - g[:, 0, 0]) / max(self.window - 1, 1) * (self.fps / self.model_fps)   # per model frame
        ahead = np.arange(1, self.T_pred + 1, dtype=np.float32)[None, :, None, None]
        future = g[:, -1:] + ahead * step[:, None, None]
        n = len(g)
        return IntentPrediction(np.tile(self.emotion, (n, 1)), np.tile([1.0, 0, 0, 0], (n, 1)), future,
                                gait_to_plane(future[:, :, 0]), 1.0 / self.model_fps)


def gait_library(path) -> str:
    """A synthetic gait library (the training package's, 30 fps) at ``path``."""
    from ewarenet.export.gait_library import write_gait_library

    return str(write_gait_library(path, fps=30.0, seed=0))
