"""The emotion table: scripts/reproduce_emotion_table.sh's commands (DRY_RUN), evaluate.py on emotion
runs -> confusion matrices as PNGs linked from table.md, accuracy against window length, recall left
undefined for a class the scored set lacks, and transfer targets that are found, missing or wrong."""
import json
import os
import shlex
import subprocess

import numpy as np
import pandas as pd
import pytest
import torch
from omegaconf import OmegaConf

from ewarenet.training.datamodules.emotion import ViewDataset
from ewarenet.training.evaluation.emotion import (class_metrics_where_absent, confusion_from_text, confusion_text, transfer_dataset,
                                   transfer_set, window_dataset)
from ewarenet.data.records import GaitRecord, ReadResult
from tests.conftest import ROOT, compose_train

SCRIPT = ROOT / "scripts" / "reproduce_emotion_table.sh"
SMOKE = ["experiment=smoke", "trainer.max_epochs=1", "export=false", "logger=none"]
ALL_MODELS = "ecn_cpu,stgcn,affective,gait_heuristic"


# --- the script's commands ----------------------------------------------------------------------

def dry_run(tmp_path, **env) -> list[list[str]]:
    """The commands the script would run (DRY_RUN=1), each split into its words."""
    full = {**os.environ, "DRY_RUN": "1", "OUT": str(tmp_path / "out"), **env}
    res = subprocess.run(["bash", str(SCRIPT)], env=full, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    return [shlex.split(line) for line in res.stdout.splitlines() if line.startswith("python ")]


def args_of(cmd: list[str]) -> dict:
    return dict(a.split("=", 1) for a in cmd[2:] if "=" in a)


def test_dry_run_trains_every_model_and_seed_per_dataset_then_evaluates(tmp_path):
    cmds = dry_run(tmp_path, DATA_DIR=str(tmp_path / "nodata"))
    datasets = ["synthetic_varied"]
    *trains, evaluate = cmds
    assert [c[:3] for c in trains] == [["python", "train.py", "-m"]] * len(datasets)
    for data, cmd in zip(datasets, trains):
        a = args_of(cmd)
        assert (a["data"], a["model"], a["seed"], a["trainer.max_epochs"]) == (data, ALL_MODELS, "0,1,2", "10")
        assert a["hydra.sweep.dir"] == str(tmp_path / "out" / data) and "data.split" not in a
    assert evaluate[:2] == ["python", "evaluate.py"]
    e = args_of(evaluate)
    assert e["runs"] == "[" + ",".join(str(tmp_path / "out" / d) for d in datasets) + "]"
    assert e["window_lengths"] == "[15,30,45,75]" and e["transfer"] == "[ewalk,elmd,step_cvae]"
    dirs = [str(tmp_path / "nodata")] + (["../shared/data"] if (ROOT.parent / "shared" / "data").is_dir() else [])
    assert e["transfer_data_dirs"] == "[" + ",".join(dirs) + "]"
    assert e["hydra.run.dir"] == str(tmp_path / "out" / "evaluate")


def test_dry_run_adds_the_real_sets_present_and_the_kfold_protocol(tmp_path):
    data = tmp_path / "data"
    (data / "ewalk").mkdir(parents=True)
    (data / "step_cvae").mkdir()
    cmds = dry_run(tmp_path, DATA_DIR=str(data), DATASETS="synthetic", SPLIT="kfold", SEEDS="0", MODELS="ecn_cpu",
                   TRANSFER_DIRS=str(data), WINDOWS="")
    *trains, evaluate = cmds
    assert [args_of(c)["data"] for c in trains] == ["synthetic", "ewalk", "step_cvae"]     # no data/elmd: no row
    for cmd in trains:
        a = args_of(cmd)
        assert (a["data.split"], a["data.fold"], a["seed"]) == ("kfold", "0,1,2,3,4", "0")
        assert a["paths.data_dir"] == str(data)
    e = args_of(evaluate)
    assert e["runs"] == "[" + ",".join(str(tmp_path / "out" / d) for d in ("synthetic", "ewalk", "step_cvae")) + "]"
    assert e["window_lengths"] == "[]" and e["transfer_data_dirs"] == f"[{data}]"


@pytest.mark.parametrize("env, message", [({"SPLIT": "paper"}, "SPLIT must be holdout or kfold"),
                                          ({}, "already holds runs")])
def test_the_script_refuses_a_bad_split_and_an_output_holding_runs(tmp_path, env, message):
    (tmp_path / "out" / "synthetic").mkdir(parents=True)
    full = {**os.environ, "DRY_RUN": "1", "OUT": str(tmp_path / "out"), "DATASETS": "synthetic", **env}
    res = subprocess.run(["bash", str(SCRIPT)], env=full, capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and message in res.stderr and "python" not in res.stdout


# --- scoring pieces -----------------------------------------------------------------------------

def test_recall_of_a_class_the_set_lacks_is_undefined_and_left_out_of_balanced_accuracy():
    cm = np.array([[0, 0, 0, 0], [1, 3, 0, 0], [0, 0, 2, 2], [0, 0, 0, 0]])     # no happy, no neutral gaits
    m = class_metrics_where_absent(cm)
    assert np.isnan(m["emotion_recall_happy"]) and np.isnan(m["emotion_recall_neutral"])
    assert m["emotion_recall_sad"] == 0.75 and m["emotion_recall_angry"] == 0.5
    assert m["emotion_balanced_acc"] == pytest.approx(0.625)
    assert class_metrics_where_absent(np.eye(4, dtype=int) + 1) == {}              # every class present: as scored
    assert (confusion_from_text(confusion_text(cm)) == cm).all()
    with pytest.raises(ValueError, match="16 counts, got 3"):
        confusion_from_text("1 2 3")


def test_a_window_is_the_first_frames_of_each_gait_with_the_same_views():
    gaits = np.random.default_rng(0).normal(size=(3, 75, 16, 3)).astype(np.float32)
    test = ViewDataset(gaits, np.array([0, 1, 2]), [30, 110, 200, 300], jitter=False)
    win = window_dataset(test, 30)
    assert len(win) == len(test) == 12 and win[5]["gait"].shape == (30, 16, 3)
    assert torch.equal(win[5]["gait"], test[5]["gait"][:30])             # rotation about the same first root
    assert (win[5]["target"], win[5]["angle"]) == (test[5]["target"], test[5]["angle"])
    with pytest.raises(ValueError, match="window_lengths must be >= 1"):
        window_dataset(test, 0)


def _records(shapes, emotions):
    rng = np.random.default_rng(1)
    return ReadResult([GaitRecord(f"g{i}", rng.normal(size=s).astype(np.float32), emotion=e)
                       for i, (s, e) in enumerate(zip(shapes, emotions))])


def test_a_transfer_set_keeps_labelled_gaits_and_is_seen_as_the_run_saw_its_data():
    t = transfer_set("other", "somewhere", _records([(20, 16, 3), (40, 16, 3), (30, 16, 3)], [0, -1, 3]))
    assert len(t.gaits) == 2 and t.unlabelled == 1 and list(t.emotions) == [0, 3]
    assert all(np.allclose(g[0, 0], 0) for g in t.gaits)                 # first root at the origin, as ecn.pt has it
    assert t.describe(4) == "somewhere: 2 labelled gaits x 4 views, 1 unlabelled left out"
    views = dict(gait_length=75, view_angles=[30, 110, 200, 300], seed=0)
    ds = transfer_dataset(t, project_2d=False, model_channels=3, **views)
    assert len(ds) == 8 and ds[7]["gait"].shape == (75, 16, 3) and ds[7]["emotion"] == 3
    flat = transfer_dataset(t, project_2d=True, model_channels=2, **views)      # a 2D run's camera views
    assert flat[0]["gait"].shape == (75, 16, 2)
    assert "the model takes C = 3 but the run's views of 3D gaits have C = 2" in \
        transfer_dataset(t, project_2d=True, model_channels=3, **views)
    flat_data = transfer_set("flat", "there", _records([(20, 16, 2)], [1]))
    assert "flat gaits have C = 2" in transfer_dataset(flat_data, project_2d=False, model_channels=3, **views)
    with pytest.raises(ValueError, match="nowhere holds no labelled gaits"):
        transfer_set("none", "nowhere", _records([(20, 16, 3)], [-1]))


def test_transfer_targets_that_are_missing_are_noted_and_non_emotion_configs_refused(tmp_path):
    from evaluate import read_transfer_targets

    targets, notes = read_transfer_targets(OmegaConf.create({"transfer": ["elmd"],
                                                             "transfer_data_dirs": [str(tmp_path)]}))
    assert targets == [] and notes == [f"elmd: no elmd folder in transfer_data_dirs ['{tmp_path}']"]
    with pytest.raises(ValueError, match=r"'synthetic_walks' \(conf/data/synthetic_walks.yaml\) is not an emotion"):
        read_transfer_targets(OmegaConf.create({"transfer": ["synthetic_walks"], "transfer_data_dirs": [str(tmp_path)]}))


# --- evaluate.py on two tiny runs -----------------------------------------------------------------

@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    from train import train

    base = tmp_path_factory.mktemp("emotion_table")
    for seed in (0, 1):
        train(compose_train(base / "sweep" / str(seed), [*SMOKE, f"seed={seed}"]))
    return base / "sweep"


@pytest.mark.slow        # two smoke trainings
def test_emotion_table_has_confusion_pictures_and_accuracy_against_window_length(two_runs, tmp_path):
    from evaluate import evaluate

    out = tmp_path / "eval"
    table = evaluate(OmegaConf.create({"runs": [str(two_runs)], "checkpoint": "best", "split": "test",
                                       "batch_size": 64, "out_dir": str(out), "window_lengths": [15, 75],
                                       "transfer": ["elmd"], "transfer_data_dirs": [str(tmp_path / "nowhere")]}))
    assert len(table) == 1
    row = table.iloc[0]
    runs = pd.read_csv(out / "runs.csv")
    for _, r in runs.iterrows():
        cm = confusion_from_text(r["confusion"])
        n_test = len(json.loads((two_runs / str(r["seed"]) / "split.json").read_text())["keys"]["test"])
        assert cm.sum() == 4 * n_test                                  # every test gait x 4 views
        assert np.trace(cm) / cm.sum() == pytest.approx(r["emotion_acc"], abs=1e-6)   # the task's own accuracy
        # the full 75-frame window is the test gait itself; 15 frames is a different input
        assert r["emotion_acc@75"] == pytest.approx(r["emotion_acc"], abs=1e-6)
        assert 0 <= r["emotion_acc@15"] <= 1
    summed = sum(confusion_from_text(c) for c in runs["confusion"])
    assert (confusion_from_text(row["confusion"]) == summed).all()
    assert row["emotion_acc@15_mean"] == pytest.approx(runs["emotion_acc@15"].mean())
    md = (out / "table.md").read_text()
    png = next(p for p in out.glob("confusion_*.png"))
    assert f"]({png.name})" in md and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| emotion_acc@15 | emotion_acc@75 |" in md
    assert "Not scored:\n- elmd: no elmd folder" in md                    # a transfer target found nowhere


def test_a_transfer_section_shows_undefined_recall_as_a_dash():
    from ewarenet.training.evaluation.tables import aggregate, to_markdown

    base = {"kind": "emotion", "data": "synthetic", "model": "ecn_cpu", "experiment": None, "config_hash": "h",
            "seed": 0, "fold": None, "selected_on_reported_split": False}
    cm = np.array([[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 3, 0], [0, 0, 2, 2]])
    rows = [{**base, "split": "test", "emotion_acc": 0.7, "emotion_recall_happy": 0.9},
            {**base, "split": "all labelled", "scored_on": "ewalk", "scored_from": "x/ewalk: 2 labelled gaits x 4 views",
             "emotion_acc": 0.625, "emotion_recall_happy": 0.0, "confusion": confusion_text(cm),
             **class_metrics_where_absent(cm)}]
    md = to_markdown(aggregate(rows))
    own, transfer = md.split("## trained on synthetic → scored on ewalk (emotion; x/ewalk: 2 labelled gaits x 4 views)")
    assert "## synthetic (emotion, test split)" in own and "| ecn_cpu | - | test | 70.0 ± 0.0 |" in own
    line = next(x for x in transfer.splitlines() if x.startswith("| ecn_cpu"))
    # acc, balanced acc (mean of angry 3/4 and neutral 2/4), happy recall undefined, not the 0 it was scored
    assert line.startswith("| ecn_cpu | - | all labelled | 62.5 ± 0.0 | 62.5 ± 0.0 | - |")
    assert "confusion_synthetic_on_ewalk_ecn_cpu_-_all-labelled_h.png" in transfer
