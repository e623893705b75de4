"""Train the paper's PPO navigation policy (or the CrowdMove baseline) on the crowd world.

    python -m ewarenet.navigation.train_policy policy=ewarenet             # quick: conf/navigation/budget/quick.yaml
    python -m ewarenet.navigation.train_policy policy=crowdmove total_timesteps=20000
    python -m ewarenet.navigation.train_policy policy=ewarenet budget=full vec=subproc n_envs=16
    python -m ewarenet.navigation.train_policy policy=ewarenet resume=true # the newest run's latest checkpoint
    python -m ewarenet.navigation.train_policy policy=ewarenet resume=outputs/navigation_policy/ewarenet/<date>/<run>

Hydra (``conf/navigation/train_policy.yaml``, groups ``policy/`` and ``budget/``) is confined to
``main``; ``policy.training.train(cfg, run_dir)`` takes the composed config as plain values. The run directory
``outputs/navigation_policy/<policy>/<date>/<time>-<tag>/`` gets ``config.yaml``, ``tb/``
(TensorBoard: SB3's losses, the reward terms, the curriculum stage), ``checkpoints/`` (every
``checkpoint_every`` steps: the model and, with ``normalize_reward``, the VecNormalize stats),
``progress.json`` (steps and wall time so far, summed over resumes), ``model.zip`` and at the end
``export/policy.pt`` + ``export/policy.json`` (``policy/export.py``) and ``eval.json``: the exported
policy against go-to-goal on ``eval_scenarios`` through the benchmark (same seeds, same worlds).

``resume``: ``true`` (the newest run of this policy under ``outputs``), a run directory or a
checkpoint ``.zip``: training continues from the latest checkpoint in the same run directory with
the step count carried on (``reset_num_timesteps=False``), up to ``total_timesteps`` in all.

The ewarenet policy reads ``intent.pt`` (``artifact``, default the newest
``outputs/**/export/intent.pt``) and the gait library beside it (``gait_library``); CrowdMove reads
neither.
"""
from __future__ import annotations

from pathlib import Path


def main() -> None:
    """The Hydra entry point; Hydra is imported here only, so ``train`` works from plain Python."""
    import hydra
    from omegaconf import OmegaConf

    from ewarenet.navigation.policy.training import POLICIES, new_run_dir, resume_target, train

    if not OmegaConf.has_resolver("policy_run_dir"):
        def run_dir(resume, outputs, policy):
            if policy not in POLICIES:
                raise ValueError(f"train_policy config: policy must be one of {POLICIES} "
                                 f"(policy=ewarenet | policy=crowdmove), got {policy!r}")
            target = resume_target(resume, outputs, policy)
            return str(target[0] if target else new_run_dir(outputs, policy))
        OmegaConf.register_new_resolver("policy_run_dir", run_dir, use_cache=True)

    @hydra.main(version_base="1.3", config_path="../../conf/navigation", config_name="train_policy")
    def _main(cfg) -> None:
        out_dir = Path(hydra.core.hydra_config.HydraConfig.get().runtime.output_dir)
        train(OmegaConf.to_container(cfg, resolve=True), out_dir)

    _main()


if __name__ == "__main__":
    main()
