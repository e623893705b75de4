"""The training behind ``python -m ewarenet.navigation.train_policy`` (see that module's docstring
for the command, the run directory and ``resume``): plain values in, torch and stable-baselines3
here (the one navigation subpackage allowed them), Hydra only in the entry point.
"""
from __future__ import annotations

import dataclasses
import json
import logging
import os
import re
import secrets
import time
from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback

log = logging.getLogger(__name__)
POLICIES = ("ewarenet", "crowdmove")
OPTIMIZERS = ("adam", "rmsprop")
RUNS = "navigation_policy"
CHECKPOINT = re.compile(r"ppo_(\d+)_steps\.zip$")


# --- the run directory ----------------------------------------------------------------------------
def check_config(cfg: dict, where: str = "train_policy config") -> None:
    """Fail naming the key for the values a run cannot start with."""
    policy = (cfg.get("policy") or {}).get("name")
    if policy not in POLICIES:
        raise ValueError(f"{where}: policy.name must be one of {POLICIES} (policy=ewarenet | policy=crowdmove), "
                         f"got {policy!r}")
    if cfg.get("optimizer", "adam") not in OPTIMIZERS:
        raise ValueError(f"{where}: optimizer must be one of {OPTIMIZERS}, got {cfg.get('optimizer')!r}")
    for key in ("total_timesteps", "n_envs", "checkpoint_every"):
        if not isinstance(cfg.get(key), int) or isinstance(cfg.get(key), bool) or cfg[key] < 1:
            raise ValueError(f"{where}: {key} must be a positive integer, got {cfg.get(key)!r}")
    if not cfg.get("stages"):
        raise ValueError(f"{where}: stages must list at least one scenario")
    if cfg.get("vec", "dummy") not in ("dummy", "subproc"):
        raise ValueError(f"{where}: vec must be dummy or subproc, got {cfg.get('vec')!r}")


def new_run_dir(outputs: str | Path, policy: str, tag: str | None = None) -> Path:
    """``<outputs>/navigation_policy/<policy>/<date>/<time>-<tag>``."""
    return (Path(outputs) / RUNS / policy / time.strftime("%Y-%m-%d")
            / f"{time.strftime('%H-%M-%S')}-{tag or secrets.token_hex(3)}")


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the most steps in ``run_dir/checkpoints`` (None if there is none)."""
    found = [(int(m.group(1)), p) for p in (run_dir / "checkpoints").glob("ppo_*_steps.zip")
             if (m := CHECKPOINT.search(p.name))]
    return max(found)[1] if found else None


def resume_target(resume, outputs: str | Path, policy: str) -> tuple[Path, Path] | None:
    """``(run_dir, checkpoint)`` for ``resume`` (false / true / a run dir / a checkpoint .zip), or None."""
    if resume in (None, False, "false", "False", ""):
        return None
    if resume in (True, "true", "True"):
        root = Path(outputs) / RUNS / policy
        runs = sorted((p.parent.parent for p in root.glob("**/checkpoints/ppo_*_steps.zip")),
                      key=lambda d: latest_checkpoint(d).stat().st_mtime) if root.is_dir() else []
        if not runs:
            raise FileNotFoundError(f"resume=true: no checkpoint under {root}/**/checkpoints/; start a run first "
                                    "or pass resume=<run dir or checkpoint .zip>")
        return runs[-1], latest_checkpoint(runs[-1])
    path = Path(str(resume))
    if path.suffix == ".zip":
        if not path.is_file():
            raise FileNotFoundError(f"resume={path}: no such checkpoint")
        return path.parent.parent, path
    ckpt = latest_checkpoint(path) if path.is_dir() else None
    if ckpt is None:
        raise FileNotFoundError(f"resume={path}: not a run directory with checkpoints/ppo_<steps>_steps.zip")
    return path, ckpt


# --- the environments -----------------------------------------------------------------------------
def intent_inputs(cfg: dict):
    """``(artifact, library, IntentModel)`` for the ewarenet policy; ``(None, None, None)`` for CrowdMove."""
    if cfg["policy"]["name"] != "ewarenet":
        return None, None, None
    from ewarenet.navigation.benchmark import intent_inputs as from_config

    return from_config(cfg)


def make_env(cfg: dict, intent, library, scenario, n_envs: int, seed: int):
    from ewarenet.navigation.policy.vec_env import make_vec_env

    return make_vec_env(cfg["policy"]["name"], scenario, n_envs=n_envs, seed=seed, intent=intent,
                        library=str(library) if library else None, image_size=tuple(cfg["image_size"]),
                        pedestrians=int(cfg["pedestrians"]), world_overrides=cfg.get("world_overrides") or None,
                        vec=cfg.get("vec", "dummy"), goal_tolerance=cfg.get("goal_tolerance"), slots=int(cfg["slots"]),
                        observation=cfg.get("observation") or None)


def ppo_kwargs(cfg: dict) -> dict:
    """PPO's keyword arguments: ``cfg["ppo"]`` and the policy's network and optimizer. ``optimizer:
    rmsprop`` is the paper's (RMSProp, ``learning_rate`` 4e-5, eps 5e-5 in ``optimizer_eps``); the
    quick run uses Adam (SB3's default, eps 1e-5), which learns in far fewer steps."""
    import torch

    from ewarenet.navigation.policy.features import policy_kwargs

    pk = policy_kwargs(cfg["policy"]["name"], **(cfg["policy"].get("sizes") or {}))
    if cfg.get("optimizer", "adam") == "rmsprop":
        pk["optimizer_class"] = torch.optim.RMSprop
        pk["optimizer_kwargs"] = {"eps": float(cfg.get("optimizer_eps", 5e-5)), "alpha": 0.99}
    if cfg.get("log_std_init") is not None:       # the Gaussian's initial spread (SB3's default 0: std 1)
        pk["log_std_init"] = float(cfg["log_std_init"])
    return {**cfg["ppo"], "policy_kwargs": pk}


# --- training -------------------------------------------------------------------------------------
def train(cfg: dict, run_dir: Path) -> dict:
    """Train (or resume) into ``run_dir``; returns ``{"model", "run_dir", "policy_path", "steps", "wall_s", "eval"}``."""
    import torch
    import yaml
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from ewarenet.navigation.policy.curriculum import CurriculumCallback, RewardTermsCallback
    from ewarenet.navigation.policy.export import export_policy
    from ewarenet.navigation.policy.vec_env import unwrap_policy_env

    check_config(cfg)
    torch.set_num_threads(int(cfg.get("threads", 1)))
    policy = cfg["policy"]["name"]
    target = resume_target(cfg.get("resume"), cfg["outputs"], policy)
    if target is not None:
        run_dir, ckpt = target
        saved = yaml.safe_load((run_dir / "config.yaml").read_text()) if (run_dir / "config.yaml").is_file() else {}
        if saved and (saved.get("policy") or {}).get("name") != policy:
            raise ValueError(f"resume={ckpt}: that run trained policy {saved['policy']['name']!r}, not {policy!r}")
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    if target is None:
        (run_dir / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    artifact, library, intent = intent_inputs(cfg)
    stages = list(cfg["stages"])
    progress_file = run_dir / "progress.json"
    progress = json.loads(progress_file.read_text()) if target is not None and progress_file.is_file() else {}
    stage = int((progress.get("curriculum") or {}).get("stage", 0))        # a resumed run starts in its stage
    venv = make_env(cfg, intent, library, stages[min(stage, len(stages) - 1)], int(cfg["n_envs"]), int(cfg["seed"]))
    if cfg.get("normalize_reward"):
        stats = ckpt.with_name(ckpt.name.replace("ppo_", "ppo_vecnormalize_").replace(".zip", ".pkl")) \
            if target is not None else None
        if stats is not None and stats.is_file():
            venv = VecNormalize.load(str(stats), venv)
        else:
            venv = VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=float(cfg["ppo"].get("gamma", 0.99)))
    tb = str(run_dir / "tb")
    if target is not None:
        model = PPO.load(str(ckpt), env=venv, tensorboard_log=tb, device="cpu")
        log.info("resuming %s from %s at step %d", run_dir, ckpt.name, model.num_timesteps)
    else:
        model = PPO("MultiInputPolicy", venv, seed=int(cfg["seed"]), tensorboard_log=tb, device="cpu", verbose=0,
                    **ppo_kwargs(cfg))
    remaining = int(cfg["total_timesteps"]) - model.num_timesteps
    curriculum = CurriculumCallback(stages, threshold=float(cfg["success_threshold"]), window=int(cfg["success_window"]))
    if progress.get("curriculum"):
        curriculum.load_state_dict(progress["curriculum"])
    checkpoints = CheckpointCallback(max(int(cfg["checkpoint_every"]) // int(cfg["n_envs"]), 1),
                                     str(run_dir / "checkpoints"), name_prefix="ppo",
                                     save_vecnormalize=bool(cfg.get("normalize_reward")))
    t0, wall_before = time.time(), float(progress.get("wall_s", 0.0))
    clock = lambda: wall_before + time.time() - t0
    keeper = ProgressFile(progress_file, checkpoints.save_freq, clock, curriculum)
    if remaining > 0:
        model.learn(remaining, callback=CallbackList([curriculum, RewardTermsCallback(), checkpoints, keeper]),
                    reset_num_timesteps=target is None, tb_log_name="PPO", progress_bar=False)
    else:
        log.info("%s: already at %d of %d steps", run_dir, model.num_timesteps, cfg["total_timesteps"])
    wall, steps = clock(), int(model.num_timesteps)
    keeper.write(steps)
    policy_env = unwrap_policy_env(venv)
    model.save(str(run_dir / "model.zip"))
    if cfg.get("normalize_reward"):
        venv.save(str(run_dir / "vecnormalize.pkl"))
    extra = {"policy": policy, "action_mapping": action_mapping(), "total_timesteps": steps, "wall_s": wall,
             "hardware": hardware(), "seed": int(cfg["seed"]), "n_envs": int(cfg["n_envs"]),
             "observation_config": dataclasses.asdict(policy_env.config), "slots": int(cfg["slots"]),
             "goal_tolerance": cfg.get("goal_tolerance"),
             "stages": stages, "final_stage": int(curriculum.stage), "curriculum": curriculum.history,
             "world_overrides": cfg.get("world_overrides") or {},
             "intent_artifact": str(artifact) if artifact else None, "gait_library": str(library) if library else None,
             "intent_run": intent_run(artifact), "body_fps": cfg["body_fps"] if artifact else None,
             "window": intent.window if intent is not None else None, "run_dir": str(run_dir)}
    policy_path = export_policy(model, run_dir / "export", extra)
    venv.close()
    log.info("%s: %d steps in %.1f min (%.0f steps/s); exported %s", policy, steps, wall / 60,
             steps / max(wall, 1e-9), policy_path)
    result = {"model": model, "run_dir": run_dir, "policy_path": policy_path, "steps": steps, "wall_s": wall}
    if int(cfg.get("eval_episodes") or 0) > 0:
        result["eval"] = evaluate(policy_path, cfg, artifact, library, run_dir / "eval")
        (run_dir / "eval.json").write_text(json.dumps(result["eval"], indent=2) + "\n")
        for sc, rates in result["eval"].items():
            log.info("eval %s: success %s", sc, ", ".join(f"{m} {100 * r:.0f} %" for m, r in rates.items()))
    return result


class ProgressFile(BaseCallback):
    """``progress.json`` next to every checkpoint: steps, wall time (summed over resumes) and the
    curriculum stage, so an interrupted run resumes at its stage and keeps its clock."""

    def __init__(self, path: Path, every: int, clock, curriculum):
        super().__init__()
        self.path, self.every, self.clock, self.curriculum = path, every, clock, curriculum

    def _on_step(self) -> bool:
        if self.n_calls % self.every == 0:
            self.write(self.num_timesteps)
        return True

    def write(self, steps: int) -> None:
        wall = self.clock()
        log.info("%d steps, %.1f min (%.0f steps/s), curriculum stage %d, success %.0f %% over the last %d episodes",
                 steps, wall / 60, steps / max(wall, 1e-9), self.curriculum.stage, 100 * self.curriculum.success_rate,
                 len(self.curriculum.outcomes))
        self.path.write_text(json.dumps({"steps": int(steps), "wall_s": wall, "steps_per_s": steps / wall if wall > 0
                                         else None, "curriculum": self.curriculum.state_dict()}, indent=2) + "\n")


def evaluate(policy_path: Path, cfg: dict, artifact, library, out_dir: Path) -> dict:
    """The exported policy against go-to-goal on ``eval_scenarios`` (``eval_episodes`` each, the
    benchmark's seeds and worlds): ``{scenario: {method: success rate}}`` and the benchmark's table."""
    from ewarenet.navigation.benchmark import run

    method = f"ppo_{cfg['policy']['name']}"
    bench = {"scenarios": list(cfg["eval_scenarios"]), "methods": ["go_to_goal", method],
             "episodes": int(cfg["eval_episodes"]), "seed": 1000, "workers": 1, "threads": 1, "pictures": False,
             "animate": False, "animate_method": method, "artifact": str(artifact) if artifact else None,
             "gait_library": str(library) if library else None, "outputs": cfg["outputs"],
             "body_fps": cfg["body_fps"], "window": cfg.get("window"), "overrides": {method: {"path": str(policy_path)}}}
    rows = run(bench, out_dir)["rows"]
    out: dict = {}
    for r in rows:
        out.setdefault(r["scenario"], {}).setdefault(r["method"], []).append(r["success"])
    return {sc: {m: sum(v) / len(v) for m, v in ms.items()} for sc, ms in out.items()}


def action_mapping() -> dict:
    """What the environment did with the policy's [-1, 1]^2 action (``policy.actions``)."""
    from ewarenet.navigation.policy import actions

    return {"v": "(a_0 + 1) / 2 * v_max", "w": "a_1 * w_max", "clip": [-1.0, 1.0], "module": actions.__name__,
            "function": "to_world"}


def intent_run(artifact) -> str | None:
    """The intent artifact's run (the directory above ``export/``)."""
    return str(Path(artifact).resolve().parent.parent) if artifact else None


def hardware() -> str:
    import platform

    import torch
    return f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, torch {torch.get_num_threads()} thread(s)"
