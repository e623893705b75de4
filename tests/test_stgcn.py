"""The ST-GCN emotion classifier: its graph, its input normalisation and its interface."""
import numpy as np
import pytest
import torch

from ewarenet.models.emotion_registry import build_emotion_model, emotion_config
from ewarenet.models.stgcn import STGCN, STGCNConfig, adjacency, bone_links, hop_distances
from ewarenet.data.skeleton import BONES, JOINT_INDEX, NUM_JOINTS, PARENTS

TINY = {"name": "stgcn", "channels": [8, 8], "strides": [1, 2], "gait_length": 30}


def _gaits(n=3, t=30, c=3, seed=0):
    g = torch.randn(n, t, NUM_JOINTS, c, generator=torch.Generator().manual_seed(seed)) * 0.3
    return g - g[:, :1, :1]          # first root at the origin, as ecn.pt hands gaits over


def _model(**net) -> STGCN:
    torch.manual_seed(0)
    model = build_emotion_model({**TINY, **net}).eval()
    # untrained BN statistics are the identity: give them values so that eval mode is a real test
    for m in model.modules():
        if isinstance(m, (torch.nn.BatchNorm1d, torch.nn.BatchNorm2d)):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
    return model


def test_hop_distances_follow_the_bones():
    hops = hop_distances()
    assert (hops == hops.T).all() and (np.diag(hops) == 0).all()
    for child, parent in BONES:
        assert hops[child, parent] == 1
    spine = JOINT_INDEX["spine"]
    assert hops[spine, JOINT_INDEX["root"]] == 1 and hops[spine, JOINT_INDEX["left_hand"]] == 4
    # hand - elbow - shoulder - neck - spine - root - hip - knee - foot
    assert hops[JOINT_INDEX["left_hand"], JOINT_INDEX["right_foot"]] == 8


@pytest.mark.parametrize("partition, k", [("spatial", 3), ("distance", 2), ("uniform", 1)])
def test_partitions_sum_to_the_row_normalised_graph(partition, k):
    a = adjacency(partition)
    full = bone_links() | np.eye(NUM_JOINTS, dtype=bool)
    assert a.shape == (k, NUM_JOINTS, NUM_JOINTS)
    np.testing.assert_allclose(a.sum(0), full / full.sum(1, keepdims=True), atol=1e-7)
    np.testing.assert_allclose(a.sum((0, 2)), np.ones(NUM_JOINTS), atol=1e-6)    # each joint averages
    assert ((a > 0).sum(0) <= 1).all()                                               # partitions are disjoint


def test_spatial_partition_is_self_centripetal_centrifugal():
    own, inward, outward = adjacency("spatial", "spine") > 0
    links = bone_links()
    assert (links == links.T).all() and not links.diagonal().any()
    assert (own == np.eye(NUM_JOINTS, dtype=bool)).all()        # a tree has no equally distant neighbours
    assert (inward == outward.T).all()                          # j is closer than i <=> i is farther than j
    assert ((inward | outward) == links).all()                  # together: every bone, both ways
    to_spine = hop_distances()[JOINT_INDEX["spine"]]
    for i, j in zip(*np.nonzero(inward)):
        assert to_spine[j] < to_spine[i]
    assert inward[JOINT_INDEX["left_elbow"], JOINT_INDEX["left_shoulder"]]
    assert outward[JOINT_INDEX["left_elbow"], JOINT_INDEX["left_hand"]]
    assert not inward[JOINT_INDEX["spine"]].any()               # nothing is closer to the centre than it
    # the centre moves the split: about the root, the spine's neighbour root is centripetal
    spine, root = JOINT_INDEX["spine"], JOINT_INDEX["root"]
    assert (adjacency("spatial", "root")[1] > 0)[spine, root] and not inward[spine, root]


def test_the_graph_is_the_canonical_skeleton():
    assert int(bone_links().sum()) == 2 * sum(p >= 0 for p in PARENTS)


@pytest.mark.parametrize("t", [5, 30, 75, 120])
def test_logits_for_any_number_of_frames(t):
    model = _model()
    with torch.no_grad():
        out = model(_gaits(4, t))
    assert out.shape == (4, 16) and torch.isfinite(out).all()


def test_interface_attributes():
    model = _model()
    assert (model.name, model.gait_length, model.center_root, model.in_channels, model.image_size) == \
        ("stgcn", 30, True, 3, [])
    assert model(_gaits(2, 30, seed=3)).shape == (2, 16)
    flat = _model(in_channels=2)
    assert flat(_gaits(2, 30, c=2)).shape == (2, 16)


def test_scripted_equals_eager():
    model = _model()
    scripted = torch.jit.script(model)
    gaits = _gaits(3, 47)
    with torch.no_grad():
        assert torch.allclose(scripted(gaits), model(gaits), atol=1e-6)
    assert scripted.image_size == [] and scripted.gait_length == 30


@pytest.mark.parametrize("center_root", [True, False])
def test_bone_scale_makes_logits_invariant_to_size_and_units(center_root):
    model = _model(center_root=center_root)
    gaits = _gaits(3, 40)
    with torch.no_grad():
        ref = model(gaits)
        for c in (0.75, 1000.0):            # EWalk's ~0.75 scale retarget; millimetres
            assert torch.allclose(model(gaits * c), ref, atol=1e-4), c
    unscaled = _model(center_root=center_root, scale="none")
    with torch.no_grad():                   # the check can fail: without it, size changes the logits
        assert not torch.allclose(unscaled(gaits * 1000.0), unscaled(gaits), atol=1e-2)


def test_a_gait_with_no_extent_gives_finite_logits():
    with torch.no_grad():
        assert torch.isfinite(_model()(torch.zeros(2, 10, NUM_JOINTS, 3))).all()


def test_edge_importance_learns_only_when_asked():
    learned = _model()
    fixed = _model(edge_importance=False)
    assert all(b.importance.requires_grad for b in learned.blocks)
    assert not any(p is b.importance for b in fixed.blocks for p in fixed.parameters())
    n_learned = sum(p.numel() for p in learned.parameters())
    n_fixed = sum(p.numel() for p in fixed.parameters())
    assert n_learned - n_fixed == len(learned.blocks) * 3 * NUM_JOINTS ** 2


def test_parameter_counts_of_the_shipped_sizes(record_property):
    """The CPU size (conf/model/stgcn.yaml) and STEP's widths, as the yaml states them."""
    cpu = sum(p.numel() for p in STGCN(STGCNConfig()).parameters())
    step = sum(p.numel() for p in STGCN(STGCNConfig(channels=[32, 64, 64])).parameters())
    record_property("parameters", {"cpu": cpu, "step": step})
    assert (cpu, step) == (30784, 112912)


@pytest.mark.parametrize("bad, match", [
    ({"channels": [8, 8], "strides": [1]}, "equally long"),
    ({"temporal_kernel": 4}, "odd"),
    ({"partition": "full"}, "partition must be one of"),
    ({"center": "pelvis"}, "center must be a canonical joint"),
    ({"scale": "height"}, "scale must be one of"),
])
def test_bad_configs_are_named(bad, match):
    with pytest.raises(ValueError, match=match):
        emotion_config({**TINY, **bad})
