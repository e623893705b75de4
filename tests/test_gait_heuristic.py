"""gait_heuristic: view group from the heading on rotated gaits, emotion centroids fitted on the
training split, probabilities that ecn.pt's softmax turns back into the ones it computed."""
import numpy as np
import pytest
import torch

from ewarenet.training.datamodules.emotion import ViewDataset
from ewarenet.models.embedding import class_index
from ewarenet.models.ecn import split_probabilities
from ewarenet.models.gait_heuristic import GaitHeuristic, GaitHeuristicConfig
from ewarenet.data.synthetic import synthetic_emotion_records


def walkers(n: int, style_noise: float = 1.0, seed: int = 0):
    records = synthetic_emotion_records(n=n, seed=seed, frames=60, style_noise=style_noise).records
    return np.stack([r.gait for r in records]), np.array([r.emotion for r in records])


def views(gaits: np.ndarray, emotions: np.ndarray, angles) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Every gait at every angle, as the emotion data module hands them out: (gaits, targets, groups)."""
    ds = ViewDataset(gaits, emotions, angles, jitter=False)
    items = [ds[i] for i in range(len(ds))]
    return (torch.stack([it["gait"] for it in items]), torch.tensor([it["target"] for it in items]),
            torch.tensor([it["group"] for it in items]))


def test_view_group_from_the_heading_in_all_four_groups_without_fitting():
    gaits, emotions = walkers(4)
    # near both edges of every group, and ProxEmo's angles
    angles = [3, 30, 87, 93, 110, 177, 183, 200, 267, 273, 300, 357]
    g, _, groups = views(gaits, emotions, angles)
    assert sorted(set(groups.tolist())) == [0, 1, 2, 3]
    heuristic = GaitHeuristic(GaitHeuristicConfig(gait_length=60)).eval()
    with torch.no_grad():
        _, p_view = split_probabilities(heuristic(g))
    assert torch.equal(p_view.argmax(1), groups)
    assert torch.allclose(p_view.sum(1), torch.ones(len(g)))


def test_fit_on_separable_walkers_classifies_new_ones():
    # little style noise: the four emotions' gaits barely overlap
    train_gaits, train_emotions = walkers(64, style_noise=0.15, seed=1)
    test_gaits, test_emotions = walkers(32, style_noise=0.15, seed=2)
    g, targets, _ = views(train_gaits, train_emotions, [30, 200])
    heuristic = GaitHeuristic(GaitHeuristicConfig(gait_length=60))
    before = {k: v.clone() for k, v in heuristic.state_dict().items()}
    heuristic.fit(g, targets)
    assert not torch.equal(before["centroids"], heuristic.centroids)
    tg, ttargets, _ = views(test_gaits, test_emotions, [110, 300])
    with torch.no_grad():
        logits = heuristic(tg)
    p_emotion, _ = split_probabilities(logits)
    accuracy = (p_emotion.argmax(1) == ttargets // 4).float().mean()
    assert accuracy >= 0.95, f"accuracy {accuracy:.2f} on separable walkers"
    assert torch.equal(logits.argmax(1), ttargets), "emotion x view joint class"

    # the checkpoint carries the fit: a fresh model loading the state dict computes the same
    fresh = GaitHeuristic(GaitHeuristicConfig(gait_length=60))
    fresh.load_state_dict(heuristic.state_dict())
    assert torch.equal(fresh(tg), logits)


def test_logits_are_log_probabilities_ecn_pt_recovers():
    gaits, emotions = walkers(16)
    g, targets, _ = views(gaits, emotions, [30, 110, 200, 300])
    cfg = GaitHeuristicConfig(gait_length=60, smoothing=0.02)
    heuristic = GaitHeuristic(cfg)
    heuristic.fit(g, targets)
    with torch.no_grad():
        logits = heuristic(g)
    # the logits are already normalised: their softmax is their exp
    assert torch.allclose(torch.logsumexp(logits, 1), torch.zeros(len(g)), atol=1e-5)
    p_emotion, p_view = split_probabilities(logits)
    assert (p_emotion >= cfg.smoothing / 4 - 1e-7).all() and (p_emotion <= 1 - 3 * cfg.smoothing / 4 + 1e-6).all()
    scripted = torch.jit.script(heuristic.eval())
    assert torch.allclose(scripted(g), logits, atol=1e-6)


def test_fit_names_a_missing_emotion():
    gaits, emotions = walkers(8)
    keep = emotions != 2
    g, targets, _ = views(gaits[keep], emotions[keep], [30])
    with pytest.raises(ValueError, match=r"no gait of emotion\(s\) \['angry'\]"):
        GaitHeuristic(GaitHeuristicConfig(gait_length=60)).fit(g, targets)


def test_config_rejects_unknown_measures_and_bad_smoothing():
    with pytest.raises(ValueError, match=r"unknown affective feature\(s\) \['speed'\]"):
        GaitHeuristicConfig(features=["cadence", "speed"])
    with pytest.raises(ValueError, match="smoothing in"):
        GaitHeuristicConfig(smoothing=0.0)
    assert int(class_index(3, 2)) == 14      # the joint class layout the logits follow
