"""The benchmark's pictures: trajectories with comfort spaces and predicted gaits, an animation of
one episode, and a heat-map of the comfort space. matplotlib (Agg) and imageio, imported lazily.

Colours follow the paper's demo figure: the robot's path green, predicted motion yellow, comfort
spaces blue. A comfort space is drawn as the level set ``g = LEVEL`` of the asymmetric Gaussian
(``comfort.py``): in the pedestrian's frame ``u^2 / (2 s^2) + w^2 / (2 s_s^2) = ln(C_i / LEVEL)``,
``s`` the front variance ahead and the rear one behind, so a larger ``C_i`` (a sad or angry
pedestrian) draws a larger shape; nothing is drawn where ``C_i <= LEVEL`` (a pedestrian seen from
behind has ``v_g = 0``). Where the planner kept no forecast the true comfort radius (what the
metrics score) is drawn as a dashed circle.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ewarenet.contract import CANONICAL_PARENTS
from ewarenet.navigation.comfort import EMOTIONS, comfort_map, comfort_sigmas, contour_level
from ewarenet.navigation.geometry import to_world
from ewarenet.navigation.intent import gait_to_plane

LEVEL = 0.3                       # metres: the drawn level of the comfort Gaussian
EMOTION_COLOURS = {"happy": "tab:orange", "sad": "tab:blue", "angry": "tab:red", "neutral": "tab:gray"}


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def comfort_outline(position, heading: float, multiplier: float, level: float = LEVEL, sigmas=None, n: int = 48):
    """(n, 2) points of the comfort space's level set ``g = level`` around one pedestrian; None
    where ``multiplier <= level``."""
    if not multiplier > level:
        return None
    sg = comfort_sigmas(sigmas)
    r = np.sqrt(2 * contour_level(multiplier, level))      # the exponent u^2 / (2 s^2) + ... = level
    a = np.linspace(0, 2 * np.pi, n)
    u = r * np.cos(a) * np.where(np.cos(a) >= 0, sg["front"], sg["rear"])
    w = r * np.sin(a) * sg["side"]
    return to_world(np.stack([u, w], axis=1), np.asarray(position, dtype=float), heading)


def _map(ax, scenario) -> None:
    x0, y0, x1, y1 = scenario.arena
    for poly in scenario.obstacles:
        p = np.asarray(poly)
        ax.fill(p[:, 0], p[:, 1], color="0.35", zorder=1)
    ax.set_xlim(x0 - 1, x1 + 1)
    ax.set_ylim(y0 - 1, y1 + 1)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)


def _forecast_world(snap: dict):
    """The snapshot's forecast in the world frame: (present (N, 2), future (N, K, 2), heading (N,),
    C (N,)) or None."""
    f = snap.get("forecast")
    if f is None or len(getattr(f, "present", ())) == 0:
        return None
    pose = (snap["robot_xy"], snap["heading"])
    return (to_world(f.present, *pose), to_world(f.future, *pose), np.asarray(f.heading) + snap["heading"],
            np.asarray(f.C))


def _bodies_world(snap: dict):
    """The forecast's last predicted poses on the ground plane, world frame: (N, 16, 2) or None."""
    f = snap.get("forecast")
    g = getattr(f, "gaits", None)
    if g is None or not len(g):
        return None
    plane = gait_to_plane(g[:, -1])                                       # gait axes -> robot frame
    return to_world(plane, snap["robot_xy"], snap["heading"])


def _draw_state(ax, trace: dict, k: int, tail: int | None = None) -> None:
    """People, their comfort spaces and forecasts, and the robot at step ``k`` of ``trace``."""
    ep, snap = trace["episode"], trace["steps"][min(k, len(trace["steps"]) - 1)]
    lo = 0 if tail is None else max(0, k - tail)
    people = ep.people_xy[lo:k + 1]
    emotions = snap["emotion"]
    here = np.isfinite(people[-1]).all(axis=1)           # a replayed pedestrian may be absent now
    for i in range(people.shape[1]):
        colour = EMOTION_COLOURS[EMOTIONS[emotions[i]]] if emotions[i] >= 0 else "0.6"
        ax.plot(people[:, i, 0], people[:, i, 1], color=colour, lw=0.6, alpha=0.6, zorder=2)
        if here[i]:
            ax.add_patch(_circle(people[-1, i], 0.25, colour))
    fc = _forecast_world(snap)
    if fc is not None:
        present, future, heading, mult = fc
        bodies = _bodies_world(snap)
        for i in range(len(present)):
            ax.plot(future[i, :, 0], future[i, :, 1], color="gold", lw=1.2, zorder=4)
            if bodies is not None and i < len(bodies):     # the predicted gait, from above, at its last frame
                for a, b in enumerate(CANONICAL_PARENTS):
                    if b >= 0:
                        ax.plot(bodies[i, [a, b], 0], bodies[i, [a, b], 1], color="goldenrod", lw=0.7, zorder=4)
            outline = comfort_outline(present[i], heading[i], mult[i])
            if outline is not None:
                ax.fill(outline[:, 0], outline[:, 1], color="tab:blue", alpha=0.15, zorder=3)
    else:
        for i, r in enumerate(snap["comfort_radius"]):
            if here[i]:
                ax.add_patch(_circle(people[-1, i], r, "tab:blue", fill=False, ls="--"))
    robot = ep.robot_xy[lo:k + 1]
    ax.plot(robot[:, 0], robot[:, 1], color="tab:green", lw=1.6, zorder=5)
    ax.add_patch(_circle(robot[-1], 0.3, "tab:green"))
    ax.plot(*ep.goal, marker="*", color="tab:green", ms=9, zorder=6)


def _circle(xy, r, colour, fill=True, ls="-"):
    from matplotlib.patches import Circle
    return Circle(xy, r, color=colour, fill=fill, ls=ls, lw=0.8, alpha=0.8 if fill else 0.6, zorder=4)


def _closest_step(trace: dict) -> int:
    """The step at which the robot was closest to anyone (the interesting moment), else the middle."""
    d = trace["episode"].distances                       # NaN where a replayed pedestrian is absent
    if not d.size or not np.isfinite(d).any():
        return len(trace["steps"]) // 2
    return int(np.argmin(np.where(np.isfinite(d), d, np.inf).min(axis=1)))


def trajectories(path: Path, scenario, traces: dict) -> Path:
    """One panel per method: the first episode's whole robot path and people paths, with comfort
    spaces and forecasts at the moment the robot came closest to someone."""
    plt = _plt()
    n = max(len(traces), 1)
    cols = min(n, 4)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, (method, trace) in zip(axes.flat, traces.items()):
        _map(ax, trace.get("scenario", scenario))          # the episode's map (obstacle jitter)
        k = _closest_step(trace)
        _draw_state(ax, trace, k)
        ep = trace["episode"]
        ax.plot(ep.robot_xy[:, 0], ep.robot_xy[:, 1], color="tab:green", lw=1.0, alpha=0.5)
        ax.set_title(f"{method}: {ep.outcome} (seed {trace['seed']}, t={k * ep.dt:.1f} s)", fontsize=7)
    fig.suptitle(f"{scenario.name}: robot green, forecasts yellow, comfort spaces blue", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def animate(path: Path, scenario, trace: dict, method: str, max_frames: int = 80) -> Path:
    """A GIF of ``trace``'s episode, at most ``max_frames`` frames (every k-th step)."""
    import imageio.v2 as imageio
    plt = _plt()
    steps = len(trace["steps"])
    every = max(1, -(-steps // max_frames))
    frames = []
    fig, ax = plt.subplots(figsize=(4, 4))
    for k in range(0, steps, every):
        ax.clear()
        _map(ax, trace.get("scenario", scenario))          # the episode's map (obstacle jitter)
        _draw_state(ax, trace, k, tail=30)
        ax.set_title(f"{scenario.name} / {method}: t = {k * trace['episode'].dt:.1f} s", fontsize=8)
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    imageio.mimsave(path, frames, duration=1000 * every * trace["episode"].dt, loop=0)   # real time
    return path


def comfort_heatmap(path: Path) -> Path:
    """The comfort field of four pedestrians, one per emotion, each walking towards +x seen from
    the front (view group 0, ``v_g = 1``), with a present and two predicted positions each."""
    plt = _plt()
    from ewarenet.navigation.comfort import COMFORT_CM
    xs = np.linspace(-4, 16, 401)
    ys = np.linspace(-4, 12, 321)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    centres = np.array([[0.0, 0.0], [8.0, 0.0], [0.0, 8.0], [8.0, 8.0]])
    steps = np.array([0.0, 1.2, 2.4])                      # present and predicted, metres along the heading
    positions = centres[:, None] + np.stack([steps, np.zeros(3)], axis=1)[None]
    heading = np.zeros((4, 3))                             # all walking towards +x
    mult = np.repeat(COMFORT_CM[:, None] / 100.0, 3, axis=1)
    field = comfort_map(grid, positions, heading, mult).reshape(len(ys), len(xs))
    fig, ax = plt.subplots(figsize=(7, 5))
    im = ax.imshow(field, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]), cmap="Blues")
    ax.contour(xs, ys, field, levels=[LEVEL], colors="k", linewidths=0.6)
    for c, e in zip(centres, EMOTIONS):
        ax.plot(*c, "o", color=EMOTION_COLOURS[e])
        ax.arrow(c[0], c[1], 2.4, 0, color="gold", width=0.05, length_includes_head=True)
        ax.annotate(f"{e}: C={COMFORT_CM[EMOTIONS.index(e)] / 100:.2f} m", c + [-2.5, -2.0], fontsize=7)
    ax.set_title(f"comfort field (max over present + 2 predicted positions); contour g = {LEVEL} m", fontsize=8)
    fig.colorbar(im, ax=ax, label="g (m)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
