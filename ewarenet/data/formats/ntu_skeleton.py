"""The NTU RGB+D ``.skeleton`` text format: tokenizer and parser (``parse_skeleton``).

On disk (``shared/specs/datasets.md``)::

    <numFrames>
    per frame:  <numBodies>                   (may be 0)
      per body: <bodyID clippedEdges handLeftConfidence handLeftState handRightConfidence
                 handRightState isRestricted leanX leanY trackingState>        (10 fields)
                <numJoints>                                                     (25)
                25 x <x y z depthX depthY colorX colorY orientationW orientationX
                      orientationY orientationZ trackingState>                  (12 fields)

``parse_skeleton`` returns the file's bodies grouped by ``bodyID`` (Kinect's 25 joints, camera
space); what becomes a record (denoising, the canonical skeleton) is ``formats.ntu``'s business.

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

numpy and the standard library only.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..records import DataError, nonfinite_problem, to_float32

NUM_NTU_JOINTS = 25
_INFO_FIELDS = ("bodyID", "clippedEdges", "handLeftConfidence", "handLeftState", "handRightConfidence",
                "handRightState", "isRestricted", "leanX", "leanY", "trackingState")
_JOINT_FIELDS = ("x", "y", "z", "depthX", "depthY", "colorX", "colorY", "orientationW", "orientationX",
                 "orientationY", "orientationZ", "trackingState")
_NF = len(_JOINT_FIELDS)
_LINES_PER_BODY = 2 + NUM_NTU_JOINTS  # info line, joint count, joints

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
