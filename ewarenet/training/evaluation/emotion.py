"""Scoring a trained emotion model beyond its own test split (used by evaluate.py).

- ``test_emotion``: the task's own test metrics over a loader, plus the emotion confusion matrix
  (rows = true, columns = predicted), which the table draws and sums over seeds.
- ``class_metrics_where_absent``: recall of a class with no gaits in the scored set is undefined,
  not 0 %, and balanced accuracy is the mean recall over the classes present (torchmetrics gives
  such a class recall 0 and keeps it in the macro mean as soon as it is predicted). Only sets that
  lack a class (the small real samples) change; sets with all four are left as scored.
- ``window_dataset``: the test split's gaits cut to their first ``frames`` frames (a deterministic
  window, like the forecaster's observed second), so accuracy can be read against window length;
  each model loops a short gait back to its ``gait_length`` itself.
- ``TransferSet`` / ``transfer_dataset``: every labelled gait of a set the run never trained on
  (no split), seen from the run's view angles (the four ProxEmo views by default, fixed like the
  test split), looped/cropped to the run's ``gait_length`` and projected where the run's data were
  (``projection: 2d``), so one trained checkpoint is scored as its test split was.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
import lightning as L
import numpy as np

from ewarenet.training.datamodules.emotion import ViewDataset
from ewarenet.contract.gait_image import fit_length
from ewarenet.data.records import ReadResult
from ewarenet.data.skeleton import EMOTIONS, NUM_EMOTIONS

log = logging.getLogger(__name__)


class _ConfusionCapture(L.Callback):
    """Keeps the task's test confusion matrix: callbacks' on_test_epoch_end run before the task's,
    which resets it."""

    matrix: np.ndarray | None = None

    def on_test_epoch_end(self, trainer, task):
        self.matrix = task.confusion["test"].compute().cpu().numpy().astype(np.int64)


def test_emotion(task, loader) -> tuple[dict, np.ndarray]:
    """``(trainer.test results ("test/..." keys), confusion (4, 4))`` of an EmotionTask over ``loader``."""
    capture = _ConfusionCapture()
    trainer = L.Trainer(accelerator="cpu", devices=1, logger=False, enable_progress_bar=False,
                        enable_model_summary=False, enable_checkpointing=False, callbacks=[capture])
    (res,) = trainer.test(task, dataloaders=loader, verbose=False)
    return res, capture.matrix


def class_metrics_where_absent(confusion: np.ndarray) -> dict:
    """Recall (NaN) and balanced accuracy where some class has no gaits; {} when all four have some."""
    cm = np.asarray(confusion, dtype=np.float64)
    support = cm.sum(1)
    if (support > 0).all():
        return {}
    recall = np.divide(np.diag(cm), support, out=np.full(len(cm), np.nan), where=support > 0)
    out = {f"emotion_recall_{e}": float(recall[i]) for i, e in enumerate(EMOTIONS)}
    out["emotion_balanced_acc"] = float(np.nanmean(recall)) if (support > 0).any() else float("nan")
    return out


def confusion_text(confusion: np.ndarray) -> str:
    """A confusion matrix as one csv cell (row-major counts), read back by ``confusion_from_text``."""
    return " ".join(str(int(v)) for v in np.asarray(confusion).ravel())


def confusion_from_text(text: str) -> np.ndarray:
    values = [int(v) for v in str(text).split()]
    if len(values) != NUM_EMOTIONS ** 2:
        raise ValueError(f"a confusion cell holds {NUM_EMOTIONS ** 2} counts, got {len(values)}: {text!r}")
    return np.array(values, dtype=np.int64).reshape(NUM_EMOTIONS, NUM_EMOTIONS)


def window_dataset(test: ViewDataset, frames: int) -> ViewDataset:
    """``test``'s gaits and fixed views with every gait cut to its first ``frames`` frames."""
    if int(frames) < 1:
        raise ValueError(f"window_lengths must be >= 1 frame, got {frames}")
    return ViewDataset(test.gaits[:, :int(frames)], test.emotions, test.angles, jitter=False,
                       project_2d=test.project_2d)


@dataclass
class TransferSet:
    """The labelled gaits of one target set, as read (each its own length, first root at the origin)."""
    name: str
    where: str              # the folder read (or what generated it)
    gaits: list[np.ndarray]
    emotions: np.ndarray
    channels: int
    read: dict              # the reader's summary: records kept, skipped and why
    unlabelled: int         # records read without an emotion label (not scored)

    def describe(self, views: int) -> str:
        left = [f"{self.read['skipped']} skipped by the reader"] if self.read.get("skipped") else []
        left += [f"{self.unlabelled} unlabelled left out"] if self.unlabelled else []
        return f"{self.where}: {len(self.gaits)} labelled gaits x {views} views" + "".join(f", {x}" for x in left)


def transfer_set(name: str, where: str, result: ReadResult) -> TransferSet:
    """The labelled gaits of ``result`` (read from ``where``); gaits with no label are counted and left out."""
    labelled = [r for r in result.records if 0 <= r.emotion < NUM_EMOTIONS]
    unlabelled = len(result.records) - len(labelled)
    if unlabelled:
        log.warning("transfer %s: %d of %d gaits carry no emotion label and are not scored", name, unlabelled,
                    len(result.records))
    if not labelled:
        raise ValueError(f"transfer {name}: {where} holds no labelled gaits ({result.summary()})")
    shapes = {r.gait.shape[1:] for r in labelled}
    if len(shapes) != 1 or next(iter(shapes))[0] != 16:
        raise ValueError(f"transfer {name}: gaits in {where} must all be (T, 16, C); found joint/channel shapes "
                         f"{sorted(shapes)} (e.g. {labelled[0].key} from {labelled[0].source})")
    # ecn.pt's input convention: the first frame's root at the origin (a no-op for root-centred data)
    gaits = [np.asarray(r.gait - r.gait[:1, :1], dtype=np.float32) for r in labelled]
    return TransferSet(name, str(where), gaits, np.array([r.emotion for r in labelled], dtype=np.int64),
                       int(next(iter(shapes))[1]), result.summary(), unlabelled)


def transfer_dataset(target: TransferSet, *, gait_length: int, view_angles, project_2d: bool,
                     model_channels: int, seed: int) -> ViewDataset | str:
    """Every gait of ``target`` x every view of the run, or the reason it cannot be scored (a str)."""
    if target.channels != 3:
        return (f"{target.name} gaits have C = {target.channels}; views are rotations of 3D gaits (C = 3), "
                "so they cannot be seen from the run's view angles")
    seen = 2 if project_2d else 3
    if seen != int(model_channels):
        return (f"the model takes C = {model_channels} but the run's views of 3D gaits have C = {seen} "
                f"(projection {'2d' if project_2d else 'none'})")
    gaits = np.stack([fit_length(g, int(gait_length)) for g in target.gaits]).astype(np.float32)
    return ViewDataset(gaits, target.emotions, view_angles, jitter=False, project_2d=project_2d,
                       random_view_seed=int(seed))
