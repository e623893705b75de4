"""The comfort space against the Gaussian computed by hand in the pedestrian's own frame."""
import numpy as np
import pytest

from ewarenet.navigation import comfort as cs


def by_hand(point, pos, theta, C, front=2.0, rear=1.0, side=4.0 / 3.0):
    """One pedestrian, one point: rotate into the pedestrian's frame (u ahead, w to its left)."""
    dx, dy = point[0] - pos[0], point[1] - pos[1]
    u = dx * np.cos(theta) + dy * np.sin(theta)
    w = -dx * np.sin(theta) + dy * np.cos(theta)
    s = front if u >= 0 else rear
    return C * np.exp(-(u ** 2 / (2 * s ** 2) + w ** 2 / (2 * side ** 2)))


def test_field_matches_the_gaussian_in_the_pedestrian_frame():
    rng = np.random.default_rng(0)
    pos = rng.uniform(-3, 3, (5, 2))
    theta = rng.uniform(0, 2 * np.pi, 5)
    C = rng.uniform(0.3, 1.2, 5)
    pts = rng.uniform(-5, 5, (40, 2))
    field = cs.comfort_field(pts, pos, theta, C)
    assert field.shape == (5, 40)
    want = np.array([[by_hand(q, pos[i], theta[i], C[i]) for q in pts] for i in range(5)])
    np.testing.assert_allclose(field, want, rtol=1e-12, atol=1e-15)


def test_the_person_frame_form_is_the_specs_rotated_gaussian():
    # the spec: k1 dx^2 + 2 k2 dx dy + k3 dy^2 with k1 = cos^2/(2 s^2) + sin^2/(2 s_s^2),
    # k2 = sin(2 th)/(4 s^2) - sin(2 th)/(4 s_s^2), k3 = sin^2/(2 s^2) + cos^2/(2 s_s^2)
    rng = np.random.default_rng(1)
    dx, dy, th = rng.uniform(-4, 4, 200), rng.uniform(-4, 4, 200), rng.uniform(-np.pi, np.pi, 200)
    u, w = cs.person_frame(dx, dy, th)
    sigma, side = np.where(u >= 0, 2.0, 1.0), 4.0 / 3.0
    c, s, a, b = np.cos(th), np.sin(th), 2 * sigma ** 2, 2 * side ** 2
    k1, k2, k3 = c ** 2 / a + s ** 2 / b, np.sin(2 * th) / (2 * a) - np.sin(2 * th) / (2 * b), s ** 2 / a + c ** 2 / b
    np.testing.assert_allclose(cs.comfort_exponent(u, w), k1 * dx ** 2 + 2 * k2 * dx * dy + k3 * dy ** 2, rtol=1e-12)


def test_the_drawn_outline_is_the_level_set():
    from ewarenet.navigation.figures import comfort_outline
    pts = comfort_outline([1.0, -2.0], 0.7, 1.1, level=0.3)
    np.testing.assert_allclose(cs.comfort_field(pts, [[1.0, -2.0]], [0.7], [1.1])[0], 0.3, rtol=1e-9)
    assert comfort_outline([0.0, 0.0], 0.0, 0.3, level=0.3) is None


def test_front_is_longer_than_rear_and_sides_in_between():
    # heading +y: ahead is +y. At 1.5 m: front exp(-1.5^2/8), rear exp(-1.5^2/2), side exp(-1.5^2/(32/9))
    g = cs.comfort_field([[0, 1.5], [0, -1.5], [1.5, 0]], [[0.0, 0.0]], [np.pi / 2], [1.0])[0]
    np.testing.assert_allclose(g, np.exp(-2.25 / np.array([8.0, 2.0, 32.0 / 9.0])), rtol=1e-12)
    assert g[0] > g[2] > g[1]
    assert cs.comfort_field([[0, 0]], [[0.0, 0.0]], [0.3], [0.9])[0, 0] == pytest.approx(0.9)


def test_present_and_predicted_steps_broadcast_and_combine_by_max():
    pos = np.array([[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]])          # one pedestrian, 3 steps
    pts = np.array([[2.0, 0.5], [-1.0, 0.0]])
    f = cs.comfort_field(pts, pos, 0.0, 1.0)
    assert f.shape == (1, 3, 2)
    np.testing.assert_allclose(cs.comfort_map(pts, pos, 0.0, 1.0), f.reshape(3, 2).max(0))
    assert cs.comfort_map(pts, np.zeros((0, 2)), np.zeros(0), np.zeros(0)).tolist() == [0.0, 0.0]


def test_comfort_multiplier_from_probabilities_and_view_group():
    one_hot = np.eye(4)
    np.testing.assert_allclose(cs.comfort_multiplier(one_hot, [0, 0, 0, 0]), [0.9004, 1.1271, 0.9975, 0.9203])
    np.testing.assert_allclose(cs.comfort_multiplier(one_hot, [1, 2, 3, 0]), [0.4502, 0.0, 0.49875, 0.9203])
    half = np.array([[0.5, 0.5, 0.0, 0.0]])                        # (90.04 + 112.71) / 2 cm
    np.testing.assert_allclose(cs.comfort_multiplier(half, np.array([[0.1, 0.2, 0.3, 0.4]])), [1.01375 * 0.5])
    # the paper's joint table: each emotion's strongest group outcome weighs it
    table = np.zeros((1, 4, 4))
    table[0, 1, 2], table[0, 0, :] = 0.6, 0.1                      # sad at 0.6, happy at 0.1 per group
    np.testing.assert_allclose(cs.comfort_radius(table), [(112.71 * 0.6 + 90.04 * 0.1) / 0.7 / 100])


@pytest.mark.parametrize("probs, groups, message", [
    (np.ones((2, 3)), [0, 0], "must be \\(N, 4\\)"),
    (-np.eye(4), [0] * 4, "non-negative"),
    (np.zeros((1, 4)), [0], "sum to zero"),
    (np.eye(4), [0, 1, 2, 4], "view groups"),
    (np.eye(4), [0.0, 1.0, 2.0, 3.0], "view groups"),
])
def test_bad_emotion_or_group_input_is_named(probs, groups, message):
    with pytest.raises(ValueError, match=message):
        cs.comfort_multiplier(probs, groups)


def test_heading_from_the_predicted_motion_then_velocity_then_fallback():
    present = np.zeros((3, 2))
    future = np.array([[[0.5, 0.5], [1.0, 1.0]],                  # moves north-east
                       [[0.0, 0.0], [0.0, 0.0]],                  # predicted to stand: velocity decides
                       [[0.0, 0.0], [0.0, 0.0]]])                 # standing, no velocity: fallback
    velocity = np.array([[-1.0, 0.0], [0.0, -1.0], [0.0, 0.0]])
    h = cs.heading_from_motion(present, future, velocity, fallback=0.7)
    np.testing.assert_allclose(h, [np.pi / 4, -np.pi / 2, 0.7])
