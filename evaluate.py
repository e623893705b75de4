"""Evaluate trained runs and aggregate them into ``table.md`` / ``table.csv``.

Every checkpoint is re-evaluated from its run's resolved ``config.yaml`` (same data, same split,
same seed), so a table never depends on numbers copied by hand. Runs that differ only in their
seed form one row: mean +- std over seeds, with the seeds and the config hash listed; the best
mean in each metric column is marked in bold.
"""
from __future__ import annotations

import json
import logging
import os
from pathlib import Path

os.environ.setdefault("EWARENET_ROOT", str(Path(__file__).resolve().parent))

import hydra  # noqa: E402
import lightning as L  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from omegaconf import DictConfig, OmegaConf  # noqa: E402

log = logging.getLogger("evaluate")

# metric columns, in table order, and whether higher is better
METRICS = {
    "emotion_acc": True, "emotion_balanced_acc": True, "view_acc": True,
    "emotion_recall_happy": True, "emotion_recall_sad": True, "emotion_recall_angry": True,
    "emotion_recall_neutral": True,
}


def find_runs(entries) -> list[tuple[Path, Path | None]]:
    """(run directory, explicit checkpoint or None) for every entry; sweeps are searched recursively."""
    found = []
    for e in entries:
        p = Path(str(e))
        if p.suffix == ".ckpt":
            if not p.is_file():
                raise FileNotFoundError(f"no checkpoint {p}")
            found.append((p.resolve().parent.parent, p))
        elif (p / "config.yaml").is_file():
            found.append((p, None))
        elif p.is_dir():
            runs = sorted(c.parent for c in p.rglob("config.yaml") if (c.parent / "checkpoints").is_dir())
            if not runs:
                raise FileNotFoundError(f"{p} holds no run directories (config.yaml + checkpoints/)")
            found += [(r, None) for r in runs]
        else:
            raise FileNotFoundError(f"{p} is neither a run directory, a sweep directory nor a .ckpt file")
    return found


def pick_checkpoint(run: Path, which: str) -> Path:
    if which == "last":
        path = run / "checkpoints" / "last.ckpt"
    else:
        m = json.loads((run / "metrics.json").read_text()) if (run / "metrics.json").is_file() else {}
        best = m.get("best_checkpoint")
        cands = [run / best] if best else sorted((run / "checkpoints").glob("best-*.ckpt"))
        path = cands[-1] if cands else run / "missing-best.ckpt"
    if not path.is_file():
        raise FileNotFoundError(f"{run}: no {which} checkpoint ({path})")
    return path


def evaluate_run(run: Path, ckpt: Path, split: str, batch_size: int) -> dict:
    cfg = OmegaConf.load(run / "config.yaml")
    cfg.data.eval_batch_size = batch_size
    datamodule = hydra.utils.instantiate(cfg.data)
    task_cls = hydra.utils.get_class(cfg.model._target_)
    task = task_cls.load_from_checkpoint(str(ckpt), map_location="cpu")
    trainer = L.Trainer(accelerator="cpu", devices=1, logger=False, enable_progress_bar=False,
                        enable_model_summary=False, enable_checkpointing=False)
    loader_fn = datamodule.val_dataloader if split == "val" else datamodule.test_dataloader
    datamodule.setup("test")
    (res,) = trainer.test(task, dataloaders=loader_fn(), verbose=False)
    choices = cfg.get("choices", {}) or {}
    row = {"data": choices.get("data") or cfg.data.get("name"), "model": choices.get("model") or cfg.model._target_,
           "experiment": choices.get("experiment"), "seed": int(cfg.seed), "run": str(run), "checkpoint": str(ckpt),
           "split": datamodule.test_split if split == "test" else "val"}
    from train import config_hash

    row["config_hash"] = config_hash(cfg)
    row.update({k.split("/", 1)[1]: float(v) for k, v in res.items() if k.startswith("test/") and k != "test/loss"})
    return row


def aggregate(rows: list[dict]) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    metrics = [m for m in METRICS if m in df.columns]
    keys = ["data", "model", "experiment", "config_hash", "split"]
    df["experiment"] = df["experiment"].fillna("-")
    out = []
    for key, g in df.groupby(keys, sort=True, dropna=False):
        r = dict(zip(keys, key))
        r["n"] = len(g)
        r["seeds"] = " ".join(str(s) for s in sorted(g["seed"]))
        for m in metrics:
            v = g[m].to_numpy(dtype=float)
            r[f"{m}_mean"] = float(v.mean())
            r[f"{m}_std"] = float(v.std(ddof=1)) if len(v) > 1 else 0.0
        out.append(r)
    return pd.DataFrame(out)


def to_markdown(table: pd.DataFrame) -> str:
    metrics = [m for m in METRICS if f"{m}_mean" in table.columns]
    head = ["data", "model", "experiment", "split", *metrics, "n", "seeds", "config"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    best = {}
    for m in metrics:
        col = table[f"{m}_mean"]
        best[m] = col.max() if METRICS[m] else col.min()
    for _, r in table.iterrows():
        cells = [str(r["data"]), str(r["model"]), str(r["experiment"]), str(r["split"])]
        for m in metrics:
            s = f"{100 * r[f'{m}_mean']:.1f} ± {100 * r[f'{m}_std']:.1f}"
            cells.append(f"**{s}**" if len(table) > 1 and np.isclose(r[f"{m}_mean"], best[m]) else s)
        cells += [str(r["n"]), str(r["seeds"]), f"`{r['config_hash']}`"]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("Percentages, mean ± sample std over seeds (0 with one seed); bold = best mean per column. "
                 "Each checkpoint was chosen on validation only.")
    return "\n".join(lines) + "\n"


def evaluate(cfg: DictConfig) -> pd.DataFrame:
    if not cfg.runs:
        raise ValueError("nothing to evaluate: pass runs=[<run dir | sweep dir | .ckpt>, ...]")
    rows = []
    for run, ckpt in find_runs(cfg.runs):
        ckpt = ckpt or pick_checkpoint(run, cfg.checkpoint)
        log.info("evaluating %s", ckpt)
        rows.append(evaluate_run(run, ckpt, cfg.split, int(cfg.batch_size)))
    out = Path(cfg.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(out / "runs.csv", index=False)
    table = aggregate(rows)
    table.to_csv(out / "table.csv", index=False)
    md = to_markdown(table)
    (out / "table.md").write_text(md)
    print(md)
    log.info("wrote %s and %s", out / "table.md", out / "table.csv")
    return table


@hydra.main(version_base="1.3", config_path="conf", config_name="evaluate")
def main(cfg: DictConfig) -> None:
    evaluate(cfg)


if __name__ == "__main__":
    main()
