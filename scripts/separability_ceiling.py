"""How separable the synthetic emotions are: a linear discriminant on the walkers' TRUE style parameters.

    python scripts/separability_ceiling.py                  # the shipped emotion data, seed 0
    python scripts/separability_ceiling.py --seeds 0 1 2 3 4
    python scripts/separability_ceiling.py seed=1 ecn.data.source.n=8000   # any train.py override
    python scripts/separability_ceiling.py --data synthetic_varied          # = data@ecn.data=synthetic_varied

The emotion network's accuracy is compared with this figure, so it is measured on the SAME split:
the config is ``conf/train.yaml`` composed as ``python train.py <overrides>`` composes it, the data
are its emotion stage's (``ecn.data``, the shipped synthetic walkers), the split is the one that
data module makes for that seed (walkers split by subject). The discriminant (shared covariance,
class priors from training) is fit on the training split's style vectors and scored on the split
the network's test figures come from. The style parameters (``synthetic.STYLE_NAMES``: speed,
cadence, arm swing, ...) are what the gaits are generated from, before any body or gait-phase
variation, so this is about the best a classifier of the gaits can do: a ceiling, not a target.
With ``--data`` another synthetic emotion config is the emotion stage's data (``synthetic_varied``:
the grounded style table, ``source.style``); its capture randomisation (``source.capture``) only
makes the gaits harder to read, never the style vectors, so the ceiling stays an upper bound.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("EWARENET_ROOT", str(ROOT))

from ewarenet.data.synthetic import STYLE_NAMES  # noqa: E402


def lda_accuracy(x_train: np.ndarray, y_train: np.ndarray, x_test: np.ndarray, y_test: np.ndarray) -> float:
    """Accuracy of a linear discriminant (Gaussian classes with one pooled covariance)."""
    classes = np.unique(y_train)
    mu = np.stack([x_train[y_train == c].mean(0) for c in classes])
    centred = x_train - mu[np.searchsorted(classes, y_train)]
    cov = centred.T @ centred / len(centred) + 1e-9 * np.eye(x_train.shape[1])
    w = np.linalg.solve(cov, mu.T)                                   # (features, classes)
    prior = np.log(np.array([np.mean(y_train == c) for c in classes]))
    score = x_test @ w - 0.5 * np.sum(mu.T * w, 0) + prior
    return float(np.mean(classes[score.argmax(1)] == y_test))


def compose(overrides: list[str]):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return hydra_compose("train", overrides=overrides)


def ceiling(overrides: list[str]) -> dict:
    """The ceiling on the emotion stage's data and split for ``python train.py <overrides>``."""
    import hydra

    cfg = compose(overrides)
    dm = hydra.utils.instantiate(cfg.ecn.data)
    dm.setup()
    records = {r.key: r for r in dm.source().records}
    missing = [k for k, r in records.items() if "style" not in r.meta]
    if missing:
        raise ValueError(f"{dm.name}: the ceiling needs the synthetic walkers' true style parameters; "
                         f"{len(missing)} gaits have none (e.g. {missing[0]}); use --data synthetic "
                         f"(data@ecn.data=synthetic) or another synthetic emotion config")

    def xy(split):
        recs = [records[k] for k in dm.split_keys[split]]
        return (np.array([[r.meta["style"][s] for s in STYLE_NAMES] for r in recs], np.float64),
                np.array([r.emotion for r in recs]), {r.subject for r in recs})

    (xa, ya, train_subjects), (xb, yb, test_subjects) = xy("train"), xy(dm.test_split)
    if train_subjects & test_subjects:      # only with split_by=key: the ceiling is then not a held-out one
        print(f"warning: {len(train_subjects & test_subjects)} walkers are in both training and "
              f"{dm.test_split} (split_by={dm.split_by})", file=sys.stderr)
    return {"accuracy": lda_accuracy(xa, ya, xb, yb), "seed": int(cfg.seed), "split": dm.test_split,
            "split_by": dm.split_by, "train_gaits": len(ya), "test_gaits": len(yb),
            "test_walkers": len(test_subjects), "gaits": len(records), "data": dm.name,
            "test_keys": list(dm.split_keys[dm.test_split])}


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 epilog="other arguments: train.py overrides (key=value)")
    ap.add_argument("--seeds", type=int, nargs="+", help="run seeds (the split's); default: the config's")
    ap.add_argument("--data", help="the emotion stage's data config (data@ecn.data=...); default: train.yaml's")
    args, overrides = ap.parse_known_args(argv)
    if args.data:
        overrides = [f"data@ecn.data={args.data}", *overrides]
    runs = [ceiling([*overrides, f"seed={s}"]) for s in args.seeds] if args.seeds else [ceiling(overrides)]
    for r in runs:
        print(f"separability ceiling: {100 * r['accuracy']:.1f} % (seed {r['seed']}; LDA on the true style "
              f"parameters of {r['data']}, fit on {r['train_gaits']} training gaits, scored on the "
              f"{r['test_gaits']} {r['split']} gaits of {r['test_walkers']} walkers, split_by={r['split_by']})")
    if len(runs) > 1:
        acc = 100 * np.array([r["accuracy"] for r in runs])
        print(f"over seeds {' '.join(str(r['seed']) for r in runs)}: {acc.mean():.1f} ± {acc.std(ddof=1):.1f} % "
              f"(range {acc.min():.1f}-{acc.max():.1f})")
    return runs


if __name__ == "__main__":
    main()
