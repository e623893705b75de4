"""Emotion accuracy against window length: re-test trained emotion runs on windows of L frames.

    python scripts/emotion_lengths.py RUN_DIR [RUN_DIR ...] [--lengths 15 30 45 60 75] [--out lengths.json]

Each run's best checkpoint is scored on its own test split (the split rebuilt from its config.yaml
and checked against its split.json, as evaluate.py does) with ``data.eval_frames = L``: every test
gait is cut to its centred L-frame window, which the network loops to its ``gait_length`` as it does
at deployment (the forecaster's gate sees 30 observed frames). Prints a markdown table (emotion
accuracy, balanced accuracy) with one row per run and one column per L. ``scripts/emotion_lengths.sh``
trains the two runs of the README's comparison (75-frame cycles vs ``data.crop_frames=[30,75]``).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("EWARENET_ROOT", str(ROOT))

from ewarenet.training.evaluation.runs import load_run, pick_checkpoint, test_metrics  # noqa: E402
from ewarenet.training.evaluation.emotion import test_emotion  # noqa: E402

METRICS = ("emotion_acc", "emotion_balanced_acc")


def score(run: Path, frames: int, batch_size: int = 256) -> dict:
    """Test metrics of ``run``'s best checkpoint on its test split cut to ``frames``-frame windows."""
    _, datamodule, task = load_run(run, pick_checkpoint(run, "best"), batch_size, {"eval_frames": int(frames)})
    res, _ = test_emotion(task, datamodule.test_dataloader())
    return test_metrics(res)


def table(results: dict[str, dict[int, dict]], lengths: list[int]) -> str:
    head = "| run | " + " | ".join(f"{m} @ L={n}" for m in METRICS for n in lengths) + " |"
    rows = [head, "|" + "---|" * (1 + len(METRICS) * len(lengths))]
    for run, by_length in results.items():
        rows.append(f"| {run} | " + " | ".join(f"{100 * by_length[n][m]:.1f}" for m in METRICS for n in lengths) + " |")
    return "\n".join(rows)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path, help="emotion run directories (config.yaml, metrics.json, checkpoints/)")
    p.add_argument("--lengths", nargs="+", type=int, default=[15, 30, 45, 60, 75])
    p.add_argument("--out", type=Path, default=None, help="also write the figures as json here")
    args = p.parse_args(argv)
    results = {str(run): {n: score(run, n) for n in args.lengths} for run in args.runs}
    print(table(results, args.lengths))
    if args.out:
        args.out.write_text(json.dumps(results, indent=1))
    return results


if __name__ == "__main__":
    main()
