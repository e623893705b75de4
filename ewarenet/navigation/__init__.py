"""Downstream social navigation: the robot side that consumes the exported artifacts.

May import numpy, gymnasium, the consumer contract (``ewarenet.contract``) and, through the
contract's loader only, torch / onnxruntime; never the training side (``ewarenet.data``,
``models``, ``export``, ``training``). ``tests/test_navigation_imports.py`` and
``tests/test_layout.py`` guard it. Only
the learned policy (``policy``, imported by nothing else here) also imports torch and
stable_baselines3.

- ``comfort``: the paper's asymmetric Gaussian comfort spaces (errata fixed), C_i from emotion
  and view group, heading from the predicted motion;
- ``metrics``: navigation metrics over recorded episodes (Francis et al. 2023; the paper's three);
- ``world``: the gymnasium.Env ``ewarenet/SocialNav-v0`` (``scenario``, ``crowds``, ``lidar``,
  ``geometry`` beneath it; ``crowds`` is the crowd interface, implemented by the social-force
  ``crowd`` and the ``replay``); scenarios are ``conf/navigation/scenario/*.yaml``;
- ``body``: full-body pedestrians, a gait library's walking cycles carried along the crowd's paths
  (the world's ``gaits`` observation, scenario key ``body``);
- ``intent``: ``intent.pt`` / ``.onnx`` in the loop, batched; the constant-velocity predictor;
- ``planners``: the planner interface (``reset``, ``act``) and the go-to-goal baseline;
  ``sampling_based`` (RRT, PRM through OMPL, imported lazily: ``pip install '.[nav]'``) with
  ``pursuit`` (pure pursuit), and ``reactive`` (the social-force robot).
- ``intent_planner``: the intent-aware sampling planner (comfort spaces on predicted futures) and
  its variants ``intent`` / ``intent_uniform`` / ``constant_velocity``, with ``predictors`` (what it
  foresees people with) and ``goal_field`` (the static map's path length to the goal);
- ``benchmark``: the navigation table (``python -m ewarenet.navigation.benchmark``; Hydra only in its
  ``main``), with ``methods`` (``conf/navigation/planner/*.yaml`` -> planners), ``table`` (the
  markdown / csv) and ``figures`` (trajectories, the GIF, the comfort heat-map);
- ``replay``: real ETH / UCY crowds replayed at the control rate (scenario key ``crowd.replay``);
- ``policy``: the paper's learned PPO policy and the CrowdMove baseline (comfort-shaped scans,
  f_traj's gait images, the vectorised environment with one intent call per step, the features
  extractors, the curriculum); scenarios ``policy_empty`` / ``policy_obstacles`` / ``policy_crowd``.
"""

ENV_ID = "ewarenet/SocialNav-v0"

try:                                    # comfort spaces and metrics work without the nav extra
    import gymnasium
except ImportError:                     # pragma: no cover - the world needs `pip install .[nav]`
    gymnasium = None
if gymnasium is not None and ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="ewarenet.navigation.world:SocialNavEnv")
