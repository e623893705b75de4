"""Plane geometry the world needs, vectorised in numpy: polygon edges, point-in-polygon, and the
nearest points on segments (collisions, the crowd's obstacle forces, scenario checks)."""
from __future__ import annotations

import numpy as np


def length(v) -> np.ndarray:
    """``|v|`` over the last axis of ``(..., 2)`` (one ufunc call: np.linalg.norm costs more here)."""
    return np.hypot(v[..., 0], v[..., 1])


def polygon_segments(polygons) -> np.ndarray:
    """The closed edges of polygons (each a list of (x, y) vertices) as ``(S, 2, 2)`` segments."""
    segs = [np.stack([p, np.roll(p, -1, axis=0)], axis=1) for p in (np.asarray(q, dtype=float) for q in polygons)]
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))


def inside_polygons(points, polygons) -> np.ndarray:
    """(Q,) True where a point lies inside any polygon (even-odd rule, one polygon at a time)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    inside = np.zeros(len(pts), bool)
    for poly in polygons:
        a = np.asarray(poly, dtype=float)
        b = np.roll(a, -1, axis=0)
        x, y = pts[:, :1], pts[:, 1:]
        crosses = (a[:, 1] > y) != (b[:, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        inside |= (crosses & (x < x_cross)).sum(axis=1) % 2 == 1
    return inside


def nearest_on_segments(points, segments) -> np.ndarray:
    """The nearest point of every segment to every point: ``(Q, S, 2)``."""
    p = np.asarray(points, dtype=float)[:, None]                   # (Q, 1, 2)
    a, b = segments[None, :, 0], segments[None, :, 1]               # (1, S, 2)
    ab = b - a
    denom = np.maximum((ab * ab).sum(-1), 1e-12)
    t = np.clip(((p - a) * ab).sum(-1) / denom, 0.0, 1.0)
    return a + t[..., None] * ab


def distance_to_segments(points, segments) -> np.ndarray:
    """(Q,) distance from each point to the nearest segment (inf with no segments)."""
    if len(segments) == 0:
        return np.full(len(np.atleast_2d(points)), np.inf)
    q = nearest_on_segments(points, segments)
    return length(q - np.asarray(points, dtype=float)[:, None]).min(axis=1)


def to_frame(points, origin, heading) -> np.ndarray:
    """World points ``(..., 2)`` in the frame at ``origin`` facing ``heading`` (x ahead, y left)."""
    c, s = np.cos(heading), np.sin(heading)
    d = np.asarray(points, dtype=float) - origin
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def to_world(points, origin, heading) -> np.ndarray:
    """The inverse of ``to_frame``: points ``(..., 2)`` in the frame at ``origin`` facing ``heading``
    -> world points."""
    c, s = np.cos(heading), np.sin(heading)
    p = np.asarray(points, dtype=float)
    return np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], axis=-1) + origin
