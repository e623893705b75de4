"""Reader for NTU RGB+D 60 / 120 ``.skeleton`` text files (Kinect v2, 25 joints, 30 fps).

On disk (``shared/specs/datasets.md``), one file per sample named ``SsssCcccPpppRrrrAaaa``
(setup, camera, performer, replication, action); the layout is in ``formats.ntu_skeleton``.

What the reader does with it:

- Bodies are grouped by ``bodyID`` across frames; the slot order inside a frame is not identity.
- Kinect's spurious bodies are dropped, and reported in ``ReadResult.skipped`` (``where`` =
  ``"body <id>"``), never silently: tracks seen in fewer than ``min_track_frames`` frames (the
  usual denoising drops tracks of <= 11 frames), and bodies wider than tall in most frames
  (x-spread > ``spread_ratio`` * y-spread over the 25 joints in more than half of their frames).
  Every other track is kept; the reader does not pick "the two main actors".
- One ``GaitRecord`` per kept track, in camera space, metres, with the global trajectory kept
  (the popular 2s-AGCN / mmaction2 preprocessing subtracts the spine every frame and erases it;
  forecasting needs it). ``T`` spans the track's first to last frame; frames inside that span
  where the body is absent are masked all-False and hold the coordinates of the last observed
  frame, so no NaN ever leaves the reader. A joint with tracking state 0 (not tracked) is
  unobserved in the mask; 1 (inferred) and 2 (tracked) are observed.

The text format itself (tokenizer, parser, every ``line N`` diagnostic) is ``formats.ntu_skeleton``;
this module is the reader: sample names, body selection, the mapping onto the canonical skeleton
and reading folders.

numpy and the standard library only (tqdm for the folder progress bar when installed).
"""
from __future__ import annotations

import hashlib
import logging
import re
from collections import Counter
from collections.abc import Collection, Iterable
from functools import partial
from pathlib import Path

import numpy as np

from ..records import UNKNOWN_EMOTION, DataError, GaitRecord, ReadResult, Skip, check_gait
from ..skeleton import from_ntu25
from . import folder
# parse_skeleton is looked up here at call time, so tests can count the parses
from .ntu_skeleton import NUM_NTU_JOINTS, parse_skeleton  # noqa: F401 - NUM_NTU_JOINTS: this module's API

log = logging.getLogger(__name__)

# Bump whenever the records this module produces change, so old caches are never reused.
READER_VERSION = 1

# The standard NTU-60 cross-subject training performers and cross-view training cameras.
NTU_TRAIN_SUBJECTS: tuple[int, ...] = (1, 2, 4, 5, 8, 9, 13, 14, 15, 16, 17, 18, 19, 25, 27, 28, 31, 34, 35, 38)
NTU_TRAIN_CAMERAS: tuple[int, ...] = (2, 3)
# A059 walking towards each other, A060 walking apart from each other (both two-person).
WALKING_ACTIONS: tuple[int, ...] = (59, 60)

_STEM_RE = re.compile(r"S(\d{3})C(\d{3})P(\d{3})R(\d{3})A(\d{3})")
_NAME_FIELDS = ("setup", "camera", "performer", "replication", "action")
_EXAMPLE = "SsssCcccPpppRrrrAaaa.skeleton, e.g. S001C002P003R001A059.skeleton"

# --- names --------------------------------------------------------------------------------

def parse_ntu_name(path: str | Path) -> dict[str, int]:
    """``{"setup", "camera", "performer", "replication", "action"}`` from a sample file name.

    The name must be ``SsssCcccPpppRrrrAaaa`` with the ``.skeleton`` extension or none;
    anything else is a DataError naming the file.
    """
    p = Path(path)
    name = p.name
    stem = name[: -len(".skeleton")] if name.endswith(".skeleton") else name
    m = _STEM_RE.fullmatch(stem)
    if m is None:
        raise DataError(p, "file", f"name {name!r} is not an NTU sample name ({_EXAMPLE})")
    return {k: int(v) for k, v in zip(_NAME_FIELDS, m.groups())}


def _stem_of(name: str) -> str | None:
    stem = name[: -len(".skeleton")] if name.endswith(".skeleton") else name
    return stem if _STEM_RE.fullmatch(stem) else None


# --- one file -------------------------------------------------------------------------------

def _check_config(min_track_frames: int, spread_ratio: float, fps: float) -> tuple[int, float, float]:
    if isinstance(min_track_frames, bool) or not isinstance(min_track_frames, (int, np.integer)) \
            or min_track_frames < 1:
        raise ValueError(f"min_track_frames must be an integer >= 1, got {min_track_frames!r}")
    return int(min_track_frames), folder.check_positive("spread_ratio", spread_ratio), folder.check_fps(fps)


def _fill_span(frames: np.ndarray, gait: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lay a track on its first..last frame span; absent frames hold the last observed pose, unobserved."""
    pos = frames - frames[0]
    span = int(pos[-1]) + 1
    if span == len(frames):
        return gait, mask
    src = np.full(span, -1, np.int64)
    src[pos] = np.arange(len(frames))
    np.maximum.accumulate(src, out=src)   # index of the last observed frame (the first frame is observed)
    present = np.zeros(span, bool)
    present[pos] = True
    return gait[src], mask[src] & present[:, None]


def read_ntu_file(path: str | Path, *, min_track_frames: int = 12, spread_ratio: float = 0.8,
                  fps: float = 30.0) -> ReadResult:
    """Read one NTU ``.skeleton`` file: one record per kept body track (module docstring).

    ``gait`` ``(T, 16, 3)`` float32 camera-space metres (global trajectory kept), ``mask``
    ``(T, 16)`` bool; ``key`` ``<stem>_b<bodyID>``, ``subject`` ``P<performer:03d>``, ``sequence``
    the stem, ``emotion`` -1, ``meta`` the name fields plus ``body_id``, ``first_frame`` (0-based
    frame of the file where the track starts), ``n_bodies_in_file`` (distinct bodyIDs before
    denoising) and ``n_bodies_kept``. Dropped tracks are ``Skip(path, "body <id>", reason)``.
    A malformed file raises DataError.
    """
    min_track_frames, spread_ratio, fps = _check_config(min_track_frames, spread_ratio, fps)
    p = Path(path)
    name = parse_ntu_name(p)
    stem = p.name[: -len(".skeleton")] if p.name.endswith(".skeleton") else p.name
    parsed = parse_skeleton(p)
    bodies = parsed["bodies"]
    records: list[GaitRecord] = []
    skipped: list[Skip] = []
    for bid, body in bodies.items():
        where = f"body {bid}"
        nfr = len(body["frames"])
        if nfr < min_track_frames:
            skipped.append(Skip(str(p), where, f"short track ({nfr} frames)"))
            continue
        j = body["joints"]
        x_spread = j[..., 0].max(axis=1) - j[..., 0].min(axis=1)
        y_spread = j[..., 1].max(axis=1) - j[..., 1].min(axis=1)
        wide = int(np.count_nonzero(x_spread > spread_ratio * y_spread))
        if wide > 0.5 * nfr:  # a person is taller than wide; Kinect ghosts (furniture, walls) are not
            skipped.append(Skip(str(p), where, f"implausible spread ({nfr} frames; x-spread > {spread_ratio:g} "
                                               f"x y-spread in {wide})"))
            continue
        gait, mask = from_ntu25(j, body["tracking"])
        gait, mask = _fill_span(body["frames"], gait, mask)
        meta = dict(name, body_id=bid, first_frame=int(body["frames"][0]), n_bodies_in_file=len(bodies))
        records.append(GaitRecord(key=f"{stem}_b{bid}", gait=check_gait(gait, str(p), where), mask=mask,
                                  emotion=UNKNOWN_EMOTION, fps=fps, subject=f"P{name['performer']:03d}",
                                  sequence=stem, source=str(p), meta=meta))
    for r in records:
        r.meta["n_bodies_kept"] = len(records)
    for s in skipped:
        log.debug("%s: dropped %s: %s", p, s.where, s.reason)
    return ReadResult(records, skipped)


# --- folders --------------------------------------------------------------------------------

def read_missing_list(path: str | Path) -> set[str]:
    """Sample stems from NTU's ``NTU_RGBD_samples_with_missing_skeletons.txt`` (one a line).

    Blank lines, surrounding blanks and a ``.skeleton`` suffix are tolerated; lines that are not
    sample names (headers, comments) are ignored with a debug log. A missing file is a DataError.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise DataError(p, "file", "missing-skeleton list not found") from None
    except OSError as e:
        raise DataError(p, "file", f"cannot read the missing-skeleton list: {e}") from e
    stems: set[str] = set()
    for k, line in enumerate(text.splitlines(), start=1):
        s = line.strip().lstrip("\ufeff").strip()
        if not s:
            continue
        stem = _stem_of(s)
        if stem is None:
            log.debug("%s: line %d is not a sample name, ignored: %r", p, k, s[:60])
            continue
        stems.add(stem)
    return stems


def _check_actions(actions: Iterable[int] | None) -> tuple[int, ...] | None:
    if actions is None:
        return None
    if isinstance(actions, (int, np.integer)):
        actions = (actions,)
    out = []
    for a in actions:
        if isinstance(a, bool) or not isinstance(a, (int, np.integer)):
            raise ValueError(f"actions must be integers (59 for A059), got {a!r}")
        out.append(int(a))
    if not out:
        raise ValueError("actions is empty; give None to read every action")
    return tuple(sorted(set(out)))


def _scan(root: Path, actions: tuple[int, ...] | None, missing: Collection[str]):
    """(kept files, misnamed files, number of .skeleton files, number excluded as missing, actions
    seen, skips for broken symlinks)."""
    _, files, broken_links = folder.list_folder(root, lambda name: name.endswith(".skeleton"), expected=(
        f"expected NTU .skeleton files ({_EXAMPLE}), e.g. under nturgb+d_skeletons/"))
    kept: list[Path] = []
    misnamed: list[Path] = []
    seen: Counter = Counter()
    n_all = n_missing = 0
    for f in files:
        n_all += 1
        stem = _stem_of(f.name)
        if stem is None:
            misnamed.append(f)
            continue
        action = int(stem[-3:])
        seen[action] += 1
        if actions is not None and action not in actions:
            continue
        if stem in missing:
            n_missing += 1
            continue
        kept.append(f)
    return kept, misnamed, n_all, n_missing, seen, broken_links


def _actions_text(actions: tuple[int, ...] | None) -> str:
    return "all actions" if actions is None else "actions " + ", ".join(f"A{a:03d}" for a in actions)


def _listed(rootp: Path, acts: tuple[int, ...] | None,
            missing: Collection[str]) -> tuple[list[Path], list[Path], list[Skip]]:
    kept, misnamed, n_all, n_missing, seen, broken_links = _scan(rootp, acts, missing)
    if misnamed:
        log.warning("%s: %d .skeleton files are not named like NTU samples (%s) and are left out: %s",
                    rootp, len(misnamed), _EXAMPLE, [m.name for m in misnamed[:5]])
    if not kept:
        found = ", ".join(f"A{a:03d} x{c}" for a, c in sorted(seen.items())[:12]) or "none"
        raise DataError(rootp, "folder", f"no .skeleton files for {_actions_text(acts)}: found {n_all} .skeleton "
                                         f"files (actions: {found}), {n_missing} of the wanted ones excluded as "
                                         f"missing skeletons, {len(misnamed)} not named like {_EXAMPLE}, "
                                         f"{len(broken_links)} broken symbolic links")
    return kept, misnamed, broken_links


def list_ntu_files(root: str | Path, actions: Iterable[int] | None = WALKING_ACTIONS,
                   missing: Collection[str] | None = None) -> list[Path]:
    """Every ``*.skeleton`` under ``root`` (recursive, symlinked folders followed) of the given
    actions (``None``: all), less the stems in ``missing``; sorted by path. Files not named like
    NTU samples are left out with a warning. A missing folder, or one with no matching file,
    raises DataError.
    """
    return _listed(Path(root), _check_actions(actions), set(missing or ()))[0]


def read_ntu_dir(root: str | Path, *, actions: Iterable[int] | None = WALKING_ACTIONS,
                 missing_list: str | Path | None = None, min_track_frames: int = 12,
                 spread_ratio: float = 0.8, fps: float = 30.0, on_error: str = "raise", workers: int = 0,
                 progress: bool = True, cache_dir: str | Path | None = None) -> ReadResult:
    """Read every NTU sample under ``root`` (recursive) of ``actions`` (default: the walking
    classes A059/A060; ``None``: all) with ``read_ntu_file``'s options.

    ``missing_list``: the published missing-skeleton list; its samples are not read.
    ``on_error``: ``"raise"`` stops at the first broken file with its DataError; ``"skip"`` keeps
    going and reports each broken file as ``Skip(path, "file", "line N: problem")``. Dropped bodies
    are ``Skip(path, "body <id>", reason)`` with their frame count in the reason; files not named
    like samples are ``Skip(path, "file", ...)`` and broken symbolic links ``Skip(link, "symlink",
    ...)`` in either mode (symlinked folders are followed: ``folder.list_files``). ``workers``: see
    ``folder.read_files``. ``cache_dir``: cache keyed by ``READER_VERSION``, this configuration,
    the root and the files' names and contents (``folder.cached``); ``None`` disables it. A key
    that occurs in more than one file (one sample in two folders) is prefixed with the file's path
    under ``root`` (``folder.unique_keys``).
    """
    folder.check_on_error(on_error)
    min_track_frames, spread_ratio, fps = _check_config(min_track_frames, spread_ratio, fps)
    acts = _check_actions(actions)
    rootp = Path(root)
    missing = set() if missing_list is None else read_missing_list(missing_list)
    files, misnamed, broken_links = _listed(rootp, acts, missing)
    config = {
        "actions": None if acts is None else list(acts),
        "missing": None if missing_list is None
        else hashlib.sha1("\n".join(sorted(missing)).encode()).hexdigest(),
        "min_track_frames": min_track_frames,
        "spread_ratio": spread_ratio,
        "fps": fps,
        "on_error": on_error,  # a "skip" result (broken files left out) must not answer a "raise" call
    }
    read_one = partial(read_ntu_file, min_track_frames=min_track_frames, spread_ratio=spread_ratio, fps=fps)
    extra = [Skip(str(m), "file", f"name is not an NTU sample name ({_EXAMPLE}); not read") for m in misnamed]
    extra += broken_links
    result = folder.read_folder("ntu", READER_VERSION, read_one, files, rootp, config, on_error=on_error,
                                workers=workers, progress=progress, cache_dir=cache_dir, listing_skips=extra,
                                desc="NTU skeletons")
    _log_summary(rootp, result, len(files), len(misnamed), len(broken_links))
    return result


def _log_summary(rootp: Path, result: ReadResult, n_files: int, n_misnamed: int, n_broken_links: int) -> None:
    """One line: files read and skipped (broken, misnamed, broken links), bodies dropped and why."""
    n_listing = n_misnamed + n_broken_links          # the listing's skips come last
    own = result.skipped[:len(result.skipped) - n_listing]
    broken = [s for s in own if s.where == "file"]
    dropped = [s for s in own if s.where.startswith("body ")]
    frames = sum(int(m.group(1)) for s in dropped if (m := re.search(r"\((\d+) frames", s.reason)))
    why = Counter(s.reason.split(" (")[0] for s in dropped)
    log.log(logging.WARNING if broken or n_listing else logging.INFO,
            "%s: %d files read, %d records; %d files skipped (%d broken, %d misnamed, %d broken symlinks); "
            "%d bodies dropped (%d body-frames: %s)", rootp, n_files - len(broken), len(result.records),
            len(broken) + n_listing, len(broken), n_misnamed, n_broken_links, len(dropped), frames, dict(why))
