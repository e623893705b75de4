"""Emotion data windows (crop_frames, eval_frames), heading alignment, and the root trajectory
(center_root=false) through ecn.pt and the forecaster's gate input."""
import importlib.util
from functools import partial

import numpy as np
import pytest
import torch

from ewarenet.training.datamodules.emotion import EmotionDataModule
from ewarenet.contract.gait_image import fit_length
from ewarenet.models.embedding import DEGREES_PER_GROUP
from ewarenet.data.records import GaitRecord, ReadResult
from ewarenet.data.skeleton import body_heading, rotate_y
from ewarenet.data.synthetic import synthetic_emotion_records
from tests.conftest import ROOT

FRAMES = 100       # longer than gait_length (75), so every window up to 75 frames fits in a gait


def _clock_source(n=40, frames=FRAMES, short=()):
    """Gaits whose every joint's height is its frame index / 100: an item's y says which frames it holds.
    Gaits with an index in ``short`` have 20 frames."""
    def make():
        recs = []
        for i in range(n):
            t = 20 if i in short else frames
            g = np.zeros((t, 16, 3), np.float32)
            g[:, :, 1] = np.arange(t, dtype=np.float32)[:, None] / 100
            g[:, 10, 0], g[:, 13, 0], g[:, 4, 0], g[:, 7, 0] = -0.2, 0.2, -0.2, 0.2   # hips, shoulders: heading 0
            recs.append(GaitRecord(key=f"g{i:03d}", gait=g, emotion=i % 4))
        return ReadResult(recs)
    return make


def _frames(item) -> np.ndarray:
    """The source frame indices an item's 75 frames show."""
    return np.rint(item["gait"][:, 0, 1].numpy() * 100).astype(int)


def _window(frames: np.ndarray) -> tuple[int, int]:
    """(start, length) of the window a looped / cropped item was cut from."""
    wraps = np.flatnonzero(np.diff(frames) != 1)
    length = int(wraps[0]) + 1 if len(wraps) else len(frames)
    return int(frames[0]), length


def _items(ds, seed: int) -> list[dict]:
    torch.manual_seed(seed)
    return [ds[i] for i in range(len(ds))]


def test_defaults_give_todays_items_bit_for_bit():
    """No window option: each view is the whole gait looped / centre-cropped to gait_length, turned
    about its first root by the view angle, the jitter drawn from torch's RNG exactly as before."""
    source = partial(synthetic_emotion_records, n=40, frames=90, min_frames=20)   # 20-90 frames
    dm = EmotionDataModule(source, seed=0)
    dm.setup()
    assert not {"crop_frames", "eval_frames", "align_heading"} & set(dm.report)
    records = {r.key: r for r in source().records}
    for split, ds in dm._data.items():
        items = _items(ds, 5)
        torch.manual_seed(5)
        for i, item in enumerate(items):
            g, v = divmod(i, 4)
            gait = fit_length(records[dm.split_keys[split][g]].gait, 75)
            if split == "train":            # the one draw per item: the angle inside its group
                angle = (int(ds.groups[v]) + float(torch.rand(()))) * DEGREES_PER_GROUP
            else:
                angle = ds.angles[v]
            assert item["angle"] == pytest.approx(angle, abs=1e-9)
            assert torch.equal(item["gait"], torch.from_numpy(rotate_y(gait, item["angle"], origin=gait[0, 0])))


def test_training_crops_have_the_drawn_lengths_and_follow_torchs_seed():
    dm = EmotionDataModule(_clock_source(), seed=0, crop_frames=[30, 75], jitter_angles=False)
    dm.setup()
    train = dm._data["train"]
    windows = [_window(_frames(it)) for it in _items(train, 0)]
    starts, lengths = np.array(windows).T
    assert lengths.min() >= 30 and lengths.max() <= 75 and len(set(lengths)) > 20     # drawn, not fixed
    assert (starts >= 0).all() and (starts + lengths <= FRAMES).all() and len(set(starts)) > 20
    for it, (s, n) in zip(_items(train, 0), windows):   # looped to 75 frames as a deployed window is
        assert it["gait"].shape == (75, 16, 3)
        assert list(_frames(it)) == [s + k % n for k in range(75)]
    again = [_window(_frames(it)) for it in _items(train, 0)]
    other = [_window(_frames(it)) for it in _items(train, 1)]
    assert again == windows and other != windows
    # evaluation stays whole gaits (centre-cropped 100 -> 75), and the report says what was set
    assert all(_window(_frames(it)) == (12, 75) for it in _items(dm._data["test"], 0))
    assert dm.report["crop_frames"] == [30, 75] and dm.report["train_gaits_shorter_than_crop_max"] == 0


def test_a_fixed_crop_length_and_a_gait_shorter_than_the_window():
    dm = EmotionDataModule(_clock_source(n=8, short=range(8)), split={"train": 0.5, "val": 0.5, "test": 0},
                           crop_frames=30, jitter_angles=False)
    dm.setup()
    assert dm.crop == (30, 30)
    for it in _items(dm._data["train"], 0):       # 20-frame gaits: used whole, then looped
        assert _window(_frames(it)) == (0, 20)
    assert dm.report["train_gaits_shorter_than_crop_max"] == len(dm.split_keys["train"]) > 0


def test_eval_frames_scores_the_centred_window():
    dm = EmotionDataModule(_clock_source(n=40, short={1, 2, 3, 5, 6, 7}), seed=0, eval_frames=30)
    dm.setup()
    short = {f"g{i:03d}" for i in (1, 2, 3, 5, 6, 7)}
    for split in ("val", "test"):
        for i, it in enumerate(_items(dm._data[split], 0)):
            key = dm.split_keys[split][i // 4]
            assert _window(_frames(it)) == ((0, 20) if key in short else (35, 30))     # frames 35..64 of 100
    assert dm.report["eval_frames"] == 30 and dm.report["eval_window"] == "centred"
    assert sum(dm.report["gaits_shorter_than_eval_frames"].values()) == \
        len(short & (set(dm.split_keys["val"]) | set(dm.split_keys["test"])))
    for i, it in enumerate(_items(dm._data["train"], 0)):      # training still sees whole gaits
        assert _window(_frames(it)) == ((0, 20) if dm.split_keys["train"][i // 4] in short else (12, 75))


def test_window_options_from_a_hydra_config():
    from omegaconf import OmegaConf

    cfg = OmegaConf.create({"crop_frames": [30, 75], "eval_frames": 30})
    dm = EmotionDataModule(_clock_source(), crop_frames=cfg.crop_frames, eval_frames=cfg.eval_frames)
    assert dm.crop == (30, 75) and dm.eval_frames == 30


@pytest.mark.parametrize("kw, match", [
    ({"crop_frames": [75, 30]}, "data.crop_frames"), ({"crop_frames": [0, 30]}, "data.crop_frames"),
    ({"crop_frames": "30"}, "data.crop_frames"), ({"crop_frames": [10, 20, 30]}, "data.crop_frames"),
    ({"eval_frames": 0}, "data.eval_frames"), ({"eval_frames": [30, 40]}, "data.eval_frames"),
    ({"eval_frames": 2.5}, "data.eval_frames")])
def test_bad_window_options_are_named(kw, match):
    with pytest.raises(ValueError, match=match):
        EmotionDataModule(_clock_source(), **kw)


def _heading_offsets(dm) -> np.ndarray:
    """|mean body heading - view angle| per test item, degrees."""
    out = []
    for it in _items(dm._data["test"], 0):
        a = np.deg2rad(body_heading(it["gait"].numpy()))
        mean = np.rad2deg(np.arctan2(np.sin(a).mean(), np.cos(a).mean()))
        out.append(abs((mean - it["angle"] + 180) % 360 - 180))
    return np.array(out)


def test_align_heading_makes_walkers_face_their_view_angle():
    """Walk-mode walkers face anywhere: without alignment the view targets are noise."""
    source = partial(synthetic_emotion_records, n=80, mode="walk")
    aligned = EmotionDataModule(source, seed=0, align_heading=True)
    raw = EmotionDataModule(source, seed=0)
    aligned.setup(), raw.setup()
    assert _heading_offsets(aligned).max() < 1e-3
    assert np.median(_heading_offsets(raw)) > 30
    # crops are aligned per window
    cropped = EmotionDataModule(source, seed=0, align_heading=True, crop_frames=[30, 60], jitter_angles=False)
    cropped.setup()
    cropped._data["test"] = cropped._data["train"]
    assert _heading_offsets(cropped).max() < 1e-3


def _walks(n=3) -> torch.Tensor:
    g = synthetic_emotion_records(n=n, mode="walk", frames=60).records
    return torch.from_numpy(np.stack([r.gait for r in g]))


@pytest.fixture(scope="module")
def ecn_pt(tmp_path_factory):
    """``ecn.pt`` of a tiny untrained network, with center_root false and true."""
    from ewarenet.export.emotion import export_emotion_net
    from ewarenet.export.torchscript import load_artifact
    from ewarenet.models.ecn import ECNConfig, EmotionNet

    def make(center_root: bool):
        torch.manual_seed(0)
        net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled",
                                   center_root=center_root))
        with torch.no_grad():       # untrained, its probabilities hardly move: amplify its logits
            net.ecn.head[0].weight.mul_(1000.0)
        out = tmp_path_factory.mktemp(f"center_{center_root}")
        module, manifest = load_artifact(export_emotion_net(net, out, fps=30.0, onnx=False))
        assert manifest["center_root"] is center_root
        return module
    return {c: make(c) for c in (True, False)}


def _differ(a, b) -> float:
    return max(float((x - y).abs().max()) for x, y in zip(a, b))


def test_ecn_pt_with_center_root_false_sees_the_trajectory(ecn_pt):
    g = _walks()
    t = torch.arange(g.shape[1], dtype=torch.float32)[None, :, None, None]
    drift = g + torch.tensor([0.02, 0.0, 0.0]) * t           # the same poses, another path
    shifted = g.double() + torch.tensor([1e5, 0.3, -2e4], dtype=torch.float64)   # the same path elsewhere
    with torch.no_grad():
        keep, centre = ecn_pt[False], ecn_pt[True]
        assert _differ(keep(g), keep(drift)) > 2e-4           # the path is part of the input
        assert _differ(keep(g), keep(shifted)) < 1e-5         # where it is, is not
        assert _differ(centre(g), centre(drift)) < 1e-5       # root-centred: the path is erased


def test_the_gate_input_keeps_the_trajectory(ecn_pt):
    """intent.pt feeds its emotion network frame.emotion_input (relative to the last observed root):
    with center_root false the network sees the same as it does given the raw gaits."""
    from ewarenet.models.frame import ForecastFrame

    g = _walks()
    mask = torch.ones(g.shape[:3], dtype=torch.bool)
    frame = ForecastFrame.identity("last_frame", 16, 3)
    with torch.no_grad():
        fed = ecn_pt[False](frame.emotion_input(g, mask))
        assert _differ(fed, ecn_pt[False](g)) < 1e-5
        flat = g - g[:, :, :1] + g[:, :1, :1]                  # the same poses standing on the first root
        assert _differ(fed, ecn_pt[False](frame.emotion_input(flat, mask))) > 2e-4


@pytest.mark.slow
def test_train_on_walk_emotion_data_with_the_trajectory(train_cfg):
    """train.py end to end: walk-mode emotion data, crops, center_root false -> an ecn.pt that keeps the path."""
    import json
    from pathlib import Path

    from ewarenet.export.torchscript import load_artifact
    from ewarenet.training.tasks.emotion import EmotionTask
    from train import train

    cfg = train_cfg(["model=ecn_cpu", "data=synthetic_walk_emotion", "data.source.n=48", "data.batch_size=32",
                     "model.net.center_root=false", "data.crop_frames=[30,75]", "data.eval_frames=30",
                     "model.net.channels=[4,8,4]", "trainer.max_epochs=1", "logger=none",
                     "trainer.enable_progress_bar=false", "trainer.enable_model_summary=false"])
    metrics = train(cfg)
    run = Path(cfg.paths.output_dir)
    assert 0.0 <= metrics["test"]["test/emotion_acc"] <= 1.0
    split = json.loads((run / "split.json").read_text())
    assert split["crop_frames"] == [30, 75] and split["eval_frames"] == 30 and split["align_heading"] is True
    assert load_artifact(run / "export" / "ecn.pt")[1]["center_root"] is False
    net = EmotionTask.load_from_checkpoint(run / metrics["best_checkpoint"], map_location="cpu").net
    g = _walks()
    drift = g + torch.tensor([0.02, 0.0, 0.0]) * torch.arange(g.shape[1], dtype=torch.float32)[None, :, None, None]
    assert not net.center_root and (net.embed(g) - net.embed(drift)).abs().max() > 1.0     # of 0..255
    # scripts/emotion_lengths.py re-tests the checkpoint per window length; at the trained eval_frames
    # it reproduces the run's own test figure
    spec = importlib.util.spec_from_file_location("emotion_lengths", ROOT / "scripts" / "emotion_lengths.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    results = script.main([str(run), "--lengths", "15", "30"])[str(run)]
    assert results[30]["emotion_acc"] == pytest.approx(metrics["test"]["test/emotion_acc"], abs=1e-6)
    assert 0.0 <= results[15]["emotion_acc"] <= 1.0
