"""Forecasting data: tracks -> (observed, future) windows at a stated frame rate.

Tracks (one person's gait over time, any length, C = 3 or 2) are resampled to ``fps``, split by
subject / sequence / key (never by window, so overlapping windows of one walk never straddle two
splits), then cut into windows of ``obs_frames + pred_frames`` frames every ``stride`` frames.
Windows are index pairs (track, start) sliced on the fly, so memory stays that of the tracks.

Windows are handed out in the tracks' own (global) coordinates. ``coords`` names the forecaster's
frame (``global``, ``last_frame`` (default) or ``root_relative``; ``ewarenet.models.frame`` defines them,
and the task applies the frame, as the exported artifact does).

Normalisation statistics (mean and std per joint and channel of the positions in the frame's
coordinates, std of the per-frame velocities) are computed on the training windows' observed frames
only, masked, and exposed as ``stats`` for the model and the exported artifact. Batches are not
normalised here.
"""
from __future__ import annotations

import logging
from collections.abc import Callable, Mapping

import numpy as np
import torch
from torch.utils.data import Dataset

from ewarenet.contract.resample import resample   # the consumers' resampling: what the artifact is fed
from ewarenet.training.datamodules.base import SplitDataModule
from ewarenet.training.datamodules.splits import plain, resolve_fractions, split_groups
from ewarenet.models.frame import COORDS, ForecastFrame
from ewarenet.data.records import GaitRecord, ReadResult

log = logging.getLogger(__name__)


class WindowDataset(Dataset):
    """Item = one window in the tracks' coordinates: ``obs`` (T_obs, J, C), ``future`` (T_pred, J, C),
    their masks, emotion, and the index of the track it came from."""

    def __init__(self, tracks: list[np.ndarray], masks: list[np.ndarray], emotions: np.ndarray,
                 windows: np.ndarray, obs_frames: int, pred_frames: int):
        self.tracks, self.masks, self.emotions = tracks, masks, emotions
        self.windows = windows                      # (W, 2): track index, start frame
        self.obs, self.pred = obs_frames, pred_frames

    def __len__(self) -> int:
        return len(self.windows)

    def window(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        k, s = self.windows[i]
        g = self.tracks[k][s:s + self.obs + self.pred]
        m = self.masks[k][s:s + self.obs + self.pred]
        return g, m

    def __getitem__(self, i: int):
        g, m = self.window(int(i))
        k = int(self.windows[i][0])
        return {"obs": torch.from_numpy(g[:self.obs]), "future": torch.from_numpy(g[self.obs:]),
                "obs_mask": torch.from_numpy(m[:self.obs]), "future_mask": torch.from_numpy(m[self.obs:]),
                "emotion": int(self.emotions[k]), "track": k}


def window_starts(length: int, span: int, stride: int) -> np.ndarray:
    return np.arange(0, length - span + 1, stride) if length >= span else np.zeros(0, int)


class ForecastDataModule(SplitDataModule):
    kind = "forecast"

    def __init__(self, source: Callable[[], ReadResult], *, name: str = "forecast", fps: float = 30.0,
                 channels: int | None = None, obs_frames: int = 30, pred_frames: int = 30, stride: int = 10, coords: str = "last_frame",
                 split: str | Mapping = "holdout", split_by: str = "subject", seed: int = 0,
                 min_observed: float = 0.5, batch_size: int = 64, eval_batch_size: int | None = None,
                 num_workers: int = 0):
        super().__init__(batch_size, eval_batch_size, num_workers)
        if coords not in COORDS:
            raise ValueError(f"coords must be one of {COORDS}, got {coords!r}")
        if split_by not in ("key", "subject", "sequence"):
            raise ValueError(f"split_by must be 'key', 'subject' or 'sequence', got {split_by!r}")
        if obs_frames < 2 or pred_frames < 1 or stride < 1:
            raise ValueError(f"need obs_frames >= 2, pred_frames >= 1, stride >= 1; got {obs_frames}, {pred_frames}, {stride}")
        self.source, self.name, self.fps = source, name, float(fps)
        self.obs_frames, self.pred_frames, self.stride = int(obs_frames), int(pred_frames), int(stride)
        self.coords, self.split_by, self.seed = coords, split_by, int(seed)
        self.split_cfg = plain(split)
        self.min_observed = float(min_observed)
        self.expected_channels = None if channels is None else int(channels)
        self.channels: int | None = None
        self.stats: dict = {}

    # --- splits -------------------------------------------------------------------------------
    def _split(self, records: list[GaitRecord]) -> dict[str, np.ndarray]:
        groups = [getattr(r, self.split_by) or r.key for r in records]
        cfg = self.split_cfg
        if isinstance(cfg, Mapping) and "train_subjects" in cfg:
            # a fixed subject list (NTU's cross-subject protocol): everyone else is test, and
            # validation is a seeded share of the training subjects
            train_subj = {str(s) for s in cfg["train_subjects"]}
            subj = np.array([r.subject for r in records])
            is_train = np.isin(subj, list(train_subj))
            tr = np.flatnonzero(is_train)
            inner = split_groups([groups[i] for i in tr], {"train": 1 - cfg.get("val", 0.1), "val": cfg.get("val", 0.1),
                                                            "test": 0.0}, self.seed)
            return {"train": tr[inner["train"]], "val": tr[inner["val"]], "test": np.flatnonzero(~is_train)}
        return split_groups(groups, resolve_fractions(cfg), self.seed)

    def setup(self, stage: str | None = None) -> None:
        if self._data:
            return
        result = self.source()
        result.log_summary(self.name)
        if not result.records:
            raise ValueError(f"{self.name}: the source returned no tracks ({result.summary()})")
        cs = {r.gait.shape[-1] for r in result.records}
        if len(cs) != 1:
            raise ValueError(f"{self.name}: tracks mix coordinate sizes {sorted(cs)}")
        self.channels = cs.pop()
        if self.expected_channels is not None and self.channels != self.expected_channels:
            raise ValueError(f"{self.name}: the tracks have C = {self.channels} coordinates per joint, the config "
                             f"says channels={self.expected_channels}")
        span = self.obs_frames + self.pred_frames
        tracks, masks, keep = [], [], []
        short = 0
        for r in result.records:
            g, m = resample(r.gait, r.mask, r.fps, self.fps)
            if len(g) < span:
                short += 1
                continue
            tracks.append(g)
            masks.append(m)
            keep.append(r)
        if not keep:
            raise ValueError(f"{self.name}: no track has {span} frames at {self.fps:g} fps "
                             f"(obs_frames + pred_frames); {short} were shorter")
        emotions = np.array([r.emotion for r in keep], np.int64)
        self.track_keys = [r.key for r in keep]         # windows' track index -> record key
        idx = self._split(keep)
        dropped_windows = 0
        for s, ii in idx.items():
            self.split_keys[s] = [keep[i].key for i in ii]
            wins = []
            for k in ii:
                for st in window_starts(len(tracks[k]), span, self.stride):
                    # a window whose observed part is mostly unobserved teaches nothing, and one
                    # that never sees the root has no origin
                    obs_m = masks[k][st:st + self.obs_frames]
                    if obs_m.mean() >= self.min_observed and obs_m[:, 0].any():
                        wins.append((k, st))
                    else:
                        dropped_windows += 1
            if wins:
                self._data[s] = WindowDataset(tracks, masks, emotions, np.array(wins, np.int64),
                                              self.obs_frames, self.pred_frames)
        if "train" not in self._data or "val" not in self._data:
            raise ValueError(f"{self.name}: the split left no training or no validation windows "
                             f"({ {s: len(v) for s, v in idx.items()} } tracks per split)")
        cross_subject = isinstance(self.split_cfg, Mapping) and "train_subjects" in self.split_cfg
        wants_test = cross_subject or resolve_fractions(self.split_cfg)["test"] > 0
        if wants_test and "test" not in self._data:
            raise ValueError(f"{self.name}: the test split has no windows "
                             f"({ {s: len(v) for s, v in idx.items()} } tracks per split)")
        self.test_split = "test" if "test" in self._data else "val"
        self.stats = self._statistics(self._data["train"])
        self.report = {
            "dataset": self.name, "read": result.summary(), "fps": self.fps, "channels": self.channels,
            "obs_frames": self.obs_frames, "pred_frames": self.pred_frames, "stride": self.stride,
            "coords": self.coords, "split_by": self.split_by, "seed": self.seed,
            "split": self.split_cfg, **self.protocol_report(),
            "test_split": self.test_split, "tracks_too_short": short,
            "windows_dropped_unobserved": dropped_windows,
            "tracks_per_split": {s: len(ii) for s, ii in idx.items()},
            "windows_per_split": {s: len(d) for s, d in self._data.items()},
            "labelled_tracks": int((emotions >= 0).sum()),
        }
        log.info("%s: windows per split %s", self.name, self.report["windows_per_split"])

    def _statistics(self, ds: WindowDataset) -> dict:
        """Masked mean/std of positions and std of velocities over the training windows' observed frames."""
        n = min(len(ds), 20000)
        pick = np.random.default_rng(self.seed).choice(len(ds), size=n, replace=False) if len(ds) > n else np.arange(n)
        obs = [ds.window(int(i)) for i in pick]
        pm = np.stack([m[:ds.obs] for _, m in obs])
        pos = self.in_frame(np.stack([g[:ds.obs] for g, _ in obs]), pm)
        vel, vm = pos[:, 1:] - pos[:, :-1], pm[:, 1:] & pm[:, :-1]

        def masked(x, m):
            w = m[..., None].astype(np.float64)
            cnt = np.maximum(w.sum((0, 1)), 1)
            mean = (x * w).sum((0, 1)) / cnt
            var = (((x - mean) ** 2) * w).sum((0, 1)) / cnt
            return mean, np.sqrt(var)

        pmean, pstd = masked(pos, pm)
        _, vstd = masked(vel, vm)
        floor = 1e-6
        return {"position_mean": pmean.astype(np.float32).tolist(),
                "position_std": np.maximum(pstd, floor).astype(np.float32).tolist(),
                "velocity_std": np.maximum(vstd, floor).astype(np.float32).tolist(),
                "computed_on": f"train split, {n} windows, observed frames only"}

    def in_frame(self, obs: np.ndarray, mask: np.ndarray, chunk: int = 4096) -> np.ndarray:
        """Observed windows ``(W, T_obs, J, C)`` in the forecaster's frame (``ewarenet.models.frame``, as the task
        and the artifact compute it), float32 numpy; unobserved joints are zeroed (the statistics mask them)."""
        frame = ForecastFrame.identity(self.coords, obs.shape[2], obs.shape[3])
        with torch.no_grad():
            return np.concatenate([frame.relative(torch.from_numpy(obs[i:i + chunk]), torch.from_numpy(mask[i:i + chunk]))[0]
                                   .float().numpy() for i in range(0, len(obs), chunk)])

    def split_record(self) -> dict:
        return {**self.report, "stats": self.stats, "keys": self.split_keys}
