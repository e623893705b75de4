"""The house: the package's top level is rooms, each room imports only the rooms it may
(ARCHITECTURE.md), and no module of ``ewarenet`` reaches itself through imports, lazy ones
(inside functions) included."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ewarenet"

# room -> the rooms it may import (itself always); ARCHITECTURE.md's "may import" column
MAY_IMPORT = {
    "contract": set(),
    "data": {"contract"},
    "models": {"data", "contract"},
    "export": {"models", "data", "contract"},
    "training": {"export", "models", "data", "contract"},
    "navigation": {"contract"},
    "perception": {"contract"},
}
# third-party packages a room never imports (anywhere in its files, lazily included)
NEVER = {
    "contract": {"lightning", "torchmetrics", "hydra", "omegaconf", "h5py", "gymnasium"},
    "data": {"torch", "lightning", "torchmetrics", "hydra", "omegaconf"},
    "models": {"lightning", "torchmetrics", "hydra", "omegaconf"},
    "export": {"lightning", "torchmetrics", "hydra", "omegaconf"},
    "navigation": {"lightning", "torchmetrics", "h5py"},
    "perception": {"lightning", "torchmetrics", "h5py"},
}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports_of(name: str) -> tuple[set[str], set[str]]:
    """(the ewarenet modules ``name`` imports, the top-level third-party packages it imports)."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    ours, theirs = set(), set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [(a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module
            targets = [(base, a.name) for a in node.names]
        else:
            continue
        for base, item in targets:
            if base.split(".")[0] != "ewarenet":
                theirs.add(base.split(".")[0])
            elif item and f"{base}.{item}" in MODULES:     # from package import submodule
                ours.add(f"{base}.{item}")
            else:
                ours.add(base)
    return ours, theirs


IMPORTS = {m: imports_of(m) for m in MODULES}          # each file parsed once
GRAPH = {m: ours - {m} for m, (ours, _) in IMPORTS.items()}


def room(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else ""


def test_the_top_level_holds_rooms_only():
    loose = sorted(p.name for p in PACKAGE.glob("*.py") if p.name != "__init__.py")
    assert not loose, f"modules at the top of ewarenet/ (put each in its room, ARCHITECTURE.md): {loose}"
    rooms = sorted(p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").is_file())
    assert set(rooms) <= set(MAY_IMPORT), f"rooms without a 'may import' rule: {sorted(set(rooms) - set(MAY_IMPORT))}"


def test_no_import_circle():
    cycles = strongly_connected(GRAPH)
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c + [c[0]]) for c in cycles)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_each_module_imports_only_the_rooms_it_may(name):
    here = room(name)
    if not here:
        return
    allowed = MAY_IMPORT[here] | {here}
    wrong = sorted(m for m in GRAPH[name] if room(m) not in allowed | {""})     # "": ewarenet itself (__version__)
    assert not wrong, f"{name} (room {here}, may import {sorted(allowed)}) imports {wrong}"
    banned = sorted(IMPORTS[name][1] & NEVER.get(here, set()))
    assert not banned, f"{name} (room {here}) imports {banned}"


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm: every group of two or more modules that reach each other."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_circle_finder_finds_circles():
    assert strongly_connected({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert strongly_connected({"a": {"b"}, "b": set()}) == []
