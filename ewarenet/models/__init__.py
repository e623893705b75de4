"""Plain ``nn.Module``s: scriptable, no Lightning, no Hydra.

Emotion: ``ECN`` / ``EmotionNet`` (``ecn.py``). Forecasting, all with
``forward(obs, mask, emotion) -> future``: ``EmotionForecaster`` (``forecaster.py``), the
zero / constant / root velocity baselines (``baselines.py``), ``GRUSeq2Seq`` and ``DCTMLP``
(``seq_baselines.py``).
"""
from ewarenet.models.baselines import ConstantVelocity, RootVelocity, ZeroVelocity, fill_unobserved, last_observed
from ewarenet.models.ecn import ECN, ECNConfig, EmotionNet, split_probabilities
from ewarenet.models.forecaster import EmotionForecaster, ForecasterConfig
from ewarenet.models.seq_baselines import DCTMLP, DCTMLPConfig, GRUSeq2Seq, GRUSeq2SeqConfig

__all__ = ["ECN", "ECNConfig", "EmotionNet", "split_probabilities", "EmotionForecaster", "ForecasterConfig",
           "ZeroVelocity", "ConstantVelocity", "RootVelocity", "last_observed", "fill_unobserved",
           "GRUSeq2Seq", "GRUSeq2SeqConfig", "DCTMLP", "DCTMLPConfig"]
