import pytest
import torch

from ewarenet.models.transformer import EmotionForecaster, ForecasterConfig

SMALL = dict(obs_frames=10, pred_frames=6, d_model=32, heads=4, enc_layers=2, dec_layers=2, ff=64, dropout=0.0)


def _inputs(n=5, c=3, seed=0):
    g = torch.Generator().manual_seed(seed)
    obs = torch.randn(n, 10, 16, c, generator=g)
    mask = torch.rand(n, 10, 16, generator=g) > 0.1
    emo = torch.softmax(torch.randn(n, 4, generator=g), -1)
    return obs, mask, emo


def _randomise_head(m):
    torch.nn.init.normal_(m.head.weight, std=0.1)


@pytest.mark.parametrize("decoding", ["parallel", "autoregressive"])
@pytest.mark.parametrize("c", [3, 2])
def test_shapes_and_scripting(decoding, c):
    m = EmotionForecaster(ForecasterConfig(channels=c, decoding=decoding, **SMALL)).eval()
    _randomise_head(m)
    obs, mask, emo = _inputs(c=c)
    s = torch.jit.script(m)
    for n in (1, 5):
        with torch.no_grad():
            y = m(obs[:n], mask[:n], emo[:n])
            assert y.shape == (n, 6, 16, c)
            torch.testing.assert_close(s(obs[:n], mask[:n], emo[:n]), y, atol=1e-5, rtol=1e-5)


def test_untrained_model_is_zero_velocity_from_each_joints_last_sighting():
    m = EmotionForecaster(ForecasterConfig(**SMALL)).eval()
    obs, mask, emo = _inputs()
    mask[:, -1] = True
    mask[0, -2:, 4] = False                     # joint 4 of pedestrian 0 unseen in the last 2 frames
    obs[0, -2:, 4] = 999.0                      # ... and holding junk there
    y = m(obs, mask, emo)
    assert torch.equal(y[1:], obs[1:, -1:].expand(-1, 6, -1, -1))
    assert torch.equal(y[0, :, 4], obs[0, -3, 4].expand(6, -1))


def test_kv_cache_decoding_equals_reencoding_every_step():
    m = EmotionForecaster(ForecasterConfig(decoding="autoregressive", **SMALL)).eval()
    _randomise_head(m)
    obs, mask, emo = _inputs()
    with torch.no_grad():
        torch.testing.assert_close(m(obs, mask, emo), m.generate_reencoding(obs, mask, emo), atol=1e-5, rtol=1e-5)


def test_gate_makes_emotion_matter_only_when_gated():
    obs, mask, emo = _inputs()
    other = torch.roll(emo, 1, dims=1)
    outs = {}
    for gating in ("multiply", "none"):
        torch.manual_seed(0)
        m = EmotionForecaster(ForecasterConfig(gating=gating, **SMALL)).eval()
        _randomise_head(m)
        torch.nn.init.normal_(m.gate.weight, std=1.0)
        with torch.no_grad():
            outs[gating] = (m(obs, mask, emo) - m(obs, mask, other)).abs().max()
    assert outs["multiply"] > 1e-3 and outs["none"] == 0


def test_teacher_forcing_path_and_learning():
    """A short fit on straight-line walks beats zero velocity clearly in free-running decoding."""
    torch.manual_seed(0)
    for decoding in ("parallel", "autoregressive"):
        m = EmotionForecaster(ForecasterConfig(decoding=decoding, **SMALL))
        opt = torch.optim.Adam(m.parameters(), lr=3e-3)
        t = torch.arange(16, dtype=torch.float32).view(1, 16, 1, 1)
        for _ in range(300):
            v = torch.randn(32, 1, 16, 3) * 0.3
            seq = v * t + torch.randn(32, 1, 16, 3)
            obs, fut = seq[:, :10], seq[:, 10:]
            pred = m(obs, torch.ones(32, 10, 16, dtype=torch.bool), torch.full((32, 4), 0.25), fut)
            loss = ((pred - fut) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        m.eval()
        v = torch.randn(64, 1, 16, 3) * 0.3
        seq = v * t + torch.randn(64, 1, 16, 3)
        with torch.no_grad():
            pred = m(seq[:, :10], torch.ones(64, 10, 16, dtype=torch.bool), torch.full((64, 4), 0.25))
        err = ((pred - seq[:, 10:]) ** 2).mean()
        zero_v = ((seq[:, 9:10] - seq[:, 10:]) ** 2).mean()
        assert err < 0.6 * zero_v, (decoding, float(err), float(zero_v))


def test_config_errors():
    with pytest.raises(ValueError, match="gating"):
        ForecasterConfig(gating="add")
    with pytest.raises(ValueError, match="divisible"):
        ForecasterConfig(d_model=30, heads=4)


def test_eval_attention_equals_scaled_dot_product_attention():
    """Inference computes attention as two matrix products (faster for short sequences on a CPU):
    the same as F.scaled_dot_product_attention, which training and causal decoding keep."""
    import torch.nn.functional as F
    from ewarenet.models.transformer import Attention
    torch.manual_seed(0)
    att = Attention(32, 4, 0.0).eval()
    x, ctx = torch.randn(6, 9, 32), torch.randn(6, 11, 32)
    k, v = att.keys_values(ctx)
    q = att.split(att.q(x))
    y = F.scaled_dot_product_attention(q, k, v)
    want = att.out(y.transpose(1, 2).reshape(6, 9, 32))
    torch.testing.assert_close(att(x, ctx), want, rtol=0, atol=1e-5)
    torch.testing.assert_close(torch.jit.script(att)(x, ctx), want, rtol=0, atol=1e-5)
