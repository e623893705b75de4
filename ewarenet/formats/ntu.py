"""Reader for NTU RGB+D 60 / 120 ``.skeleton`` text files (Kinect v2, 25 joints, 30 fps).

On disk (``shared/specs/datasets.md``), one file per sample named ``SsssCcccPpppRrrrAaaa``
(setup, camera, performer, replication, action)::

    <numFrames>
    per frame:  <numBodies>                   (may be 0)
      per body: <bodyID clippedEdges handLeftConfidence handLeftState handRightConfidence
                 handRightState isRestricted leanX leanY trackingState>        (10 fields)
                <numJoints>                                                     (25)
                25 x <x y z depthX depthY colorX colorY orientationW orientationX
                      orientationY orientationZ trackingState>                  (12 fields)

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

Every format problem is a ``records.DataError`` naming the file and ``line N`` (1-based): a
truncated file (reported at its last line), a wrong joint or field count, a non-numeric field,
a count of more than 18 digits, a coordinate beyond float32 (finite as text, inf once cast),
fewer frames than announced, non-blank content after the announced frames, an empty file, and a
file whose frames hold no body at all (a sample with a missing skeleton). The body lines are
parsed in bulk with numpy, exactly (x, y, z equal ``float()`` of their text). The fields the
reader does not use (depth, colour, orientation; the info line's after ``bodyID``) are checked
for their count and their characters only: a line with anything but digits, ``.``, ``-``, ``+``,
``e``/``E`` and blanks is parsed field by field with ``float()`` and rejected if one fails, but a
malformed number made of those characters (``1-2``) in an unused field is not noticed.

numpy and the standard library only (tqdm for the folder progress bar when installed).
"""
from __future__ import annotations

import hashlib
import logging
import math
import re
from collections import Counter
from collections.abc import Collection, Iterable
from functools import partial
from pathlib import Path

import numpy as np

from ..records import (UNKNOWN_EMOTION, DataError, GaitRecord, ReadResult, Skip, check_gait, nonfinite_problem,
                       to_float32)
from ..skeleton import from_ntu25
from .folder import cached, check_on_error, list_files, read_files

log = logging.getLogger(__name__)

# Bump whenever the records this module produces change, so old caches are never reused.
READER_VERSION = 1

NUM_NTU_JOINTS = 25
# The standard NTU-60 cross-subject training performers and cross-view training cameras.
NTU_TRAIN_SUBJECTS: tuple[int, ...] = (1, 2, 4, 5, 8, 9, 13, 14, 15, 16, 17, 18, 19, 25, 27, 28, 31, 34, 35, 38)
NTU_TRAIN_CAMERAS: tuple[int, ...] = (2, 3)
# A059 walking towards each other, A060 walking apart from each other (both two-person).
WALKING_ACTIONS: tuple[int, ...] = (59, 60)

_STEM_RE = re.compile(r"S(\d{3})C(\d{3})P(\d{3})R(\d{3})A(\d{3})")
_NAME_FIELDS = ("setup", "camera", "performer", "replication", "action")
_EXAMPLE = "SsssCcccPpppRrrrAaaa.skeleton, e.g. S001C002P003R001A059.skeleton"
_INFO_FIELDS = ("bodyID", "clippedEdges", "handLeftConfidence", "handLeftState", "handRightConfidence",
                "handRightState", "isRestricted", "leanX", "leanY", "trackingState")
_JOINT_FIELDS = ("x", "y", "z", "depthX", "depthY", "colorX", "colorY", "orientationW", "orientationX",
                 "orientationY", "orientationZ", "trackingState")
_NF = len(_JOINT_FIELDS)
_LINES_PER_BODY = 2 + NUM_NTU_JOINTS  # info line, joint count, joints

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


# --- low-level parsing ----------------------------------------------------------------------

# The bulk parser converts plain decimals ([-]digits[.digits], at most _MAX_TOKEN characters)
# exactly: digits times fixed powers of ten (a small float64 matmul over exact integers), then
# one correctly rounded division. Anything else (exponents, '+', long tokens) takes the slow path.
_MAX_TOKEN = 17                       # 15 digits, a sign and a point
_MAX_MANTISSA_DIGITS = 15             # 10**15 < 2**53: every partial sum is an exact integer
_PAD = b"\n" * (_MAX_TOKEN + 4)       # so fixed-width gathers never run off the buffer
# Anything else on a line sends it to the slow path. Exponents and '+' are let through for the
# fields the reader does not use; in x, y, z and the tracking state the bulk parser rejects them.
_ALLOWED = b"0123456789.-+eE \t\r\n"
_ALLOWED_BYTE = np.zeros(256, bool)
_ALLOWED_BYTE[np.frombuffer(_ALLOWED, np.uint8)] = True
_COL16 = np.arange(_MAX_TOKEN, dtype=np.int16)[:, None]


class _Text:
    """The file as bytes plus the byte span of every line (without its newline)."""

    def __init__(self, path: Path, data: bytes):
        self.path, self.data, self.size = path, data, len(data)
        self.buf = np.frombuffer(data + _PAD, np.uint8)
        nl = np.flatnonzero(self.buf[: self.size] == 10)
        self.starts = np.concatenate(([0], nl + 1))
        self.ends = np.concatenate((nl, [self.size]))
        n = len(self.starts)
        while n and not self.line(n - 1).strip():  # the final newline and trailing blank lines
            n -= 1
        self.n = n
        self._st: np.ndarray | None = None

    def line(self, i: int) -> bytes:
        return self.data[self.starts[i]: self.ends[i]]

    def error(self, i: int, problem: str) -> DataError:
        return DataError(self.path, f"line {i + 1}", problem)

    @property
    def ws(self) -> np.ndarray:
        return self.buf <= 32          # blank, tab, CR, LF (and other control bytes)

    def token_starts(self, ws: np.ndarray) -> np.ndarray:
        if self._st is None:
            start = ~ws
            start[1:] &= ws[:-1]
            self._st = np.flatnonzero(start)
        return self._st


def _show(raw: bytes, limit: int = 40) -> str:
    s = raw.decode("ascii", "replace")
    return repr(s if len(s) <= limit else s[:limit] + "...")


_MAX_COUNT_DIGITS = 18  # fits int64; no real count comes close (it cannot exceed the file's lines)


def _count_line(text: _Text, i: int, what: str) -> int:
    s = text.line(i).strip()
    if not s.isdigit():  # bytes.isdigit: ASCII digits only, so no sign, no blank
        raise text.error(i, f"expected {what} (a non-negative integer), got {_show(s)}")
    if len(s) > _MAX_COUNT_DIGITS:   # before int(): Python refuses to convert over 4,300 digits
        raise text.error(i, f"{what} has {len(s)} digits ({_show(s)}); the file has only {text.n} lines")
    return int(s)


def _slow_info_line(text: _Text, i: int) -> bytes:
    """Check one body info line with exact diagnostics; return its bodyID."""
    fields = text.line(i).split()
    if len(fields) != len(_INFO_FIELDS):
        raise text.error(i, f"body info line: expected {len(_INFO_FIELDS)} fields ({' '.join(_INFO_FIELDS)}), "
                            f"got {len(fields)}")
    if not fields[0].isdigit():
        raise text.error(i, f"body info line: bodyID {_show(fields[0])} is not a non-negative integer")
    for k, tok in enumerate(fields[1:], start=1):
        try:
            float(tok)
        except ValueError:
            raise text.error(i, f"body info line: non-numeric field {_show(tok)} ({_INFO_FIELDS[k]}, "
                                f"field {k + 1} of {len(_INFO_FIELDS)})") from None
    return fields[0]


def _slow_count_line(text: _Text, i: int) -> None:
    nj = _count_line(text, i, "the number of joints")
    if nj != NUM_NTU_JOINTS:
        raise text.error(i, f"expected {NUM_NTU_JOINTS} joints, got {nj}")


def _slow_joint_line(text: _Text, i: int) -> tuple[float, float, float, int]:
    """Parse one joint line with exact diagnostics: (x, y, z, tracking state) or DataError."""
    toks = text.line(i).split()
    if len(toks) != _NF:
        hint = " (the file ends here: truncated)" if i + 1 == text.n and len(toks) < _NF else ""
        raise text.error(i, f"joint line: expected {_NF} fields ({' '.join(_JOINT_FIELDS)}), got {len(toks)}{hint}")
    vals = []
    for k, tok in enumerate(toks):
        try:
            vals.append(float(tok))
        except ValueError:
            raise text.error(i, f"joint line: non-numeric field {_show(tok)} ({_JOINT_FIELDS[k]}, "
                                f"field {k + 1} of {_NF})") from None
    for k in range(3):
        if not math.isfinite(vals[k]):
            raise text.error(i, f"joint line: non-finite coordinate {_JOINT_FIELDS[k]} = {_show(toks[k])}")
    if vals[-1] not in (0.0, 1.0, 2.0):
        raise text.error(i, f"joint line: tracking state {_show(toks[-1])} is not 0, 1 or 2")
    return vals[0], vals[1], vals[2], int(vals[-1])


def _has_tokens(text: _Text, st: np.ndarray, rows: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(index of each line's first token in ``st``, whether the line has exactly ``k`` tokens)."""
    ls, le = text.starts[rows], text.ends[rows]
    first = np.searchsorted(st, ls)
    last = first + (k - 1)
    ok = last < len(st)
    safe_last = np.where(ok, last, 0)
    ok &= st[safe_last] < le
    after = np.minimum(safe_last + 1, len(st) - 1)
    ok &= (safe_last + 1 >= len(st)) | (st[after] >= le)
    return np.where(ok, first, 0), ok


def _parse_numbers(buf: np.ndarray, s: np.ndarray, ln: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Plain decimals ``[-]digits[.digits]`` at byte offsets ``s`` with lengths ``ln`` ->
    (float64 values, parsed ok). Values are exact: float(token), as the slow path would give."""
    ok = (ln >= 1) & (ln <= _MAX_TOKEN)
    ln = np.where(ok, ln, 1)
    width = int(ln.max())
    cols = _COL16[:width]
    ch = buf[s + cols]                          # (width, M): column-major so reductions stay cheap
    inside = cols < ln.astype(np.int16)
    d = ch - np.uint8(48)
    dig = (d < 10) & inside
    dot = (ch == 46) & inside
    neg = ch[0] == 45
    ndig = dig.sum(axis=0, dtype=np.uint8)
    ndot = dot.sum(axis=0, dtype=np.uint8)
    # every character is a digit or the point, but a leading '-': a '-' or anything else
    # elsewhere leaves the count short
    ok &= (ndig + ndot + neg == ln) & (ndot <= 1) & (ndig > 0)
    # the point's column (or one past the last digit) fixes the power of ten of every column
    dpos = np.where(ndot > 0, (dot * cols.astype(np.uint8)).sum(axis=0, dtype=np.uint8), ln).astype(np.intp)
    frac = int(np.maximum(ln - 1 - dpos, 0)[ok].max()) if ok.any() else 0
    ok &= dpos + frac <= _MAX_MANTISSA_DIGITS
    dpos = np.where(ok, dpos, 0)
    kmax = int(dpos.max())             # only the point positions that occur need a weight row
    c = np.arange(width)
    # row k: the weights of a token whose point is in column k, as an integer mantissa with
    # `frac` fraction digits; 0 for the point's own column and for columns no token reaches
    e = np.arange(kmax + 1)[:, None] - c[None, :] + frac
    e = np.where(c[None, :] < np.arange(kmax + 1)[:, None], e - 1, e)
    weights = np.where((e >= 0) & (c[None, :] != np.arange(kmax + 1)[:, None]), 10.0 ** np.maximum(e, 0), 0.0)
    digits = (d * dig).astype(np.float64)
    val = np.take_along_axis(weights @ digits, dpos[None], axis=0)[0] / 10.0 ** frac
    val[neg] = -val[neg]
    return val, ok


def _parse_bodies(text: _Text, info_rows: list[int]) -> tuple[list[bytes], np.ndarray, np.ndarray]:
    """bodyIDs, x/y/z (B*25, 3) float64 and tracking states (B*25,) int8 of the bodies whose info
    lines are ``info_rows`` (0-based). Checks every info, count and joint line of those bodies:
    the bulk path vouches for most lines, every other line goes through the exact slow checkers,
    in file order, so the first bad line is the one reported."""
    buf = text.buf
    info = np.asarray(info_rows, dtype=np.int64)
    count = info + 1
    rows = (info[:, None] + 2 + np.arange(NUM_NTU_JOINTS)).reshape(-1)
    n = len(rows)
    ws = text.ws
    st = text.token_starts(ws)
    suspect: list[np.ndarray] = []

    if text.data.translate(None, _ALLOWED):  # rare: letters, commas, NUL bytes somewhere
        bad = np.flatnonzero(~_ALLOWED_BYTE[buf])
        suspect.append(np.unique(np.searchsorted(text.starts, bad, side="right") - 1))

    # info lines: 10 tokens, the first (bodyID) all digits
    ifirst, iok = _has_tokens(text, st, info, len(_INFO_FIELDS))
    id_s, id_e = st[ifirst], st[np.minimum(ifirst + 1, len(st) - 1)] - 1
    data = text.data
    ids = [data[a:b].rstrip() for a, b in zip(id_s.tolist(), id_e.tolist())]
    iok &= np.fromiter((x.isdigit() for x in ids), bool, len(ids))
    suspect.append(info[~iok])

    # count lines: exactly the token "25"
    cfirst, cok = _has_tokens(text, st, count, 1)
    t0 = st[cfirst]
    cok &= (buf[t0] == 50) & (buf[t0 + 1] == 53) & ws[t0 + 2]
    suspect.append(count[~cok])

    # joint lines: 12 tokens; x, y, z plain decimals each followed by one blank; state 0, 1 or 2
    jfirst, jok = _has_tokens(text, st, rows, _NF)
    tok = st[jfirst[:, None] + np.arange(4)] if len(st) >= 4 else np.zeros((n, 4), np.int64)
    s, nxt = tok[:, :3], tok[:, 1:]
    jok &= ~ws[nxt - 2].any(axis=1)
    vals, vok = _parse_numbers(buf, s.reshape(-1), (nxt - 1 - s).reshape(-1))
    jok &= vok.reshape(n, 3).all(axis=1)
    xyz = vals.reshape(n, 3)
    ts_pos = st[np.minimum(jfirst + (_NF - 1), len(st) - 1)]
    ts = buf[ts_pos].astype(np.int16) - 48
    jok &= (ts >= 0) & (ts <= 2) & ws[ts_pos + 1]
    suspect.append(rows[~jok])

    flagged = np.unique(np.concatenate(suspect))
    if len(flagged):
        # info, count and joint rows are each sorted, so a flagged line's role is a binary search
        for i in flagged.tolist():  # file order; raises at the first real problem
            k = int(np.searchsorted(info, i))
            if k < len(info) and info[k] == i:
                ids[k] = _slow_info_line(text, i)
                continue
            if k > 0 and count[k - 1] == i:
                _slow_count_line(text, i)
                continue
            r = int(np.searchsorted(rows, i))
            if r < n and rows[r] == i:
                x, y, z, t = _slow_joint_line(text, i)
                xyz[r] = (x, y, z)
                ts[r] = t
    return ids, xyz, ts.astype(np.int8)


def parse_skeleton(path: str | Path) -> dict:
    """Parse one ``.skeleton`` file, grouping bodies by ``bodyID``.

    Returns ``{"path": str, "num_frames": int, "bodies_per_frame": (F,) int32, "bodies": {...}}``
    where ``bodies`` maps each bodyID (the file's integer string) in order of first appearance to
    ``{"frames": (n,) int32 frame indices (0-based, increasing), "joints": (n, 25, 3) float32
    camera-space metres, "tracking": (n, 25) int8 joint tracking states, "line": int}`` (``line``:
    the 1-based line of its first body info line). Raises DataError (``line N``) on any format
    problem, including a file with no body in any frame; a truncated file is reported at its
    last line.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise DataError(p, "file", f"cannot read: {e}") from e
    text = _Text(p, data)
    n = text.n
    if n == 0:
        raise DataError(p, "line 1", "empty file (expected the number of frames)")
    num_frames = _count_line(text, 0, "the number of frames")
    if num_frames == 0:
        raise DataError(p, "line 1", "the file announces 0 frames")
    if num_frames > n - 1:       # every frame needs at least its body-count line: fail before allocating
        raise DataError(p, f"line {n}", f"file ends after {n} lines but announces {num_frames} frames (truncated)")

    info_rows: list[int] = []
    frame_of: list[int] = []
    per_frame = np.zeros(num_frames, np.int32)
    starts, ends = text.starts, text.ends
    i = 1
    try:
        for f in range(num_frames):  # one step per frame; the body lines are checked in bulk below
            if i >= n:
                raise DataError(p, f"line {n}", f"file ends after {f} of the {num_frames} announced frames "
                                                 f"(truncated)")
            nb = _count_line(text, i, f"the number of bodies in frame {f + 1}")
            end = i + 1 + _LINES_PER_BODY * nb
            if end > n:
                full = (n - i - 1) // _LINES_PER_BODY
                info_rows.extend(range(i + 1, i + 1 + _LINES_PER_BODY * full, _LINES_PER_BODY))
                frame_of.extend([f] * full)
                _truncated_body(text, i + 1 + _LINES_PER_BODY * full, f, num_frames, full, nb, info_rows)
            per_frame[f] = nb         # only now: a count beyond the file would overflow int32
            info_rows.extend(range(i + 1, end, _LINES_PER_BODY))
            frame_of.extend([f] * nb)
            i = end
    except DataError:
        if info_rows:  # a bad body line before the structural problem is the one to report
            _parse_bodies(text, info_rows)
        raise
    for k in range(i, n):
        if text.line(k).strip():
            raise text.error(k, f"unexpected content after the {num_frames} announced frames: "
                                f"{_show(text.line(k).strip())} (more frames than announced?)")
    if not info_rows:
        raise DataError(p, "line 1", f"no bodies in any frame (all {num_frames} frames announce 0 bodies; "
                                     f"a sample with a missing skeleton?)")

    ids, xyz, ts = _parse_bodies(text, info_rows)
    joints, bad = to_float32(xyz)
    if bad.any():  # finite in float64 (checked per line) but beyond float32
        k, c = np.argwhere(bad)[0]
        raise text.error(info_rows[k // NUM_NTU_JOINTS] + 2 + k % NUM_NTU_JOINTS,
                         f"joint line: coordinate {_JOINT_FIELDS[c]} = {float(xyz[k, c])!r} "
                         f"{nonfinite_problem(xyz[k, c])}")
    joints = joints.reshape(-1, NUM_NTU_JOINTS, 3)
    tracking = ts.reshape(-1, NUM_NTU_JOINTS)
    groups: dict[bytes, list[int]] = {}
    for k, bid in enumerate(ids):
        groups.setdefault(bid, []).append(k)
    frames_all = np.asarray(frame_of, np.int32)
    bodies = {}
    for bid, occ in groups.items():
        o = np.asarray(occ)
        fr = frames_all[o]
        dup = np.flatnonzero(np.diff(fr) == 0)
        if len(dup):
            k = occ[int(dup[0]) + 1]
            raise text.error(info_rows[k], f"bodyID {bid.decode()} appears twice in frame {frame_of[k] + 1}")
        bodies[bid.decode("ascii")] = {"frames": fr, "joints": joints[o], "tracking": tracking[o],
                                       "line": info_rows[occ[0]] + 1}
    return {"path": str(p), "num_frames": num_frames, "bodies_per_frame": per_frame, "bodies": bodies}


def _truncated_body(text: _Text, i: int, f: int, num_frames: int, b: int, nb: int, info_rows: list[int]) -> None:
    """The file ends inside body ``b`` (0-based) of frame ``f``: check what is there, then raise."""
    if info_rows:
        _parse_bodies(text, info_rows)
    n = text.n
    ctx = f"body {b + 1} of {nb} in frame {f + 1} of {num_frames}"
    if i < n:
        _slow_info_line(text, i)
    if i + 1 < n:
        _slow_count_line(text, i + 1)
    for k in range(i + 2, n):
        _slow_joint_line(text, k)
    where = "before" if i >= n else "after the info line of" if i + 1 >= n else \
        f"after joint {n - i - 2} of {NUM_NTU_JOINTS} of"
    raise DataError(text.path, f"line {n}", f"file ends {where} {ctx} (truncated)")


# --- one file -------------------------------------------------------------------------------

def _check_config(min_track_frames: int, spread_ratio: float, fps: float) -> tuple[int, float, float]:
    if isinstance(min_track_frames, bool) or not isinstance(min_track_frames, (int, np.integer)) \
            or min_track_frames < 1:
        raise ValueError(f"min_track_frames must be an integer >= 1, got {min_track_frames!r}")
    for name, v in (("spread_ratio", spread_ratio), ("fps", fps)):
        try:
            fv = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a positive number, got {v!r}") from None
        if not (math.isfinite(fv) and fv > 0):
            raise ValueError(f"{name} must be a positive number, got {v!r}")
    return int(min_track_frames), float(spread_ratio), float(fps)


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
    if not root.is_dir():
        state = "is not a folder" if root.exists() else "not found"
        raise DataError(root, "folder", f"{state}; expected NTU .skeleton files ({_EXAMPLE}), e.g. under "
                                        f"nturgb+d_skeletons/")
    kept: list[Path] = []
    misnamed: list[Path] = []
    seen: Counter = Counter()
    n_all = n_missing = 0
    files, broken_links = list_files(root, lambda name: name.endswith(".skeleton"))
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
    the root and the files' names and contents (``folder.cached``); ``None`` disables it.
    """
    check_on_error(on_error)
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

    def build() -> ReadResult:
        res = read_files(read_one, files, on_error=on_error, workers=workers, progress=progress,
                         desc="NTU skeletons")
        return res

    res = cached("ntu", READER_VERSION, config, files, rootp, cache_dir, build)
    extra = [Skip(str(m), "file", f"name is not an NTU sample name ({_EXAMPLE}); not read") for m in misnamed]
    extra += broken_links
    result = ReadResult(list(res.records), list(res.skipped) + extra)

    broken = [s for s in res.skipped if s.where == "file"]
    dropped = [s for s in res.skipped if s.where.startswith("body ")]
    frames = sum(int(m.group(1)) for s in dropped if (m := re.search(r"\((\d+) frames", s.reason)))
    why = Counter(s.reason.split(" (")[0] for s in dropped)
    log.log(logging.WARNING if broken or extra else logging.INFO,
            "%s: %d files read, %d records; %d files skipped (%d broken, %d misnamed, %d broken symlinks); "
            "%d bodies dropped (%d body-frames: %s)", rootp, len(files) - len(broken), len(result.records),
            len(broken) + len(extra), len(broken), len(misnamed), len(broken_links), len(dropped), frames,
            dict(why))
    return result
