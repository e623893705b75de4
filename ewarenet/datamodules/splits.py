"""Seeded, group-wise splits: every group (gait, subject, sequence or video) lands in exactly one split,
so no gait - and none of its rotations or windows - is ever in two splits."""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

# the paper's protocol has no test split: its 'test' figures are on the 10% validation split
SPLIT_PROTOCOLS: dict[str, dict[str, float]] = {
    "holdout": {"train": 0.8, "val": 0.1, "test": 0.1},
    "paper": {"train": 0.9, "val": 0.1, "test": 0.0},
}


def plain(x):
    """Mappings and sequences (e.g. OmegaConf containers from Hydra) -> dicts and lists, so a split
    config can be written to JSON and compared."""
    if isinstance(x, Mapping):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, Sequence) and not isinstance(x, str):
        return [plain(v) for v in x]
    return x


def resolve_fractions(split: str | Mapping[str, float]) -> dict[str, float]:
    if isinstance(split, str):
        if split not in SPLIT_PROTOCOLS:
            raise ValueError(f"unknown split protocol {split!r}; known: {sorted(SPLIT_PROTOCOLS)}")
        return dict(SPLIT_PROTOCOLS[split])
    fr = {k: float(split.get(k, 0.0)) for k in ("train", "val", "test")}
    extra = set(split) - set(fr)
    if extra or min(fr.values()) < 0 or abs(sum(fr.values()) - 1.0) > 1e-6 or fr["train"] <= 0 or fr["val"] <= 0:
        raise ValueError(f"split fractions must be train/val/test >= 0 summing to 1 with train, val > 0; got {dict(split)}")
    return fr


def split_groups(groups: Sequence[str], fractions: Mapping[str, float], seed: int) -> dict[str, np.ndarray]:
    """Indices of the items in each split, assigning whole groups. Deterministic for a seed and the
    *set* of group ids (not their order). Each split with a positive fraction gets >= 1 group."""
    groups = np.asarray([str(g) for g in groups])
    uniq = np.unique(groups)                         # sorted: independent of item order
    if len(uniq) < sum(f > 0 for f in fractions.values()):
        raise ValueError(f"{len(uniq)} groups cannot fill splits {dict(fractions)}")
    order = np.random.default_rng(seed).permutation(len(uniq))
    n = len(uniq)
    n_val = max(1, round(fractions["val"] * n)) if fractions["val"] > 0 else 0
    n_test = max(1, round(fractions["test"] * n)) if fractions["test"] > 0 else 0
    n_train = n - n_val - n_test
    if n_train < 1:
        raise ValueError(f"{n} groups leave no training group for splits {dict(fractions)}")
    names = np.empty(n, dtype=object)
    names[order[:n_train]] = "train"
    names[order[n_train:n_train + n_val]] = "val"
    names[order[n_train + n_val:]] = "test"
    of_item = dict(zip(uniq, names))
    assigned = np.array([of_item[g] for g in groups])
    return {s: np.flatnonzero(assigned == s) for s in ("train", "val", "test")}
