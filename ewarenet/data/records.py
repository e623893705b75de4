"""What every reader returns: gait records on the canonical skeleton, and a report of what was skipped.

numpy only. A record is one gait (or one track) of one person; variable length.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from ewarenet.contract.gait_file import DataError  # noqa: F401 - one error class for every reader

log = logging.getLogger(__name__)

UNKNOWN_EMOTION = -1


@dataclass
class GaitRecord:
    key: str                         # unique within a dataset, e.g. the HDF5 key or file stem
    gait: np.ndarray                 # (T, 16, C) float32
    mask: np.ndarray | None = None   # (T, 16) bool, True where observed; None = all observed
    emotion: int = UNKNOWN_EMOTION   # index into skeleton.EMOTIONS, -1 where unlabelled
    fps: float = 30.0
    subject: str = ""                # grouping ids for leak-free splits; "" = use the key
    sequence: str = ""
    source: str = ""                 # file it came from
    meta: dict = field(default_factory=dict)

    @property
    def num_frames(self) -> int:
        return int(self.gait.shape[0])


@dataclass
class Skip:
    path: str
    where: str
    reason: str


@dataclass
class ReadResult:
    """Records plus everything that was skipped and why (never a silent drop)."""
    records: list[GaitRecord]
    skipped: list[Skip] = field(default_factory=list)

    def summary(self) -> dict:
        reasons: dict[str, int] = {}
        for s in self.skipped:
            reasons[s.reason] = reasons.get(s.reason, 0) + 1
        return {"records": len(self.records), "skipped": len(self.skipped), "skipped_by_reason": reasons}

    def log_summary(self, name: str) -> None:
        s = self.summary()
        if s["skipped"]:
            log.warning("%s: kept %d records, skipped %d: %s", name, s["records"], s["skipped"], s["skipped_by_reason"])
        else:
            log.info("%s: %d records", name, s["records"])


F32_MAX = float(np.finfo(np.float32).max)


def as_data_error(err: BaseException, path: str, where: str) -> DataError:
    """``err`` itself if it is a DataError, else a DataError naming ``path`` and ``where`` with the
    exception's type and text (the original stays as ``__cause__``). Readers funnel every failure
    through this, so ``on_error="skip"`` can keep the good files whatever broke in a bad one."""
    if isinstance(err, DataError):
        return err
    wrapped = DataError(path, where, f"{type(err).__name__}: {err}")
    wrapped.__cause__ = err
    return wrapped


def to_float32(a) -> tuple[np.ndarray, np.ndarray]:
    """``a`` cast to float32, and where the result is not finite: NaN, inf, and the values finite
    in float64 but beyond float32's range (|x| > 3.4e38), which the cast turns into inf. Readers
    check the cast array, never the source, so no such value reaches training."""
    with np.errstate(over="ignore", invalid="ignore"):
        a32 = np.asarray(a).astype(np.float32)
    return a32, ~np.isfinite(a32)


def nonfinite_problem(value) -> str:
    """Why ``to_float32`` rejected a source value: ``"is not finite"`` or ``"is beyond the float32 range ..."``."""
    return f"is beyond the float32 range (+-{F32_MAX:.4g})" if math.isfinite(float(value)) else "is not finite"


def check_gait(gait: np.ndarray, path: str, where: str, channels: int = 3) -> np.ndarray:
    """Validate one gait array and return it as float32 ``(T, 16, C)``; raise DataError otherwise."""
    a = np.asarray(gait)
    if a.ndim != 3 or a.shape[1] != 16 or a.shape[2] != channels:
        raise DataError(path, where, f"expected shape (T, 16, {channels}), got {a.shape}")
    if a.shape[0] < 1:
        raise DataError(path, where, "gait has no frames")
    if not np.issubdtype(a.dtype, np.number) or np.iscomplexobj(a):
        raise DataError(path, where, f"non-numeric or complex dtype {a.dtype} (coordinates are real numbers)")
    a32, bad = to_float32(a)
    if bad.any():
        t, j, c = np.argwhere(bad)[0]
        v = a[t, j, c]
        beyond = f"; {float(v)!r} {nonfinite_problem(v)}" if math.isfinite(float(v)) else ""
        raise DataError(path, where, f"{int(bad.sum())} non-finite coordinates (first at frame {t}, joint {j}){beyond}")
    return a32
