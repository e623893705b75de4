"""Emotion data: labelled gaits -> split by subject (before any rotation) -> rotated view samples.

``split_by="subject"`` (the default) keeps every gait of one walker in one split: the synthetic
walkers' subject ids, the actor an EWalk / ELMD key names (``formats.actors.actor_from_key``; keys
that name nobody are their own group). ``"key"`` splits gait by gait, so a test walker's other
gaits may be in training.

``split``: ``"holdout"`` (80/10/10), ``"paper"`` (90/10, tested on validation, the split it selects
on; ``report["selected_on_reported_split"]`` says so), a mapping of fractions, or ``"kfold"``: fold
``fold`` of ``folds`` stratified (by emotion), grouped folds is the test split, validation is a
stratified, grouped tenth of the rest (``splits.kfold_split``). The recommended protocol for the
small real datasets: train ``fold = 0..folds-1`` and report mean +- std over folds (evaluate.py).

With ``projection="2d"`` each rotated view is projected onto the image plane (x, y down), which
trains an emotion network for 2D gaits such as PoseTrack's on the 3D emotion data.

Each gait appears once per view angle (ProxEmo's 30/110/200/300 degrees by default, one per view
group); the target is 16-way, ``4 x emotion + view group``. Training can jitter each view's angle
uniformly inside its group. Gaits are looped/cropped to ``gait_length`` frames once at setup (the
same rule the embedding applies), so batches stack.
"""
from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset

from ewarenet.datamodules.base import SplitDataModule
from ewarenet.datamodules.splits import KFOLD, kfold_split, resolve_fractions, split_groups
from ewarenet.embedding import DEGREES_PER_GROUP, PROXEMO_VIEW_ANGLES, class_index, fit_length_np, view_group
from ewarenet.records import ReadResult
from ewarenet.skeleton import EMOTIONS, NUM_EMOTIONS, rotate_y

log = logging.getLogger(__name__)


class ViewDataset(Dataset):
    """(gait, view) pairs: item ``i`` is gait ``i // V`` seen from view angle ``i % V``.

    With ``random_view_seed`` each item also carries the same gait at a heading drawn uniformly in
    [0, 360) (``gait_random``, ``group_random``, ``angle_random``; seeded, fixed per item): the
    fixed angles sit at least 20 degrees from a view-group boundary, these anywhere, so the view
    accuracy on them (``view_acc_random``) includes the hard headings near the boundaries.
    """

    def __init__(self, gaits: np.ndarray, emotions: np.ndarray, angles: Sequence[float], jitter: bool,
                 project_2d: bool = False, random_view_seed: int | None = None):
        self.gaits, self.emotions = gaits, emotions
        self.project_2d = project_2d
        self.angles = np.asarray(angles, dtype=np.float64)
        self.groups = view_group(self.angles)
        self.jitter = jitter
        self.random_angles = None if random_view_seed is None else \
            np.random.default_rng([int(random_view_seed), 360]).uniform(0.0, 360.0, len(self))

    def __len__(self) -> int:
        return len(self.gaits) * len(self.angles)

    def __getitem__(self, i: int):
        g, v = divmod(int(i), len(self.angles))
        group = int(self.groups[v])
        # torch's RNG: seeded by seed_everything and per worker by Lightning
        angle = (group + float(torch.rand(()))) * DEGREES_PER_GROUP if self.jitter else float(self.angles[v])
        emotion = int(self.emotions[g])
        item = {"gait": self._view(g, angle), "target": int(class_index(emotion, group)),
                "emotion": emotion, "group": group, "angle": angle}
        if self.random_angles is not None:
            a = float(self.random_angles[i])
            item.update(gait_random=self._view(g, a), group_random=int(view_group(a)), angle_random=a)
        return item

    def _view(self, g: int, angle: float) -> torch.Tensor:
        gait = rotate_y(self.gaits[g], angle, origin=self.gaits[g][0, 0])
        if self.project_2d:       # what a camera sees of the rotated walker: x, and y pointing down
            gait = np.ascontiguousarray(gait[..., :2] * np.array([1.0, -1.0], np.float32))
        return torch.from_numpy(gait)


class EmotionDataModule(SplitDataModule):
    kind = "emotion"

    def __init__(self, source: Callable[[], ReadResult], *, name: str = "emotion", gait_length: int = 75,
                 split: str | Mapping[str, float] = "holdout", split_by: str = "subject", seed: int = 0,
                 view_angles: Sequence[float] = PROXEMO_VIEW_ANGLES, jitter_angles: bool = True,
                 batch_size: int = 64, num_workers: int = 0, eval_batch_size: int | None = None,
                 projection: str | None = None, channels: int | None = None, fold: int = 0, folds: int = 5):
        super().__init__(batch_size, eval_batch_size, num_workers)
        if projection not in (None, "2d"):
            raise ValueError(f"projection must be null or '2d', got {projection!r}")
        self.project_2d = projection == "2d"
        self.channels = 2 if self.project_2d else 3
        if channels is not None and int(channels) != self.channels:
            raise ValueError(f"channels={channels} does not match projection={projection!r} ({self.channels})")
        if split_by not in ("key", "subject", "sequence"):
            raise ValueError(f"split_by must be 'key', 'subject' or 'sequence', got {split_by!r}")
        self.source, self.name = source, name
        self.gait_length, self.split_by, self.seed = int(gait_length), split_by, int(seed)
        self.kfold = split == KFOLD
        if not self.kfold and int(fold) != 0:
            raise ValueError(f"fold={fold} only applies with split=kfold (got split={split!r})")
        self.fold, self.folds = int(fold), int(folds)
        if self.kfold and not 0 <= self.fold < self.folds:
            raise ValueError(f"fold must be in 0..{self.folds - 1} for {self.folds}-fold, got {fold}")
        self.fractions = None if self.kfold else resolve_fractions(split)
        self.view_angles = [float(a) for a in view_angles]
        self.jitter_angles = bool(jitter_angles)
        self.fps: float | None = None

    def setup(self, stage: str | None = None) -> None:
        if self._data:
            return
        result = self.source()
        result.log_summary(self.name)
        records = result.records
        if not records:
            raise ValueError(f"{self.name}: the source returned no gaits ({result.summary()})")
        unlabelled = [r.key for r in records if not 0 <= r.emotion < NUM_EMOTIONS]
        if unlabelled:
            raise ValueError(f"{self.name}: {len(unlabelled)} gaits carry no emotion label "
                             f"(e.g. {unlabelled[:3]}); the emotion network needs labelled gaits")
        bad = [r for r in records if r.gait.shape[1:] != (16, 3)]
        if bad:
            raise ValueError(f"{self.name}: the emotion network needs 3D gaits (T, 16, 3); "
                             f"{len(bad)} are not, e.g. {bad[0].key} from {bad[0].source} is {bad[0].gait.shape}")
        fps = {r.fps for r in records}
        self.fps = float(fps.pop()) if len(fps) == 1 else None
        if self.fps is None:
            log.warning("%s: mixed frame rates %s; gait_length is in frames", self.name, sorted(fps))
        groups = [getattr(r, self.split_by) or r.key for r in records]
        emotions = np.array([r.emotion for r in records], dtype=np.int64)
        if self.kfold:     # stratified by emotion, grouped like the other splits
            idx = kfold_split(groups, emotions, self.folds, self.fold, self.seed)
            self.fractions = {s: len(ii) / len(records) for s, ii in idx.items()}
        else:
            idx = split_groups(groups, self.fractions, self.seed)
        gaits = np.stack([fit_length_np(r.gait, self.gait_length) for r in records]).astype(np.float32)
        reported = "test" if len(idx["test"]) else "val"
        for s, ii in idx.items():
            self.split_keys[s] = [records[i].key for i in ii]
            if len(ii):     # the reported split also gets views at random headings (view_acc_random)
                self._data[s] = ViewDataset(gaits[ii], emotions[ii], self.view_angles,
                                            jitter=self.jitter_angles and s == "train", project_2d=self.project_2d,
                                            random_view_seed=self.seed if s == reported else None)
        # the paper's protocol has no test split: test on validation, and say so
        if (self.kfold or self.fractions["test"] > 0) and "test" not in self._data:
            raise ValueError(f"{self.name}: the test split is empty")
        self.test_split = "test" if "test" in self._data else "val"
        counts = {s: np.bincount(emotions[ii], minlength=NUM_EMOTIONS).tolist() for s, ii in idx.items()}
        self.report = {"dataset": self.name, "read": result.summary(), "split_by": self.split_by,
                       "seed": self.seed, "fractions": self.fractions, "test_split": self.test_split,
                       **({"split": KFOLD, "fold": self.fold, "folds": self.folds} if self.kfold else {}),
                       **self.protocol_report(),
                       "gaits_per_split": {s: len(ii) for s, ii in idx.items()},
                       "emotion_counts_per_split": {s: dict(zip(EMOTIONS, c)) for s, c in counts.items()},
                       "view_angles": self.view_angles, "gait_length": self.gait_length, "fps": self.fps,
                       "channels": self.channels}
        log.info("%s: gaits per split %s", self.name, self.report["gaits_per_split"])
