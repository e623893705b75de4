"""Figures for TensorBoard and run directories (matplotlib, headless)."""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def confusion_figure(cm: np.ndarray, labels: Sequence[str], title: str = ""):
    """Row-normalised confusion matrix (rows = true, columns = predicted) with counts."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cm = np.asarray(cm, dtype=np.float64)
    rows = cm.sum(1, keepdims=True)
    frac = np.divide(cm, rows, out=np.zeros_like(cm), where=rows > 0)
    fig, ax = plt.subplots(figsize=(4.2, 3.6), dpi=100)
    ax.imshow(frac, vmin=0, vmax=1, cmap="Blues")
    ax.set_xticks(range(len(labels)), labels, rotation=30)
    ax.set_yticks(range(len(labels)), labels)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    for i in range(cm.shape[0]):
        for j in range(cm.shape[1]):
            ax.text(j, i, f"{frac[i, j]:.2f}\n({int(cm[i, j])})", ha="center", va="center", fontsize=7,
                    color="white" if frac[i, j] > 0.5 else "black")
    if title:
        ax.set_title(title, fontsize=7)
    fig.tight_layout()
    return fig


def forecast_figure(obs: np.ndarray, future: np.ndarray, pred: np.ndarray, parents: Sequence[int],
                    frames: Sequence[int] | None = None, title: str = ""):
    """Rows = windows; left = observed + true future, right = observed + predicted future.

    ``obs (K, T_obs, J, C)``, ``future``/``pred (K, T_pred, J, C)``. 3D data are drawn from the side
    (x against y, y up), 2D data in image coordinates (y down). Later frames are drawn darker.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k, t_pred, c = len(obs), future.shape[1], obs.shape[-1]
    frames = list(frames) if frames is not None else sorted({0, t_pred // 3, 2 * t_pred // 3, t_pred - 1})
    fig, axes = plt.subplots(k, 2, figsize=(7, 2.6 * k), dpi=90, squeeze=False)

    def draw(ax, pose, color, alpha):
        for j, p in enumerate(parents):
            if p >= 0:
                ax.plot([pose[j, 0], pose[p, 0]], [pose[j, 1], pose[p, 1]], color=color, alpha=alpha, lw=1.2)

    for i in range(k):
        allx = np.concatenate([obs[i, ..., 0].ravel(), future[i, ..., 0].ravel(), pred[i, ..., 0].ravel()])
        ally = np.concatenate([obs[i, ..., 1].ravel(), future[i, ..., 1].ravel(), pred[i, ..., 1].ravel()])
        for col, (seq, color, name) in enumerate(((future, "tab:green", "true"), (pred, "tab:red", "predicted"))):
            ax = axes[i, col]
            draw(ax, obs[i, -1], "0.5", 0.8)
            for n, f in enumerate(frames):
                draw(ax, seq[i, f], color, 0.35 + 0.65 * (n + 1) / len(frames))
            ax.set_xlim(allx.min() - 0.1 * np.ptp(allx), allx.max() + 0.1 * np.ptp(allx))
            ax.set_ylim(ally.min() - 0.1 * np.ptp(ally), ally.max() + 0.1 * np.ptp(ally))
            if c == 2:
                ax.invert_yaxis()
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(f"{name} (grey: last observed; frames {', '.join(str(f + 1) for f in frames)})",
                             fontsize=7)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig
