import pytest
import torch

from ewarenet.models.dct_mlp import DCTMLP, DCTMLPConfig, dct_matrix
from ewarenet.models.gru import GRUSeq2Seq, GRUSeq2SeqConfig
from ewarenet.models.masks import last_observed
from ewarenet.models.registry import num_parameters

J = 16


def _make(kind: str, **kw):
    if kind == "gru":
        return GRUSeq2Seq(GRUSeq2SeqConfig(**kw))
    return DCTMLP(DCTMLPConfig(**kw))


def _head(model):
    return model.head if isinstance(model, GRUSeq2Seq) else model.fc_out


def _randomise_head(model, std=0.1):
    """The output layers start at zero (zero velocity); give them weights so every path shows."""
    torch.manual_seed(123)
    with torch.no_grad():
        _head(model).weight.normal_(0.0, std)
        _head(model).bias.normal_(0.0, std)
    return model


def _inputs(n, t_obs, c, seed=0, holes=True):
    g = torch.Generator().manual_seed(seed)
    obs = torch.randn(n, t_obs, J, c, generator=g)
    mask = torch.rand(n, t_obs, J, generator=g) > 0.2 if holes else torch.ones(n, t_obs, J, dtype=torch.bool)
    mask[:, -1, 0] = True
    emotion = torch.softmax(torch.randn(n, 4, generator=g), dim=-1)
    return obs, mask, emotion


@pytest.fixture
def one_thread():
    # two shared cores: intra-op threads fighting other processes make small GRU steps ~100x slower
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def test_dct_matrix_is_orthonormal_dct_ii():
    for n in (1, 2, 7, 60):
        d = dct_matrix(n)
        assert d.shape == (n, n) and d.dtype == torch.float32
        torch.testing.assert_close(d @ d.T, torch.eye(n), atol=1e-5, rtol=0)
        torch.testing.assert_close(d.T @ d, torch.eye(n), atol=1e-5, rtol=0)
    d = dct_matrix(8)
    c = d @ torch.ones(8)                                   # a constant is all in the DC coefficient
    torch.testing.assert_close(c, torch.tensor([8 ** 0.5] + [0.0] * 7), atol=1e-5, rtol=0)
    # DCT-II definition, one entry: sqrt(2/n) cos(pi (2t+1) k / 2n)
    assert float(d[3, 5]) == pytest.approx(0.5 * torch.cos(torch.tensor(torch.pi * 11 * 3 / 16)).item(), abs=1e-6)


@pytest.mark.parametrize("kind", ["gru", "dct"])
@pytest.mark.parametrize("c", [3, 2])
def test_shapes_scripting_and_determinism(kind, c, one_thread):
    model = _randomise_head(_make(kind, channels=c, obs_frames=12, pred_frames=9)).eval()
    scripted = torch.jit.script(model)
    for n in (1, 7):
        obs, mask, emotion = _inputs(n, 12, c)
        with torch.no_grad():
            out = model(obs, mask, emotion)
            assert out.shape == (n, 9, J, c) and torch.isfinite(out).all()
            assert torch.equal(out, model(obs, mask, emotion))                  # eval is deterministic
            assert (scripted(obs, mask, emotion) - out).abs().max() < 1e-5
            assert (out - last_observed(obs, mask)[:, None]).abs().max() > 1e-3  # not trivially the anchor


def test_dctmlp_starts_as_zero_velocity():
    model = DCTMLP(DCTMLPConfig(channels=3, obs_frames=10, pred_frames=6)).eval()
    obs, mask, emotion = _inputs(5, 10, 3)
    mask[:, -4, 4] = True
    mask[:, -3:, 4] = False                                 # joint 4 last seen four frames from the end
    with torch.no_grad():
        out = model(obs, mask, emotion)
    expected = last_observed(obs, mask)[:, None].expand(-1, 6, -1, -1)
    torch.testing.assert_close(out, expected, atol=1e-5, rtol=0)
    torch.testing.assert_close(out[:, :, 4], obs[:, -4, 4][:, None].expand(-1, 6, -1), atol=1e-5, rtol=0)


@pytest.mark.parametrize("kind", ["gru", "dct"])
def test_mask_is_information_and_fill_values_are_not(kind):
    model = _make(kind, channels=3, obs_frames=10, pred_frames=5).eval()
    obs, mask, emotion = _inputs(4, 10, 3, holes=False)
    with torch.no_grad():
        assert torch.isfinite(model(obs, mask, emotion)).all()              # at init, too
        _randomise_head(model)
        base = model(obs, mask, emotion)
        holed = mask.clone()
        holed[:, 2:5, 7] = False                            # same values, joint 7 now "unseen" mid-sequence
        with_holes = model(obs, holed, emotion)
        assert (with_holes - base).abs().max() > 1e-4
        refilled = obs.clone()
        refilled[:, 2:5, 7] = 1e3                           # whatever fills an unobserved slot is ignored
        torch.testing.assert_close(model(refilled, holed, emotion), with_holes)


def test_gru_emotion_is_used_only_when_asked(one_thread):
    obs, mask, emotion = _inputs(3, 8, 3)
    other = emotion.flip(-1)
    with torch.no_grad():
        plain = _randomise_head(_make("gru", obs_frames=8, pred_frames=4, hidden=32)).eval()
        torch.testing.assert_close(plain(obs, mask, emotion), plain(obs, mask, other))
        aware = _randomise_head(_make("gru", obs_frames=8, pred_frames=4, hidden=32, use_emotion=True)).eval()
        assert (aware(obs, mask, emotion) - aware(obs, mask, other)).abs().max() > 1e-4


@pytest.mark.parametrize("kind,kw", [("gru", {}), ("gru", {"layers": 2, "dropout": 0.1, "use_emotion": True}),
                                     ("dct", {}), ("dct", {"spatial_fc": True}), ("dct", {"norm": "none"})])
def test_gradients_reach_every_parameter(kind, kw, one_thread):
    obs, mask, emotion = _inputs(4, 8, 3)
    fut = torch.randn(4, 5, J, 3)
    for randomise in (False, True):
        model = _make(kind, obs_frames=8, pred_frames=5, **kw).train()
        if randomise:
            _randomise_head(model)
        ((model(obs, mask, emotion) - fut) ** 2).mean().backward()
        for name, p in model.named_parameters():
            assert p.grad is not None and torch.isfinite(p.grad).all(), name
            if randomise:                                   # at zero init only the head moves first
                assert p.grad.abs().max() > 0, name


def _motion(n, t_obs, t_pred, g):
    """Straight lines plus a gait-like sinusoid: one cadence per walker, amplitude and phase per
    joint-channel, at roughly unit scale."""
    t = torch.arange(t_obs + t_pred, dtype=torch.float32).view(1, -1, 1, 1)
    p0 = torch.randn(n, 1, J, 3, generator=g)
    v = 0.1 * torch.randn(n, 1, J, 3, generator=g)
    w = 0.25 + 0.1 * torch.rand(n, 1, 1, 1, generator=g)
    a = 0.3 * torch.rand(n, 1, J, 3, generator=g)
    ph = 2 * torch.pi * torch.rand(n, 1, J, 3, generator=g)
    x = p0 + v * t + a * torch.sin(w * t + ph)
    return x[:, :t_obs], x[:, t_obs:]


@pytest.mark.parametrize("kind,kw,lr", [("gru", {"hidden": 64}, 5e-3), ("dct", {}, 3e-3)])
def test_learns_far_below_zero_velocity(kind, kw, lr, one_thread):
    t_obs, t_pred = 10, 10
    g = torch.Generator().manual_seed(0)
    obs_te, fut_te = _motion(256, t_obs, t_pred, g)
    mask_te = torch.ones(obs_te.shape[:3], dtype=torch.bool)
    emo = torch.full((256, 4), 0.25)
    zero_velocity = ((last_observed(obs_te, mask_te)[:, None] - fut_te) ** 2).mean()
    torch.manual_seed(0)
    model = _make(kind, obs_frames=t_obs, pred_frames=t_pred, **kw)
    with torch.no_grad():                                   # both start at the zero-velocity error
        start = ((model.eval()(obs_te, mask_te, emo) - fut_te) ** 2).mean()
    torch.testing.assert_close(start, zero_velocity)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    model.train()
    for _ in range(200):
        obs, fut = _motion(64, t_obs, t_pred, g)            # fresh walkers every step
        mask = torch.rand(obs.shape[:3], generator=g) > 0.1
        mask[:, -1] = True
        loss = ((model(obs, mask, emo[:64]) - fut) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        err = ((model.eval()(obs_te, mask_te, emo) - fut_te) ** 2).mean()
    # seeded, so this is one fixed run: gru ~0.34, dct ~0.15 of the zero-velocity error
    assert err < 0.5 * zero_velocity, (float(err), float(zero_velocity))


def test_configs_validate_and_parameters_count():
    with pytest.raises(ValueError, match="norm"):
        DCTMLPConfig(norm="batch")
    with pytest.raises(ValueError, match="dropout"):
        GRUSeq2SeqConfig(dropout=1.0)
    with pytest.raises(ValueError, match="pred_frames"):
        GRUSeq2SeqConfig(pred_frames=0)
    assert GRUSeq2SeqConfig(hidden=8).to_dict()["hidden"] == 8
    model = DCTMLP(DCTMLPConfig())
    assert num_parameters(model) == sum(p.numel() for p in model.parameters()) > 0
    assert "dct" not in model.state_dict()                  # a constant, rebuilt from the config
