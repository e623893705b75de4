import numpy as np
import pytest

from ewarenet.data import skeleton as sk
from tests import skeleton_reference as ref


def test_layout_is_consistent():
    assert (sk.JOINTS, sk.PARENTS) == (ref.CANONICAL, ref.CANONICAL_PARENTS)   # the spec's table
    assert len(sk.JOINTS) == len(sk.PARENTS) == 16 and sk.PARENTS[0] == -1
    assert all(p < c for c, p in enumerate(sk.PARENTS) if p >= 0)
    assert [sk.MIRROR_PERMUTATION[i] for i in sk.MIRROR_PERMUTATION] == list(range(16))


def test_ntu_mapping_is_the_spec_s():
    assert sk.NTU25_NAMES == ref.NTU25 and sk.NTU25_TO_CANONICAL == ref.NTU_PICK
    g, m = sk.from_ntu25(ref.NTU_JOINTS, ref.NTU_STATE)
    np.testing.assert_array_equal(g, ref.NTU_EXPECTED)       # untracked joints keep Kinect's estimate
    np.testing.assert_array_equal(m, ref.NTU_EXPECTED_MASK)
    assert g.dtype == np.float32
    g, none = sk.from_ntu25(np.stack([ref.NTU_JOINTS] * 3))
    assert none is None
    np.testing.assert_array_equal(g, np.stack([ref.NTU_EXPECTED] * 3))
    with pytest.raises(ValueError, match="expected 25 NTU joints"):
        sk.from_ntu25(ref.NTU_JOINTS[:16])


def test_coco_mapping_is_the_spec_s():
    assert sk.COCO17_NAMES == ref.COCO17
    g, m = sk.from_coco17(ref.COCO_KEYPOINTS, ref.COCO_VISIBLE)
    np.testing.assert_array_equal(m, ref.COCO_EXPECTED_MASK)
    np.testing.assert_array_equal(g, ref.COCO_EXPECTED)
    kp, vis, head = ref.COCO_HEAD_BOTTOM_ONLY
    g, m = sk.from_coco17(kp, vis)
    assert m[3] and (g[3] == head).all()
    with pytest.raises(ValueError, match="expected \\(..., 17, C\\) keypoints"):
        sk.from_coco17(ref.COCO_KEYPOINTS, ref.COCO_VISIBLE[:, :16])


def test_rotation_turns_heading_counter_clockwise():
    g = np.zeros((1, 16, 3), np.float32)
    g[0, 10], g[0, 13], g[0, 4], g[0, 7] = [-1, 0, 0], [1, 0, 0], [-1, 1, 0], [1, 1, 0]
    assert sk.body_heading(g)[0] == 0.0
    for a in (30, 110, 200, 300):
        assert np.isclose(sk.body_heading(sk.rotate_y(g, a))[0], a)
    walk = np.zeros((10, 16, 3), np.float32)
    walk[:, 0, 2] = -np.arange(10)                      # moving along -z: heading 0
    assert np.isclose(sk.motion_heading(sk.rotate_y(walk, 90)), 90)


def test_mirror_swaps_sides_and_keeps_bones():
    g = np.random.default_rng(1).normal(size=(5, 16, 3)).astype(np.float32)
    mg = sk.mirror(g)
    np.testing.assert_allclose(mg[:, 4, 0], -g[:, 7, 0])
    np.testing.assert_allclose(np.sort(sk.bone_lengths(mg), -1), np.sort(sk.bone_lengths(g), -1), rtol=1e-5)
