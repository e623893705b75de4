"""Pure pursuit (Coulter 1992): follow a polyline path with a unicycle.

The carrot is the point ``lookahead`` metres of arc length past the path point nearest the robot
(the path's end when less is left). In the robot's frame the carrot at ``(x, y)``, ``L = |(x, y)|``
away, lies on the circle through the robot tangent to its heading of curvature
``kappa = 2 y / L^2``; driving ``v`` with ``w = kappa v`` follows that arc. ``v = v_max``, cut so that
``|w| <= w_max`` (curvature kept), and zero with the carrot behind the robot (more than
``turn_in_place`` radians off its heading): then it turns in place at ``w_max``.
"""
from __future__ import annotations

import numpy as np

from ewarenet.navigation.geometry import length, to_frame


class PurePursuit:
    def __init__(self, lookahead: float = 0.6, v_max: float = 1.0, w_max: float = 1.0,
                 turn_in_place: float = np.pi / 2):
        if not lookahead > 0:
            raise ValueError(f"PurePursuit: lookahead must be positive, got {lookahead!r}")
        self.lookahead, self.v_max, self.w_max, self.turn_in_place = lookahead, v_max, w_max, turn_in_place
        self.path = np.zeros((0, 2))

    def set_path(self, path) -> None:
        """A new path ``(K, 2)``, world metres, first point near the robot."""
        self.path = np.asarray(path, dtype=float).reshape(-1, 2)
        self._arc = np.concatenate([[0.0], np.cumsum(length(np.diff(self.path, axis=0)))])

    def carrot(self, xy) -> np.ndarray:
        """The point ``lookahead`` past the path's nearest point to ``xy``."""
        p, arc = self.path, self._arc
        if len(p) == 1:
            return p[0]
        a, ab = p[:-1], np.diff(p, axis=0)
        t = np.clip(((xy - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0.0, 1.0)
        near = a + t[:, None] * ab
        k = int(np.argmin(length(near - xy)))
        s = min(arc[k] + t[k] * (arc[k + 1] - arc[k]) + self.lookahead, arc[-1])
        j = min(int(np.searchsorted(arc, s, side="right")) - 1, len(p) - 2)
        u = (s - arc[j]) / max(arc[j + 1] - arc[j], 1e-12)
        return p[j] + u * (p[j + 1] - p[j])

    def act(self, xy, heading: float) -> np.ndarray:
        """``[v, w]`` towards the carrot; ``[0, 0]`` without a path."""
        if len(self.path) == 0:
            return np.zeros(2, np.float32)
        xy = np.asarray(xy, dtype=float)
        x, y = to_frame(self.carrot(xy), xy, heading)
        if np.hypot(x, y) < 1e-9:
            return np.zeros(2, np.float32)
        if abs(np.arctan2(y, x)) > self.turn_in_place:
            return np.array([0.0, np.copysign(self.w_max, y)], np.float32)
        kappa = 2.0 * y / (x * x + y * y)
        v = self.v_max if abs(kappa) * self.v_max <= self.w_max else self.w_max / abs(kappa)
        return np.array([v, np.clip(kappa * v, -self.w_max, self.w_max)], np.float32)
