"""One table of the learned policies over training seeds, from navigation benchmark runs.

    python scripts/policy_seeds.py outputs/navigation/<day>/<run1> <run2> ... [--out seeds.md]

Each run is a ``python -m ewarenet.navigation.benchmark`` output folder (its ``episodes.csv``) whose
``ppo_*`` rows came from one trained policy each (``overrides={ppo_ewarenet: {path: ...}}``); the
policy's budget and seed are read from the ``note`` the benchmark writes for learned rows. Per
scenario and policy budget: success and person-collision rates of every seed, their mean and
spread over seeds, Wilson's 95 % interval of the episodes pooled over seeds and the pooled share of
episodes with a collision that was the robot's fault (``navigation/fault.py``) (seed-to-seed
spread is the larger uncertainty at a quick budget: read both). Other methods' rows (go_to_goal,
intent, ...) are reported once, pooled over the runs that hold them.
"""
from __future__ import annotations

import argparse
import csv
import re
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from ewarenet.navigation.metrics import wilson  # noqa: E402

BUDGET = re.compile(r"([\d,]+) training steps.*seed (\d+)")


def read(run: Path) -> list[dict]:
    path = run / "episodes.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a benchmark output folder (no episodes.csv)")
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def key_of(row: dict) -> tuple[str, int | None, int | None]:
    """(method, training steps, seed) for a learned row; (method, None, None) otherwise."""
    found = BUDGET.search(row.get("note") or "") if row["method"].startswith("ppo_") else None
    if row["method"].startswith("ppo_") and not found:
        raise ValueError(f"a {row['method']} row without its training budget in the note: {row.get('note')!r}")
    return (row["method"], int(found.group(1).replace(",", "")), int(found.group(2))) if found else (row["method"], None, None)


def rate(rows: list[dict], column: str) -> tuple[int, int]:
    v = [float(r[column]) for r in rows]
    return int(round(sum(v))), len(v)


def table(runs: list[Path]) -> str:
    cells: dict = defaultdict(list)                 # (scenario, method, steps) -> [(seed, rows)]
    for run in runs:
        groups = defaultdict(list)
        for row in read(run):
            groups[(row["scenario"],) + key_of(row)].append(row)
        for (sc, method, steps, seed), rows in groups.items():
            cells[(sc, method, steps)].append((seed, rows))
    lines = ["| scenario | method | budget | seeds | success % per seed | success % mean ± sd | success % pooled [95 %] "
             "| person collisions % per seed | collisions % pooled [95 %] | of which the robot's fault % pooled |",
             "|" + " --- |" * 10]
    for (sc, method, steps), per in sorted(cells.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2] or 0)):
        per = sorted(per, key=lambda p: -1 if p[0] is None else p[0])
        succ = [rate(rows, "success") for _, rows in per]
        coll = [rate(rows, "collision_person") for _, rows in per]
        fault = [rate(rows, "collision_robot_fault") for _, rows in per]
        s_pct = [100 * k / n for k, n in succ]
        pooled = lambda pairs: (sum(k for k, _ in pairs), sum(n for _, n in pairs))  # noqa: E731
        (sk, sn), (ck, cn), (fk, fn) = pooled(succ), pooled(coll), pooled(fault)
        slo, shi = wilson(sk, sn)
        clo, chi = wilson(ck, cn)
        seeds = ", ".join("-" if s is None else str(s) for s, _ in per)
        spread = f"{np.mean(s_pct):.0f} ± {np.std(s_pct):.0f}" if len(per) > 1 else f"{s_pct[0]:.0f}"
        lines.append(f"| {sc} | {method} | {'-' if steps is None else f'{steps:,}'} | {seeds} | "
                     f"{' / '.join(f'{p:.0f}' for p in s_pct)} | {spread} | {100 * sk / sn:.0f} [{100 * slo:.0f}, {100 * shi:.0f}] | "
                     f"{' / '.join(f'{100 * k / n:.0f}' for k, n in coll)} | {100 * ck / cn:.0f} [{100 * clo:.0f}, {100 * chi:.0f}] | "
                     f"{100 * fk / fn:.0f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", type=Path, nargs="+")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    text = table(args.runs)
    if args.out:
        args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
