"""A navigation function over the static map: the obstacle-avoiding path length to the goal on a grid.

A local sampling planner scoring straight-line distance stalls behind a wall between it and the
goal (every short rollout there gets farther from the goal); scoring the grid path length instead
(Brock & Khatib 1999's "global dynamic window": a navigation function guides the dynamic window)
has no such local minima. Built once per episode at ``reset`` (the goal is fixed): cells whose
centre lies inside an obstacle or within ``clearance`` of an edge are blocked; the distance spreads
from the goal over the 8-connected grid by repeated relaxation ``D = min(D, D[neighbour] + step)``
(numpy only, one pass per wavefront step), giving the octile path length (within ~8% of the
Euclidean one). ``value(points)`` interpolates bilinearly; blocked or unreachable cells read as the
largest reachable distance plus ``blocked_penalty``; points off the grid add their distance to it.
"""
from __future__ import annotations

import numpy as np

from ewarenet.navigation.geometry import distance_to_segments, inside_polygons, polygon_segments


class GoalField:
    """``GoalField(goal, obstacles, bounds, clearance, resolution=0.1, blocked_penalty=5.0, discs=None)``:
    ``obstacles`` polygons, ``bounds`` (x0, y0, x1, y1) of the grid (metres); ``discs`` ``(centres
    (K, 2), radii (K,))`` more blocked round areas (the planner's standing people, ``intent_planner``)."""

    def __init__(self, goal, obstacles, bounds, clearance: float, resolution: float = 0.1,
                 blocked_penalty: float = 5.0, discs=None):
        x0, y0, x1, y1 = bounds
        self.origin, self.res = np.array([x0, y0], float), float(resolution)
        nx, ny = int(np.ceil((x1 - x0) / self.res)) + 1, int(np.ceil((y1 - y0) / self.res)) + 1
        gx, gy = np.meshgrid(x0 + np.arange(nx) * self.res, y0 + np.arange(ny) * self.res, indexing="ij")
        centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
        segs = polygon_segments(obstacles)
        blocked = inside_polygons(centres, obstacles)
        for chunk in np.array_split(np.arange(len(centres)), max(1, len(centres) // 20000)):
            blocked[chunk] |= distance_to_segments(centres[chunk], segs) < clearance
        if discs is not None and len(discs[0]):
            centre, radius = np.asarray(discs[0], float), np.asarray(discs[1], float)
            gap = np.hypot(centres[:, None, 0] - centre[None, :, 0], centres[:, None, 1] - centre[None, :, 1])
            blocked |= (gap < radius[None]).any(axis=1)
        blocked = blocked.reshape(nx, ny)
        D = np.full((nx, ny), np.inf)
        gi = np.clip(np.round((np.asarray(goal, float) - self.origin) / self.res).astype(int), 0, [nx - 1, ny - 1])
        D[tuple(gi)] = np.hypot(*(np.asarray(goal, float) - self.origin - gi * self.res))
        blocked[tuple(gi)] = False                      # the goal is free by the scenario's check
        steps = [((1, 0), 1.0), ((-1, 0), 1.0), ((0, 1), 1.0), ((0, -1), 1.0),
                 ((1, 1), np.sqrt(2)), ((1, -1), np.sqrt(2)), ((-1, 1), np.sqrt(2)), ((-1, -1), np.sqrt(2))]
        pad = np.full((nx + 2, ny + 2), np.inf)
        while True:
            pad[1:-1, 1:-1] = D
            best = D.copy()
            for (di, dj), c in steps:
                np.minimum(best, pad[1 + di:nx + 1 + di, 1 + dj:ny + 1 + dj] + c * self.res, out=best)
            best[blocked] = np.inf
            if np.array_equal(best, D):
                break
            D = best
        reachable = np.isfinite(D)
        top = D[reachable].max() if reachable.any() else 0.0
        self.D = np.where(reachable, D, top + blocked_penalty)
        self.shape = np.array([nx, ny])

    def value(self, points) -> np.ndarray:
        """The path length to the goal at ``points`` (..., 2), bilinear between cell centres."""
        p = np.asarray(points, float)
        f = (p - self.origin) / self.res
        fc = np.clip(f, 0, self.shape - 1 - 1e-9)
        i = np.floor(fc).astype(int)
        t = fc - i
        D = self.D
        i0, j0, i1, j1 = i[..., 0], i[..., 1], i[..., 0] + 1, i[..., 1] + 1
        v = (D[i0, j0] * (1 - t[..., 0]) * (1 - t[..., 1]) + D[i1, j0] * t[..., 0] * (1 - t[..., 1])
             + D[i0, j1] * (1 - t[..., 0]) * t[..., 1] + D[i1, j1] * t[..., 0] * t[..., 1])
        return v + np.hypot(*np.moveaxis((f - fc) * self.res, -1, 0))
