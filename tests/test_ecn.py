import pytest
import torch

from ewarenet.models.ecn import ECN, ECNConfig, EmotionNet, feature_map_size, split_probabilities


def test_paper_size_network_is_proxemos():
    """ProxEmo's layer list at 244 x 244 has 334,849 parameters and a 4 x 4 = 16 output map."""
    cfg = ECNConfig()                       # defaults = paper size
    net = ECN(cfg)
    assert sum(p.numel() for p in net.parameters()) == 334_849
    assert feature_map_size(244, 0) == 10   # the 3x3 stride-2 head turns 10 x 10 into 4 x 4
    convs = [m for m in net.modules() if isinstance(m, torch.nn.Conv2d)]
    assert [(c.in_channels, c.out_channels, c.groups) for c in convs] == [
        (3, 32, 1), (32, 128, 1), (128, 128, 4), (128, 256, 4), (256, 256, 4), (256, 64, 4), (64, 1, 1)]
    assert convs[-1].stride == (2, 2)
    out = net.eval()(torch.rand(2, 3, 244, 244) * 255)
    assert out.shape == (2, 16)


def test_logits_can_be_negative():
    """No ReLU on the logits (ProxEmo's bug): a trained net must be able to push a class below 0."""
    net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled"))
    assert not isinstance(list(net.ecn.head.modules())[-1], torch.nn.ReLU)
    with torch.no_grad():
        net.ecn.head[0].bias.fill_(-5.0)
    assert (net.eval()(torch.randn(3, 75, 16, 3)) < 0).all()


@pytest.mark.parametrize("size", [[32, 32], [48, 32], [64, 64]])
def test_pooled_head_works_at_small_sizes(size):
    net = EmotionNet(ECNConfig(image_size=size, channels=[4, 8, 4], padding=1, head="pooled")).eval()
    assert net(torch.randn(5, 40, 16, 3)).shape == (5, 16)


def test_too_small_image_is_a_clear_error():
    with pytest.raises(ValueError, match="feature map"):
        ECNConfig(image_size=[32, 32], padding=0, head="pooled")
    with pytest.raises(ValueError, match="head"):
        ECNConfig(head="relu")


def test_split_probabilities_sums_groups():
    logits = torch.randn(6, 16)
    emo, view = split_probabilities(logits)
    p = torch.softmax(logits, -1)
    torch.testing.assert_close(emo[:, 2], p[:, 8:12].sum(1))          # class = 4 * emotion + group
    torch.testing.assert_close(view[:, 1], p[:, [1, 5, 9, 13]].sum(1))
    torch.testing.assert_close(emo.sum(1), torch.ones(6))


def test_emotion_net_scripts_and_matches_eager():
    net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled")).eval()
    scripted = torch.jit.script(net)
    for shape in [(1, 30, 16, 3), (7, 90, 16, 3)]:
        x = torch.randn(shape)
        torch.testing.assert_close(scripted(x), net(x))


def test_two_channel_network_for_image_plane_gaits():
    net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled", in_channels=2)).eval()
    assert net.ecn.features[0].in_channels == 2
    assert net(torch.randn(3, 40, 16, 2)).shape == (3, 16)


def proxemo_order(ecn, images):
    """ProxEmo's layer order (each ReLU before its max-pool), in NCHW: the reference for the faster
    eval path (max-pool before ReLU, channels-last)."""
    x = (images.transpose(-1, -2) * ecn.input_scale).contiguous()
    layers = list(ecn.features)
    i = 0
    while i < len(layers):
        if isinstance(layers[i], torch.nn.MaxPool2d) and i + 1 < len(layers) and isinstance(layers[i + 1], torch.nn.ReLU):
            x, i = layers[i](torch.relu(x)), i + 2
        else:
            x, i = layers[i](x).contiguous(), i + 1
    return ecn.head(x)


@pytest.mark.parametrize("cfg", [dict(image_size=[32, 32], channels=[8, 16, 8], padding=1, head="pooled"),
                                 dict(image_size=[244, 244], channels=[4, 8, 4], head="proxemo")])
def test_fast_layers_equal_proxemo_order(cfg):
    torch.manual_seed(0)
    net = EmotionNet(ECNConfig(**cfg))
    for m in net.modules():                      # non-trivial batch-norm statistics
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
    images = net.embed(torch.randn(5, 40, 16, 3))
    with torch.no_grad():
        net.eval()
        want = proxemo_order(net.ecn, images)
        torch.testing.assert_close(net.ecn(images), want, rtol=0, atol=1e-5)       # eval: channels-last
        torch.testing.assert_close(torch.jit.script(net.ecn)(images), want, rtol=0, atol=1e-5)
        for m in net.modules():                  # training (dropout off, batch statistics): exactly equal
            if isinstance(m, torch.nn.Dropout):
                m.p = 0.0
        net.train()
        torch.testing.assert_close(net.ecn(images), proxemo_order(net.ecn, images), rtol=0, atol=0)
