"""The cross-domain rows on the real samples (../shared/data; skipped where absent): a model trained
on the synthetic walkers, scored on every labelled gait of STEP's CVAE gaits and of the EWalk sample,
read through their data configs (labels and key conventions as those configs define them)."""
import os

import hydra
import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from ewarenet.training.evaluation.emotion import confusion_from_text
from ewarenet.data.skeleton import EMOTIONS
from tests.conftest import compose_train

SMOKE = ["experiment=smoke", "trainer.max_epochs=1", "export=false", "logger=none"]


def labelled_per_emotion(train_cfg, data: str, data_dir) -> np.ndarray:
    """Gaits per emotion as train.py's data=<data> reads them (all in one count, whatever the split)."""
    dm = hydra.utils.instantiate(train_cfg([f"data={data}", f"paths.data_dir={data_dir}"], name=data).data)
    dm.setup()
    counts = dm.report["emotion_counts_per_split"]
    return np.array([sum(c[e] for c in counts.values()) for e in EMOTIONS])


@pytest.mark.slow        # a smoke training
def test_runs_trained_on_synthetic_are_scored_on_every_labelled_gait_of_the_real_samples(
        shared_data, train_cfg, tmp_path):
    from evaluate import evaluate
    from train import train

    train(compose_train(tmp_path / "runs" / "0", SMOKE))
    out = tmp_path / "eval"
    table = evaluate(OmegaConf.create({
        "runs": [str(tmp_path / "runs")], "checkpoint": "best", "split": "test", "batch_size": 64,
        "out_dir": str(out), "transfer": ["step_cvae", "ewalk"],
        "transfer_data_dirs": [str(tmp_path / "empty"), str(shared_data)]}))      # the first holds neither
    runs = pd.read_csv(out / "runs.csv")
    assert sorted(runs["scored_on"].fillna("-")) == ["-", "ewalk", "step_cvae"]
    for target, gaits in (("step_cvae", 40), ("ewalk", 3)):       # 20 of STEP's 60 are Emo0/Emo4: no label
        r = runs[runs["scored_on"] == target].iloc[0]
        cm = confusion_from_text(r["confusion"])
        per_emotion = labelled_per_emotion(train_cfg, target, shared_data)
        assert per_emotion.sum() == gaits
        assert (cm.sum(1) == 4 * per_emotion).all()                 # every labelled gait x the 4 views, once
        assert r["emotion_acc"] == pytest.approx(np.trace(cm) / cm.sum(), abs=1e-6)
        for i, e in enumerate(EMOTIONS):
            recall = r[f"emotion_recall_{e}"]
            if per_emotion[i]:
                assert recall == pytest.approx(cm[i, i] / cm[i].sum(), abs=1e-6)
            else:
                assert np.isnan(recall)                            # ewalk's sample has no happy, no sad gait
        present = [cm[i, i] / cm[i].sum() for i in range(4) if per_emotion[i]]
        assert r["emotion_balanced_acc"] == pytest.approx(np.mean(present), abs=1e-6)
        assert 0 <= r["view_acc"] <= 1 and r["split"] == "all labelled"
        assert r["scored_from"].startswith(f"{os.path.relpath(shared_data / target)}: {gaits} labelled gaits x 4 views")
    md = (out / "table.md").read_text()
    assert "## trained on synthetic → scored on step_cvae" in md and "40 labelled gaits x 4 views" in md
    assert "## trained on synthetic → scored on ewalk" in md and "3 labelled gaits x 4 views" in md
    assert len(table) == 3 and len(list(out.glob("confusion_synthetic_on_*.png"))) == 2
