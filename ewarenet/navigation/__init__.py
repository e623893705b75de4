"""Downstream social navigation: the robot side that consumes the exported artifacts.

May import numpy, gymnasium, the consumer contract (``ewarenet.contract``) and, through the
contract's loader only, torch / onnxruntime; never the training package (models, tasks,
datamodules, export, embedding, synthetic). ``tests/test_navigation_imports.py`` guards it.

- ``comfort``: the paper's asymmetric Gaussian comfort spaces (errata fixed), C_i from emotion
  and view group, heading from the predicted motion;
- ``metrics``: navigation metrics over recorded episodes (Francis et al. 2023; the paper's three);
- ``world``: the gymnasium.Env ``ewarenet/SocialNav-v0`` (``scenario``, ``crowd``, ``lidar``,
  ``geometry`` beneath it); scenarios are ``conf/navigation/scenario/*.yaml``;
- ``intent``: ``intent.pt`` / ``.onnx`` in the loop, batched; the constant-velocity predictor;
- ``planners``: the planner interface (``reset``, ``act``) and the go-to-goal baseline;
  ``sampling_based`` (RRT, PRM through OMPL, imported lazily: ``pip install '.[nav]'``) with
  ``pursuit`` (pure pursuit), and ``reactive`` (the social-force robot).
"""

ENV_ID = "ewarenet/SocialNav-v0"

try:                                    # comfort spaces and metrics work without the nav extra
    import gymnasium
except ImportError:                     # pragma: no cover - the world needs `pip install .[nav]`
    gymnasium = None
if gymnasium is not None and ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="ewarenet.navigation.world:SocialNavEnv")
