"""Plain ``nn.Module``s: scriptable, no Lightning, no Hydra.

Emotion: ``ECN`` / ``EmotionNet`` (``ecn.py``). Forecasting: one file per model, registering itself
under the file's name (``registry.py`` finds them and states the forward signature they share).
The observation-mask helpers the forecasters use are in ``masks.py``.
"""
from ewarenet.models.masks import fill_unobserved, last_observed
from ewarenet.models.registry import build_forecaster, forecasting_models, register_forecaster

__all__ = ["build_forecaster", "forecasting_models", "register_forecaster", "last_observed", "fill_unobserved"]
