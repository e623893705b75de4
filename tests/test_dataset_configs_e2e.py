"""The README's forecasting commands on format-exact generated files: data=ntu (cross-subject
split) and data=posetrack (2D, with the 2D emotion network) through train.py, end to end."""
import json
from pathlib import Path

import pytest

from tests.test_formats_ntu import ID_A, ID_B, walker as ntu_walker, write_skeleton
from tests.test_formats_posetrack import walker as pt_walker, write_posetrack

pytestmark = pytest.mark.slow


def _ntu_corpus(root: Path) -> Path:
    # performers 1, 2 train (NTU's cross-subject list), 3, 6 test; 70-frame A059/A060 pair walks
    for p in (1, 2, 3, 6):
        for r, action in ((1, 59), (2, 60)):
            a = ntu_walker(70, (-1.5, 0.0, 3.0), (1.5, 0.0, 3.0), phase=p)
            b = ntu_walker(70, (1.5, 0.05, 3.6), (-1.5, 0.05, 3.6), phase=p + 1.0)
            frames = [[(ID_A, a[t]), (ID_B, b[t])] for t in range(70)]
            write_skeleton(root / "nturgb+d_skeletons" / f"S001C001P{p:03d}R{r:03d}A{action:03d}.skeleton", frames)
    return root


def test_ntu_config_through_train(train_cfg, tmp_path):
    from train import train

    root = _ntu_corpus(tmp_path / "ntu")
    cfg = train_cfg(["data=ntu", f"data.source.root={root}", "data.source.cache_dir=null", "data.source.workers=1",
                     "data.source.progress=false", "model=constant_velocity", "data.split.val=0.5"])
    metrics = train(cfg)
    split = json.loads((Path(cfg.paths.output_dir) / "split.json").read_text())
    test_subjects = {k.split("P")[1][:3] for k in split["keys"]["test"]}
    assert test_subjects == {"003", "006"} and split["split"]["train_subjects"][0] == "P001"
    assert metrics["test"]["test/mpjpe@30"] > 0 and split["read"]["records"] == 16


def posetrack_corpus(root: Path) -> list[str]:
    """Six 60-frame PoseTrack18 videos of two walkers under ``root``; the overrides that read them
    with the smoke_intent experiment."""
    for v in range(6):
        tracks = {t: pt_walker(range(60), 200 + 300 * t, 600, 300, speed_bh=0.8) for t in range(2)}
        video = {"vid": f"{v + 1:06d}", "nframes": 60, "tracks": tracks}
        write_posetrack(root / "annotations" / "train" / f"{video['vid']}_mpii_train.json", [video])
    return ["experiment=smoke_intent", "data=posetrack", "~data.source.n", "~data.source.frames",
            f"data.source.root={root}", "data.source.cache_dir=null", "data.source.workers=1",
            "data.source.progress=false", "data.stride=10"]


def test_posetrack_config_through_train_with_2d_emotion(train_cfg, tmp_path):
    from train import train

    cfg = train_cfg([*posetrack_corpus(tmp_path / "posetrack"), "data@ecn.data=synthetic_2d", "ecn.data.source.n=64"],
                    name="pt")
    metrics = train(cfg)
    export = Path(cfg.paths.output_dir) / "export"
    index = json.loads((export / "manifest.json").read_text())
    assert index["intent.pt"]["C"] == 2 and index["ecn.pt"]["C"] == 2
    assert index["intent.pt"]["T_obs"] == 16 and index["intent.pt"]["T_pred"] == 14
    assert "test/mpjpe@10" in metrics["test"]
