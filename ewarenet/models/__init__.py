"""Plain ``nn.Module``s: scriptable, no Lightning, no Hydra."""
from ewarenet.models.ecn import ECN, ECNConfig, EmotionNet, split_probabilities

__all__ = ["ECN", "ECNConfig", "EmotionNet", "split_probabilities"]
