import numpy as np
import pytest
import torch

from ewarenet.contract.gait_image import fit_length as fit_length_np

from ewarenet.models.embedding import (PROXEMO_VIEW_ANGLES, class_index, fit_length, gait_to_image,
                                gait_to_image_cv2, view_group)


def _gait(t, seed=0):
    return np.random.default_rng(seed).normal(size=(t, 16, 3)).astype(np.float32)


@pytest.mark.parametrize("t", [26, 75, 120])
@pytest.mark.parametrize("size", [(244, 244), (32, 32), (48, 24)])
def test_torch_embedding_matches_opencv_reference(t, size):
    g = _gait(t)
    ref = gait_to_image_cv2(g, size)                                     # (H, W, 3), OpenCV
    ours = gait_to_image(torch.from_numpy(g)[None], list(size))[0].permute(1, 2, 0).numpy()
    assert ref.shape == ours.shape == (size[0], size[1], 3)
    np.testing.assert_allclose(ours, ref, atol=2e-3)                      # of a 0..255 range


def test_embedding_is_proxemo_normalisation_with_inversion():
    g = _gait(75)
    g = g - g[:, :1]                                        # root-centred, so centring is a no-op
    img = gait_to_image(torch.from_numpy(g)[None], [75, 16], center_root=True)[0].numpy()   # no resize
    for c in range(3):
        hi, lo = g[..., c].max(), g[..., c].min()
        np.testing.assert_allclose(img[c], (hi - g[..., c]) * 255 / (hi - lo), rtol=1e-5, atol=1e-3)
    assert img.min() >= -1e-4 and img.max() <= 255 + 1e-3
    # rows are time, columns are joints: the pixel (t, j) holds joint j at frame t
    assert np.argmin(img[0]) == np.argmax(g[..., 0])


def test_embedding_is_batched_and_per_sample():
    a, b = _gait(75, 1), 10 * _gait(75, 2) + 3
    both = gait_to_image(torch.from_numpy(np.stack([a, b])), [32, 32])
    one = gait_to_image(torch.from_numpy(a)[None], [32, 32])
    torch.testing.assert_close(both[:1], one)


def test_root_centring_removes_trajectory():
    g = _gait(75)
    moved = g + np.linspace(0, 5, 75, dtype=np.float32)[:, None, None] * np.array([1, 0, -1], np.float32)
    a = gait_to_image(torch.from_numpy(g)[None], [32, 32])
    b = gait_to_image(torch.from_numpy(moved)[None], [32, 32])
    torch.testing.assert_close(a, b, atol=1e-3, rtol=0)
    c = gait_to_image(torch.from_numpy(moved)[None], [32, 32], center_root=False)
    assert (c - a).abs().max() > 1


def test_constant_channel_maps_to_zero_not_nan():
    g = _gait(30)
    g[..., 2] = 0.0
    img = gait_to_image(torch.from_numpy(g)[None], [32, 32], center_root=False)
    assert torch.isfinite(img).all() and img[0, 2].abs().max() == 0


def test_fit_length_loops_short_and_crops_long():
    g = np.arange(10, dtype=np.float32)[:, None, None] * np.ones((1, 16, 3), np.float32)
    looped = fit_length_np(g, 25)
    assert looped.shape[0] == 25 and looped[10, 0, 0] == 0 and looped[24, 0, 0] == 4
    cropped = fit_length_np(np.concatenate([g, g + 10]), 10)
    assert cropped[0, 0, 0] == 5 and cropped[-1, 0, 0] == 14
    for t in (10, 20, 100):
        x = np.random.default_rng(t).normal(size=(t, 16, 3)).astype(np.float32)
        np.testing.assert_array_equal(fit_length(torch.from_numpy(x)[None], 75)[0].numpy(), fit_length_np(x, 75))


def test_view_groups_and_targets():
    assert view_group(PROXEMO_VIEW_ANGLES).tolist() == [0, 1, 2, 3]
    assert view_group([0, 89.9, 90, 359.9, 360, -10, 725]).tolist() == [0, 0, 1, 3, 0, 3, 0]
    assert class_index([0, 3, 2], [1, 3, 0]).tolist() == [1, 15, 8]
