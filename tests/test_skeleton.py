import numpy as np

from ewarenet import skeleton as sk


def test_layout_is_consistent():
    assert len(sk.JOINTS) == len(sk.PARENTS) == 16 and sk.PARENTS[0] == -1
    assert all(p < c for c, p in enumerate(sk.PARENTS) if p >= 0)
    assert [sk.MIRROR_PERMUTATION[i] for i in sk.MIRROR_PERMUTATION] == list(range(16))


def test_ntu_mapping_picks_spinebase_as_root_and_spineshoulder_as_neck():
    j = np.arange(25 * 3, dtype=np.float32).reshape(25, 3)
    state = np.full(25, 2)
    state[20] = 0                                       # SpineShoulder not tracked
    g, m = sk.from_ntu25(j, state)
    np.testing.assert_array_equal(g[0], j[0])
    np.testing.assert_array_equal(g[2], j[20])
    np.testing.assert_array_equal(g[7], j[8])
    assert not m[2] and m[0]


def test_coco_mapping_derives_trunk_and_head_fallbacks():
    kp = np.random.default_rng(0).normal(size=(4, 17, 2)).astype(np.float32)
    vis = np.ones((4, 17), bool)
    vis[1, 2] = False                                   # head_top hidden -> head_bottom
    vis[2, [1, 2]] = False                              # both hidden -> nose
    vis[3, [0, 1, 2]] = False                           # no head at all
    vis[3, 11] = False                                  # a hip hidden -> no root, no spine
    g, m = sk.from_coco17(kp, vis)
    np.testing.assert_allclose(g[0, 0], (kp[0, 11] + kp[0, 12]) / 2)
    np.testing.assert_allclose(g[0, 2], (kp[0, 5] + kp[0, 6]) / 2)
    np.testing.assert_allclose(g[0, 1], (g[0, 0] + g[0, 2]) / 2)
    np.testing.assert_allclose(g[0, 3], (kp[0, 1] + kp[0, 2]) / 2)
    np.testing.assert_allclose(g[1, 3], kp[1, 1])
    np.testing.assert_allclose(g[2, 3], kp[2, 0])
    assert m[:3, 3].all() and not m[3, 3] and not m[3, 0] and not m[3, 1] and m[3, 2]
    assert (g[~m] == 0).all()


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
