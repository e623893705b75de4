"""What a robot trusts before it loads a file: content hashes, and folders only its own user writes.

A TorchScript ``.pt`` is a program: ``torch.jit.load`` runs code the file holds (a module's
``__setstate__`` can read and write files) before anything can be checked. So a ``.pt`` is loaded
only when its SHA-256 is pinned: by the caller (``sha256=``, from a source the caller trusts), or by
the ``SHA256SUMS`` file beside it, which the export writes for every artifact (the format of
``sha256sum``: ``<hex>  <file name>`` per line, so ``sha256sum -c SHA256SUMS`` checks a folder by
hand). A file whose hash differs, or that no hash pins, is refused before a byte of it runs.
``SHA256SUMS`` guards against a file swapped or corrupted on its own; whoever can write the folder
can write ``SHA256SUMS`` too, so for files from elsewhere pin the hash yourself or load the
``.onnx`` twin (ONNX is data, run by ONNX Runtime's own operators).

``newest_owned`` is how the navigation benchmark picks "the newest artifact / policy" when none is
named: only among files that the current user owns, in folders no other user can write.
numpy-free, standard library only.
"""
from __future__ import annotations

import hashlib
import logging
import os
import re
import stat
from pathlib import Path

log = logging.getLogger(__name__)

SUMS = "SHA256SUMS"
MAX_SUMS_BYTES = 1 << 20           # a SHA256SUMS larger than this is not one the export wrote
_LINE = re.compile(r"^([0-9a-f]{64}) [ *](.+)$")


class UntrustedFile(ValueError):
    """A file that is not loaded: no pinned hash, or not the file the hash pins."""


def sha256_file(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_sums(folder: str | Path) -> dict[str, str]:
    """file name -> SHA-256 from ``<folder>/SHA256SUMS`` ({} where there is none)."""
    path = Path(folder) / SUMS
    if not path.is_file():
        return {}
    if path.stat().st_size > MAX_SUMS_BYTES:
        raise UntrustedFile(f"{path}: {path.stat().st_size} bytes, more than a SHA256SUMS of this project holds "
                            f"({MAX_SUMS_BYTES}); refusing to read it")
    sums = {}
    for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
        if not line.strip():
            continue
        found = _LINE.match(line.strip())
        if not found or "/" in found.group(2):
            raise UntrustedFile(f"{path}: line {number}: expected '<64 hex digits>  <file name>', got {line[:80]!r}")
        sums[found.group(2)] = found.group(1)
    return sums


def record(path: str | Path) -> str:
    """Pin ``path``'s current content in the ``SHA256SUMS`` beside it; returns the hash."""
    path = Path(path)
    sums = read_sums(path.parent)
    sums[path.name] = sha256_file(path)
    text = "".join(f"{h}  {name}\n" for name, h in sorted(sums.items()))
    tmp = path.parent / f".{SUMS}.tmp"
    tmp.write_text(text)
    os.replace(tmp, path.parent / SUMS)
    return sums[path.name]


def verify(path: str | Path, sha256: str | None = None, *, what: str = "a .pt") -> str:
    """The file's SHA-256 if it is the one pinned (``sha256``, else the ``SHA256SUMS`` beside it);
    otherwise UntrustedFile, saying why and what to do."""
    path = Path(path)
    if sha256 is not None and not re.fullmatch(r"[0-9a-fA-F]{64}", str(sha256)):
        raise UntrustedFile(f"{path}: sha256 must be 64 hexadecimal digits, got {str(sha256)[:80]!r}")
    pinned, source = (str(sha256).lower(), "the sha256 given") if sha256 is not None else \
        (read_sums(path.parent).get(path.name), str(path.parent / SUMS))
    if pinned is None:
        raise UntrustedFile(
            f"{path}: refusing to load {what} whose SHA-256 nobody pinned: loading TorchScript runs the code it "
            f"holds. {path.parent / SUMS} does not list {path.name}. If you trust this file, pass its hash "
            f"(sha256=...) or pin the folder (python -m ewarenet.contract.integrity pin {path.parent}); for files "
            "from elsewhere prefer the .onnx twin")
    actual = sha256_file(path)
    if actual != pinned:
        raise UntrustedFile(f"{path}: SHA-256 {actual} is not the one pinned by {source} ({pinned}): the file "
                            "changed since it was pinned; refusing to load it")
    return actual


def owned_by_me(path: Path, root: Path) -> bool:
    """Whether ``path`` and every folder from it up to ``root`` belong to the current user and are
    writable by nobody else (no group or other write bit)."""
    uid = os.geteuid() if hasattr(os, "geteuid") else None
    try:
        root = root.resolve()
        p = path.resolve()
        while True:
            st = p.stat()
            if (uid is not None and st.st_uid != uid) or st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
                return False
            if p == root or p.parent == p:
                return True
            p = p.parent
    except OSError:
        return False


def newest_owned(root: str | Path, pattern: str) -> Path | None:
    """The newest file (by modification time) under ``root`` matching ``pattern`` that the current
    user owns in folders only it can write; None where there is none. Passed-over files are logged."""
    root = Path(root)
    if not root.is_dir():
        return None
    found = sorted(root.glob(pattern), key=lambda p: p.stat().st_mtime)
    for path in reversed(found):
        if owned_by_me(path, root):
            return path
        log.warning("not picking %s: it, or a folder above it, belongs to another user or others can write it", path)
    return None


def main(argv: list[str] | None = None) -> int:
    """``python -m ewarenet.contract.integrity pin <folder> [...]``: pin every .pt / .onnx in the
    folders (you vouch for them); ``check <folder> [...]``: verify every pinned file."""
    import sys

    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) < 2 or args[0] not in ("pin", "check"):
        print("usage: python -m ewarenet.contract.integrity pin|check <folder> [<folder> ...]", file=sys.stderr)
        return 2
    bad = 0
    for folder in map(Path, args[1:]):
        if args[0] == "pin":
            for path in sorted([*folder.glob("*.pt"), *folder.glob("*.onnx")]):
                print(f"{record(path)}  {path}")
            continue
        for name in sorted(read_sums(folder)):
            try:
                verify(folder / name)
                print(f"{folder / name}: OK")
            except (UntrustedFile, OSError) as ex:
                bad += 1
                print(f"{folder / name}: FAILED ({ex})")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
