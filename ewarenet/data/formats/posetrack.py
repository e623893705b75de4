"""Reader for PoseTrack 2018 / 2021 annotation files: person tracks as 2D gaits on the canonical skeleton.

On disk (``shared/specs/datasets.md``): one COCO-like JSON per video (PoseTrack ships
``annotations/train|val|test/*.json``), or several videos merged into one file:

- ``images[]``: ``id``, ``file_name``, ``vid_id`` (string), ``frame_id``, ``nframes``, ``is_labeled``;
- ``annotations[]``: ``image_id``, ``track_id`` (per video), ``keypoints`` (flat 17 x [x, y, v]),
  ``bbox`` [x, y, w, h], ``bbox_head``, ``category_id`` 1; PoseTrack21 adds ``person_id``.

What a record is
----------------
Annotations are grouped by (video, track_id); the video is the image's ``vid_id``, or the file's
stem where an image has none. One track becomes one record (or several, see gaps) with

- ``gait`` ``(T, 16, 2)`` float32 in image pixels, y down. It stays 2D (C = 2): PoseTrack has
  no depth and none is invented. ``mask`` ``(T, 16)``: keypoint ``v > 0``, mapped by
  ``skeleton.from_coco17`` (root = mid-hips, neck = mid-shoulders, spine = mean(root, neck),
  head = mean(head_bottom, head_top), else head_top, else head_bottom, else nose; a derived joint is observed only
  where its sources are; unobserved joints hold 0 -- read the mask);
- ``key = f"{video}_t{track_id}"`` (``_part{k}`` appended when a track is split), ``sequence``
  = the video id, ``subject`` = the video id (PoseTrack18 has no identity across videos) or
  ``f"person{person_id}"`` where PoseTrack21 gives one (negative ids count as absent),
  ``emotion = -1``, ``source`` = the file;
- ``meta``: ``video``, ``track_id``, ``frame_ids`` (the video frame of every row),
  ``frame_step``, ``uniform_step``, ``frame_order`` (``"frame_id"`` or ``"image order"``),
  ``first_image`` / ``last_image`` (file names), ``bbox_median`` ([x, y, w, h] or None),
  ``root_speed`` (body heights/s or None), ``body_height_px`` (or None), ``num_annotated``, and
  ``part`` / ``person_id`` where they apply.

Frame order. A video's frames are ordered by ``images[].frame_id`` when every image of that video
has one (frame differences then count video frames). Otherwise by the order of the video's images
sorted by ``id`` (by ``file_name`` where ids are not all integers): an image's frame is its rank,
so gaps are only visible if the file lists the unlabelled images too, as PoseTrack's files do.

Gaps (missing frames between annotated ones). ``gaps="split"`` cuts a track wherever successive
annotated frames are more than ``max_gap`` frames apart; the rows of a piece are its annotated
frames. ``gaps="mask"`` keeps one record on the video-frame grid: missing frames are filled with the
previous annotated frame's coordinates and masked all-False. PoseTrack training videos annotate
~30 consecutive frames, but val/test annotate sparsely (every k-th frame), so with the default
``max_gap=1`` a sparse track falls apart into one-frame pieces that ``min_frames`` then skips. For
such data pass ``max_gap=k`` (the annotation step) with ``gaps="split"``: a piece whose frames are
evenly ``s`` apart gets ``fps = fps / s`` and ``meta["frame_step"] = s``, so the record's fps is
the rate of its rows. An unevenly spaced piece gets ``fps / (smallest step)`` with
``meta["uniform_step"] = False``; use ``meta["frame_ids"]`` for exact times, or ``gaps="mask"``
(rows are then every video frame, at ``fps``). ``min_frames`` counts annotated frames, in both modes.

Motion selection. PoseTrack has no action labels, so walking/running tracks are chosen by how fast
they move relative to their own size (``speed_band=(lo, hi)``, body heights per second; None keeps
everything). Root speed = median over successive annotated frames of a record, where the root is
observed in both, of |root displacement| / (frames between them) x ``fps`` (the video frame rate).
Body height = median over frames of the vertical extent (max y - min y) of the observed canonical
joints (frames with at least two observed joints). Pixel sizes shrink with the distance to the
camera, which is why speed is normalised per track. Walking is roughly 0.5-1.0 body heights/s and
running up to ~3, so ``WALKING_BAND = (0.25, 3.0)`` is the suggested band. Tracks outside the band
are skipped with a counted reason (``root speed 0.05 body heights/s outside [0.25, 3.0]``); a track
whose speed or height cannot be measured is skipped too when a band is given.

Bad input never escapes as a json/KeyError traceback: it is a ``records.DataError`` naming the
file and the place (``line 3 column 7``, ``top level``, ``images[0]``, ``annotations[3]``). A
per-track problem (too few frames, outside the band) is a counted ``Skip(path, key, reason)``.
With ``read_posetrack_dir(on_error="skip")`` a broken file is skipped as a whole and counted.

numpy and the standard library only (plus ``records``, ``skeleton`` and ``formats.folder``).
"""
from __future__ import annotations

import functools
import itertools
import json
import logging
import math
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..records import (UNKNOWN_EMOTION, DataError, GaitRecord, ReadResult, Skip, check_gait, nonfinite_problem,
                       to_float32)
from ..skeleton import COCO17_NAMES, from_coco17
from . import folder

log = logging.getLogger(__name__)

READER_VERSION = 1
WALKING_BAND = (0.25, 3.0)   # body heights/s: walking ~0.5-1.0, running up to ~3
GAPS = ("split", "mask")
WIDTH = len(COCO17_NAMES) * 3  # 51 values per annotation: 17 x [x, y, v]
MAX_FILL = 100_000           # gaps="mask" never fills a track longer than this (a bad frame_id)
MAX_FRAME_ID = 2 ** 53       # frame ids are exact in float64 and their differences fit int64 (real ones ~1e10)


# --- configuration ------------------------------------------------------------------------

def _as_int(x: object) -> int | None:
    """An int from a JSON int (or an integral float); None for anything else (bools included)."""
    if isinstance(x, bool):
        return None
    if isinstance(x, int):
        return x
    if isinstance(x, float) and x.is_integer():
        return int(x)
    return None


def _check_config(gaps: str, max_gap: int, min_frames: int, fps: float,
                  speed_band: Sequence[float] | None) -> dict:
    if gaps not in GAPS:
        raise ValueError(f"gaps must be one of {GAPS}, got {gaps!r}")
    mg, mf = _as_int(max_gap), _as_int(min_frames)
    if mg is None or mg < 1:
        raise ValueError(f"max_gap must be an integer >= 1 (frames), got {max_gap!r}")
    if mf is None or mf < 1:
        raise ValueError(f"min_frames must be an integer >= 1, got {min_frames!r}")
    fps_f = folder.check_fps(fps)
    band = None
    if speed_band is not None:
        try:
            lo, hi = (float(v) for v in speed_band)
        except (TypeError, ValueError):
            raise ValueError(f"speed_band must be (lo, hi) in body heights/s or None, got {speed_band!r}") from None
        if not (math.isfinite(lo) and lo >= 0 and hi >= lo) or math.isnan(hi):
            raise ValueError(f"speed_band must satisfy 0 <= lo <= hi, got {speed_band!r}")
        band = (lo, hi)
    return {"gaps": gaps, "max_gap": mg, "min_frames": mf, "fps": fps_f, "speed_band": band}


# --- parsing: every problem becomes a DataError naming the file and the place ----------------

def _load(path: Path) -> dict:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise DataError(path, "file", "not found") from None
    except OSError as e:
        raise DataError(path, "file", f"cannot read: {e}") from e
    try:
        doc = json.loads(raw)
    except json.JSONDecodeError as e:
        raise DataError(path, f"line {e.lineno} column {e.colno}", f"not valid JSON: {e.msg}") from None
    except UnicodeDecodeError as e:
        raise DataError(path, "file", f"not UTF-8 text: {e}") from None
    except RecursionError:
        raise DataError(path, "file", "JSON nested too deeply") from None
    except ValueError as e:   # e.g. an integer of more than 4,300 digits (Python's int-string limit)
        raise DataError(path, "file", f"not valid JSON: {e}") from None
    if not isinstance(doc, dict):
        raise DataError(path, "top level", f"is a JSON {type(doc).__name__}, expected an object with "
                                           "'images' and 'annotations'")
    return doc


def _list(doc: dict, name: str, path: Path) -> list:
    if name not in doc:
        raise DataError(path, "top level", f"no {name!r} key (keys: {sorted(doc)[:10]}); "
                                           "not a PoseTrack annotation file?")
    v = doc[name]
    if not isinstance(v, list):
        raise DataError(path, name, f"is a JSON {type(v).__name__}, expected a list")
    return v


class _Images:
    """images[] indexed by id: video, frame index and file name of every image."""

    def __init__(self, images: list, path: Path):
        self.index: dict = {}
        self.video: list[str] = []
        self.name: list[str] = []
        fids: list[int | None] = []
        ids: list = []
        for i, im in enumerate(images):
            where = f"images[{i}]"
            if not isinstance(im, dict):
                raise DataError(path, where, f"is a JSON {type(im).__name__}, expected an object")
            if "id" not in im:
                raise DataError(path, where, "no 'id'")
            iid = im["id"]
            if isinstance(iid, bool) or not isinstance(iid, (int, str)):
                raise DataError(path, where, f"id {iid!r} is not an integer or a string")
            if iid in self.index:
                raise DataError(path, where, f"duplicate image id {iid!r} (also images[{self.index[iid]}])")
            fid = im.get("frame_id")
            fid_int = None if fid is None else _as_int(fid)
            if fid is not None and fid_int is None:
                raise DataError(path, where, f"frame_id {fid!r} is not an integer")
            if fid_int is not None and abs(fid_int) > MAX_FRAME_ID:
                raise DataError(path, where, f"frame_id {fid!r} is out of range (|frame_id| <= 2**53)")
            vid = im.get("vid_id")
            self.index[iid] = i
            ids.append(iid)
            fids.append(fid_int)
            self.video.append(path.stem if vid is None else str(vid))
            self.name.append("" if im.get("file_name") is None else str(im["file_name"]))
        # videos in order of first appearance; frame index per image (module docstring)
        by_video: dict[str, list[int]] = {}
        for i, v in enumerate(self.video):
            by_video.setdefault(v, []).append(i)
        self.video_order = {v: k for k, v in enumerate(by_video)}
        self.frame = [0] * len(images)
        self.order_kind: dict[str, str] = {}
        for v, idx in by_video.items():
            if all(fids[i] is not None for i in idx):
                for i in idx:
                    self.frame[i] = fids[i]
                self.order_kind[v] = "frame_id"
                continue
            if all(isinstance(ids[i], int) for i in idx):
                ranked = sorted(idx, key=lambda i: ids[i])
            else:
                ranked = sorted(idx, key=lambda i: (self.name[i], str(ids[i])))
            for r, i in enumerate(ranked):
                self.frame[i] = r
            self.order_kind[v] = "image order"


def _keypoint_error(path: Path, j: int, pos: int, value: object, problem: str) -> DataError:
    joint, comp = COCO17_NAMES[pos // 3], "xyv"[pos % 3]
    return DataError(path, f"annotations[{j}]", f"keypoints[{pos}] ({joint} {comp}) {problem}: {value!r}")


def _keypoint_array(rows: list[list], ann_index: list[int], path: Path) -> np.ndarray:
    """(N, 51) float64 from the keypoint lists; names the first value that is not a JSON number
    (``true`` included: Python's bool is an int) or not finite once cast to float32."""
    if not rows:
        return np.zeros((0, WIDTH))
    # one C-level pass over the types; only then may numpy convert (it would parse "12.5" and True)
    if not set(map(type, itertools.chain.from_iterable(rows))) <= {int, float}:
        for row, j in zip(rows, ann_index):
            for pos, v in enumerate(row):
                if type(v) not in (int, float):
                    raise _keypoint_error(path, j, pos, v, f"is a JSON {type(v).__name__}, expected a number")
    try:
        arr = np.array(rows, dtype=np.float64)
    except OverflowError:  # an int beyond float64
        for row, j in zip(rows, ann_index):
            for pos, v in enumerate(row):
                if not _fits_float(v):
                    raise _keypoint_error(path, j, pos, v, "is too large for a coordinate") from None
        raise
    _, bad = to_float32(arr)
    if bad.any():
        r, pos = np.argwhere(bad)[0]
        raise _keypoint_error(path, ann_index[r], int(pos), float(arr[r, pos]), nonfinite_problem(arr[r, pos]))
    return arr


def _fits_float(v: int | float) -> bool:
    try:
        float(v)
    except OverflowError:
        return False
    return True


def _bbox_median(boxes: list) -> list[float] | None:
    """Median [x, y, w, h] of a track's boxes. The bbox is optional and unused for the gait, so a
    malformed one only drops out of the median (checked per box only when the fast path fails)."""
    boxes = [b for b in boxes if b is not None]
    if not boxes:
        return None
    try:
        arr = np.array(boxes)
        ok = arr.ndim == 2 and arr.shape[1] == 4 and arr.dtype.kind in "fiu"
    except (ValueError, TypeError):
        ok = False
    if not ok:
        good = [b for b in boxes if isinstance(b, list) and len(b) == 4 and all(
            type(v) in (int, float) and _fits_float(v) for v in b)]
        if not good:
            return None
        arr = np.array(good, dtype=np.float64)
    arr = arr[np.isfinite(arr).all(axis=1)]
    return np.median(arr, axis=0).tolist() if len(arr) else None


# --- motion --------------------------------------------------------------------------------

def _motion(g: np.ndarray, m: np.ndarray, frames: np.ndarray, fps: float) -> tuple[float | None, float | None]:
    """(root speed in body heights/s, body height in px) of annotated rows; None where unmeasurable."""
    height = None
    ok = m.sum(axis=1) >= 2
    if ok.any():
        y = g[ok, :, 1]
        mm = m[ok]
        ext = np.where(mm, y, -np.inf).max(axis=1) - np.where(mm, y, np.inf).min(axis=1)
        h = float(np.median(ext))
        height = h if h > 0 else None
    pair = m[1:, 0] & m[:-1, 0]
    if height is None or not pair.any():
        return None, height
    step = np.diff(frames)[pair].astype(np.float64)
    disp = np.linalg.norm(g[1:, 0] - g[:-1, 0], axis=-1)[pair] / step
    return float(np.median(disp)) * fps / height, height


# --- readers -------------------------------------------------------------------------------

def _read_file(path: str | Path, *, gaps: str, max_gap: int, min_frames: int, fps: float,
               speed_band: tuple[float, float] | None) -> ReadResult:
    path = Path(path)
    doc = _load(path)
    images = _Images(_list(doc, "images", path), path)
    anns = _list(doc, "annotations", path)

    rows: list[list] = []
    ann_index: list[int] = []
    img_of: list[int] = []
    extra: list[tuple] = []  # (bbox, person_id) per kept annotation
    tracks: dict[tuple[str, int], list[int]] = {}
    seen: dict[tuple[str, int, int], int] = {}
    for j, a in enumerate(anns):
        where = f"annotations[{j}]"
        if not isinstance(a, dict):
            raise DataError(path, where, f"is a JSON {type(a).__name__}, expected an object")
        for field in ("image_id", "track_id", "keypoints"):
            if field not in a:
                raise DataError(path, where, f"no {field!r}")
        iid = a["image_id"]
        if isinstance(iid, bool) or not isinstance(iid, (int, str)):
            raise DataError(path, where, f"image_id {iid!r} is not an integer or a string")
        k = images.index.get(iid)
        if k is None:
            raise DataError(path, where, f"image_id {iid!r} is not in images[]")
        tid = _as_int(a["track_id"])
        if tid is None:
            raise DataError(path, where, f"track_id {a['track_id']!r} is not an integer")
        kp = a["keypoints"]
        if not isinstance(kp, list):
            raise DataError(path, where, f"keypoints is a JSON {type(kp).__name__}, expected a list of "
                                         f"{WIDTH} numbers (17 x [x, y, v])")
        if len(kp) != WIDTH:
            raise DataError(path, where, f"keypoints has {len(kp)} values, expected {WIDTH} (17 x [x, y, v])")
        video, frame = images.video[k], images.frame[k]
        dup = seen.get((video, tid, frame))
        if dup is not None:
            raise DataError(path, where, f"duplicate annotation: video {video!r} track {tid} frame {frame} "
                                         f"is also annotations[{dup}]")
        seen[(video, tid, frame)] = j
        tracks.setdefault((video, tid), []).append(len(rows))
        rows.append(kp)
        ann_index.append(j)
        img_of.append(k)
        pid = _as_int(a.get("person_id"))
        extra.append((a.get("bbox"), pid if pid is not None and pid >= 0 else None))

    arr = _keypoint_array(rows, ann_index, path).reshape(-1, 17, 3)
    gait_all, mask_all = from_coco17(arr[..., :2], arr[..., 2] > 0)  # v > 0 = visible
    frame_all = np.array([images.frame[k] for k in img_of], dtype=np.int64)

    records: list[GaitRecord] = []
    skipped: list[Skip] = []

    def skip(key: str, reason: str) -> None:
        skipped.append(Skip(str(path), key, reason))
        log.debug("%s: skipped %s: %s", path, key, reason)

    for (video, tid) in sorted(tracks, key=lambda vt: (images.video_order[vt[0]], vt[1])):
        idx = np.array(tracks[(video, tid)])
        idx = idx[np.argsort(frame_all[idx], kind="stable")]
        frames = frame_all[idx]
        if gaps == "split":
            pieces = np.split(np.arange(len(idx)), np.nonzero(np.diff(frames) > max_gap)[0] + 1)
        else:
            pieces = [np.arange(len(idx))]
        base = f"{video}_t{tid}"
        for part, p in enumerate(pieces):
            key = base if len(pieces) == 1 else f"{base}_part{part}"
            n = len(p)
            if n < min_frames:
                skip(key, f"track of {n} frame{'' if n == 1 else 's'}")
                continue
            rid, f = idx[p], frames[p]
            g, m = gait_all[rid], mask_all[rid]
            speed, height = _motion(g, m, f, fps)
            if speed_band is not None:
                lo, hi = speed_band
                if speed is None:
                    what = "body height" if height is None else "root speed"
                    skip(key, f"{what} not measurable (root not observed in two successive frames "
                              "or fewer than two joints observed)")
                    continue
                if not lo <= speed <= hi:
                    skip(key, f"root speed {speed:.2f} body heights/s outside [{lo}, {hi}]")
                    continue
            steps = np.diff(f)
            step = int(steps.min()) if len(steps) else 1
            uniform = bool(np.all(steps == step))
            rec_fps = fps / step
            if gaps == "mask":
                span = int(f[-1] - f[0]) + 1
                if span > MAX_FILL:
                    skip(key, f"track spans {span} frames, too long to fill with gaps='mask'")
                    continue
                grid = np.arange(f[0], f[-1] + 1)
                src = np.searchsorted(f, grid, side="right") - 1  # hold the previous annotated frame
                g = g[src]
                m = m[src] & (f[src] == grid)[:, None]
                f, step, uniform, rec_fps = grid, 1, True, fps
            pids = Counter(extra[r][1] for r in rid if extra[r][1] is not None)
            meta = {
                "video": video, "track_id": tid, "frame_ids": [int(x) for x in f],
                "frame_step": step, "uniform_step": uniform, "frame_order": images.order_kind[video],
                "first_image": images.name[img_of[rid[0]]], "last_image": images.name[img_of[rid[-1]]],
                "bbox_median": _bbox_median([extra[r][0] for r in rid]),
                "root_speed": speed, "body_height_px": height, "num_annotated": n,
            }
            if len(pieces) > 1:
                meta["part"] = part
            subject = video
            if pids:
                meta["person_id"] = pids.most_common(1)[0][0]
                subject = f"person{meta['person_id']}"
            records.append(GaitRecord(
                key=key, gait=check_gait(g, str(path), key, channels=2), mask=m, emotion=UNKNOWN_EMOTION,
                fps=rec_fps, subject=subject, sequence=video, source=str(path), meta=meta))
    return ReadResult(records, skipped)


def read_posetrack_file(path: str | Path, *, gaps: str = "split", max_gap: int = 1, min_frames: int = 2,
                        fps: float = 30.0, speed_band: Sequence[float] | None = None) -> ReadResult:
    """Read one PoseTrack JSON (one video, or several merged) into 2D track records.

    - ``gaps``: ``"split"`` (cut a track where annotated frames are more than ``max_gap`` apart;
      pieces get ``_part{k}``) or ``"mask"`` (one record on the frame grid, missing frames held
      and masked). Sparse val/test annotation: pass ``max_gap`` = the annotation step.
    - ``min_frames``: tracks/pieces with fewer annotated frames are skipped (``track of 1 frame``).
    - ``fps``: the video frame rate; rows every ``s`` frames get ``fps / s``.
    - ``speed_band``: ``(lo, hi)`` root speed in body heights/s (``WALKING_BAND``), or None.

    Raises DataError (file and place) for a broken file; see the module docstring.
    """
    cfg = _check_config(gaps, max_gap, min_frames, fps, speed_band)
    result = _read_file(path, **cfg)
    result.log_summary(str(path))
    return result


def list_posetrack_files(root: str | Path) -> list[Path]:
    """Every ``*.json`` under ``root``, recursively (``annotations/train|val|test/*.json``), sorted;
    symlinked folders are followed (``folder.list_files``)."""
    return _find_files(Path(root))[0]


def _find_files(rootp: Path) -> tuple[list[Path], list[Skip]]:
    """(the JSON files under ``rootp``, skips for broken symlinks); DataError where there is none."""
    _, files, broken_links = folder.list_folder(rootp, lambda name: name.endswith(".json"), expected=(
        "expected PoseTrack annotations (*.json, e.g. annotations/train|val|test/*.json)"))
    if not files:
        raise DataError(rootp, "folder", f"no *.json files found (recursively; {len(broken_links)} broken "
                                         "symbolic links); expected PoseTrack annotations such as "
                                         "annotations/train|val|test/*.json")
    return files, broken_links


def _in_split(path: str | Path, rootp: Path, split: str | None) -> bool:
    return split is None or str(split) in Path(path).relative_to(rootp).parts[:-1]


def read_posetrack_dir(root: str | Path, *, split: str | None = None, gaps: str = "split", max_gap: int = 1,
                       min_frames: int = 2, fps: float = 30.0, speed_band: Sequence[float] | None = None,
                       on_error: str = "raise", workers: int = 0, progress: bool = True,
                       cache_dir: str | Path | None = None) -> ReadResult:
    """Read every PoseTrack JSON under ``root`` (options as in ``read_posetrack_file``).

    - ``split``: only files below a folder of that name (``"train"``, ``"val"``, ...); None = all.
    - ``on_error``: ``"raise"`` stops at the first broken file; ``"skip"`` skips it
      (``Skip(path, place, problem)``) and keeps the others.
    - ``workers``: 0 = one process per CPU (serial below 8 files), 1 = serial, n = n processes.
    - ``cache_dir``: reuse a previous result with the same ``READER_VERSION``, options, root and
      input files (names and contents); None = no cache.

    Symlinked folders are followed; a broken symbolic link is ``Skip(link, "symlink", ...)``.

    A key that occurs in more than one file is prefixed with the file's path under ``root``.
    """
    cfg = _check_config(gaps, max_gap, min_frames, fps, speed_band)
    folder.check_on_error(on_error)
    rootp = Path(root)
    files, broken_links = _find_files(rootp)
    files = [f for f in files if _in_split(f, rootp, split)]
    broken_links = [s for s in broken_links if _in_split(s.path, rootp, split)]
    if not files:
        raise DataError(rootp, "folder", f"no *.json files below a folder named {split!r}")
    config = {**cfg, "speed_band": None if cfg["speed_band"] is None else list(cfg["speed_band"]),
              "split": split, "on_error": on_error}
    # bound at call time (not at import) so the reader can be instrumented in tests
    read_one = functools.partial(_read_file, **cfg)
    result = folder.read_folder("posetrack", READER_VERSION, read_one, files, rootp, config, on_error=on_error,
                                workers=workers, progress=progress, cache_dir=cache_dir,
                                listing_skips=broken_links)
    result.log_summary(str(rootp))
    return result
