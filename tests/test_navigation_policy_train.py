"""Training runs of the PPO navigation policy, seconds each: train -> save -> load -> evaluate,
resume carrying the step count on, the exported actor against SB3's deterministic predict, the
learned planner driving the benchmark's worlds (CrowdMove; EWareNet with a tiny intent.pt and gait
library), and the config's errors named."""
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from ewarenet.navigation import methods  # noqa: E402
from ewarenet.navigation.benchmark import run  # noqa: E402
from ewarenet.navigation.policy.export import ExportedPolicy, _sample  # noqa: E402
from ewarenet.navigation.policy.planner import LearnedPolicy  # noqa: E402
from ewarenet.navigation.policy.training import (check_config, intent_inputs, latest_checkpoint, make_env,  # noqa: E402
                                                 resume_target, train)
# tiny untrained intent.pt (T_obs 8, 30 fps), as the export writes it
from tests.test_contract_loader import export_dir  # noqa: E402,F401

CONF = Path(__file__).resolve().parents[1] / "conf" / "navigation"


def tiny_cfg(kind: str, tmp: Path, **kw) -> dict:
    """The quick configuration shrunk to seconds: 2 envs, 4 x 4 gait images, 2 pedestrian slots."""
    cfg = yaml.safe_load((CONF / "train_policy.yaml").read_text())
    for key in ("defaults", "hydra"):
        cfg.pop(key)
    cfg.update(yaml.safe_load((CONF / "budget" / "quick.yaml").read_text()))
    cfg["policy"] = yaml.safe_load((CONF / "policy" / f"{kind}.yaml").read_text())
    cfg.update(total_timesteps=128, n_envs=2, image_size=[4, 4], pedestrians=2, checkpoint_every=64,
               eval_episodes=0, outputs=str(tmp / "outputs"), stages=["empty"],
               world_overrides={"max_steps": 40})
    cfg["ppo"] = {**cfg["ppo"], "n_steps": 32, "batch_size": 32, "n_epochs": 1}
    cfg.update(kw)
    return cfg


@pytest.fixture(scope="module")
def crowdmove_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("crowdmove")
    cfg = tiny_cfg("crowdmove", tmp, eval_episodes=1, eval_scenarios=["empty"])
    return cfg, train(cfg, tmp / "outputs" / "navigation_policy" / "crowdmove" / "d" / "run")


def test_train_save_load_evaluate(crowdmove_run):
    from stable_baselines3 import PPO

    cfg, out = crowdmove_run
    run_dir = out["run_dir"]
    assert out["steps"] == 128
    for name in ("config.yaml", "model.zip", "progress.json", "vecnormalize.pkl", "export/policy.pt",
                 "export/policy.json", "eval.json", "eval/nav_table.md"):
        assert (run_dir / name).is_file(), name
    assert latest_checkpoint(run_dir).name == "ppo_128_steps.zip"
    assert (run_dir / "checkpoints" / "ppo_vecnormalize_128_steps.pkl").is_file()
    assert list((run_dir / "tb").glob("PPO_1/events.out.tfevents.*"))
    loaded = PPO.load(str(run_dir / "model.zip"), device="cpu")
    assert loaded.num_timesteps == 128
    # evaluated against go-to-goal on the same worlds
    assert set(out["eval"]["empty"]) == {"go_to_goal", "ppo_crowdmove"}
    assert out["eval"]["empty"]["go_to_goal"] == 1.0
    m = json.loads((run_dir / "export" / "policy.json").read_text())
    assert m["policy"] == "crowdmove" and m["total_timesteps"] == 128 and m["seed"] == cfg["seed"]
    assert m["intent_artifact"] is None and m["wall_s"] > 0 and m["action_mapping"]


def test_exported_actor_matches_sb3_deterministic_predict(crowdmove_run):
    _, out = crowdmove_run
    model, net = out["model"], ExportedPolicy(out["policy_path"])
    rng = np.random.default_rng(1)
    obs = {k: _sample(s, 7, rng) for k, s in model.observation_space.spaces.items()}   # 7: not the traced batch
    want, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(net(obs), want, atol=1e-5)
    one = {k: v[3] for k, v in obs.items()}                                            # unbatched
    np.testing.assert_allclose(net(one), want[3], atol=1e-5)
    assert np.abs(want).max() <= 1.0
    with pytest.raises(KeyError, match="observation lacks"):
        net({k: v for k, v in one.items() if k != "goal"})


def test_resume_continues_the_step_count(tmp_path):
    cfg = tiny_cfg("crowdmove", tmp_path, total_timesteps=64, checkpoint_every=64)
    first = train(cfg, tmp_path / "outputs" / "navigation_policy" / "crowdmove" / "d" / "run")
    run_dir = first["run_dir"]
    assert resume_target(True, cfg["outputs"], "crowdmove") == (run_dir, run_dir / "checkpoints" / "ppo_64_steps.zip")
    again = train({**cfg, "total_timesteps": 128, "resume": True}, tmp_path / "ignored")
    assert again["run_dir"] == run_dir and again["steps"] == 128 and again["model"].num_timesteps == 128
    assert not (tmp_path / "ignored").exists()
    assert latest_checkpoint(run_dir).name == "ppo_128_steps.zip"
    assert [p.name for p in (run_dir / "tb").iterdir()] == ["PPO_1"]          # the same TensorBoard run goes on
    progress = json.loads((run_dir / "progress.json").read_text())
    assert progress["steps"] == 128 and progress["wall_s"] >= first["wall_s"]
    assert json.loads((run_dir / "export" / "policy.json").read_text())["total_timesteps"] == 128
    with pytest.raises(ValueError, match="trained policy 'crowdmove'"):
        train({**tiny_cfg("ewarenet", tmp_path), "resume": str(run_dir)}, tmp_path / "x")
    with pytest.raises(FileNotFoundError, match="not a run directory"):
        resume_target(str(tmp_path), cfg["outputs"], "crowdmove")


def _bench(tmp: Path, method: str, path: Path, artifact=None, library=None) -> list[dict]:
    cfg = {"scenarios": ["empty"], "methods": [method], "episodes": 1, "seed": 0, "workers": 1, "threads": 1,
           "pictures": False, "animate": False, "animate_method": method, "artifact": artifact and str(artifact),
           "gait_library": library and str(library), "outputs": str(tmp / "none"), "body_fps": 30, "window": None,
           "overrides": {method: {"path": str(path)}}}
    return run(cfg, tmp / "bench")["rows"]


def test_learned_crowdmove_drives_the_benchmark(crowdmove_run, tmp_path):
    _, out = crowdmove_run
    (row,) = _bench(tmp_path, "ppo_crowdmove", out["policy_path"])
    assert row["method"] == "ppo_crowdmove" and row["steps"] > 0
    assert "128 training steps" in row["note"]
    assert "128 training steps" in (tmp_path / "bench" / "nav_table.md").read_text()
    assert not methods.needs_intent(methods.load_method("ppo_crowdmove"))


def test_learned_ewarenet_calls_the_intent_model(export_dir, tmp_path):  # noqa: F811
    from ewarenet.export.gait_library import write_gait_library

    library = write_gait_library(tmp_path / "gait_library.npz", fps=30.0, per_emotion=1, seconds=4.0)
    cfg = tiny_cfg("ewarenet", tmp_path, total_timesteps=64, artifact=str(export_dir / "intent.pt"),
                   gait_library=str(library), stages=["crossing"], observation={"image_dtype": "uint8"})
    out = train(cfg, tmp_path / "run")
    m = out["model"].observation_space.spaces
    assert m["gaits"].shape == (2, 3, 4, 4) and "pedestrians" not in m     # the policy's observation, not the world's
    # the export's parity holds with f_traj's images stored as bytes too
    obs = {k: _sample(sp, 5, np.random.default_rng(2)) for k, sp in m.items()}
    assert obs["gaits"].dtype == np.uint8
    np.testing.assert_allclose(ExportedPolicy(out["policy_path"])(obs), out["model"].predict(obs, deterministic=True)[0],
                               atol=1e-5)
    manifest = json.loads((tmp_path / "run" / "export" / "policy.json").read_text())
    assert manifest["intent_artifact"] == str(export_dir / "intent.pt") and manifest["policy"] == "ewarenet"
    spec = methods.load_method("ppo_ewarenet")
    assert methods.needs_intent(spec)
    with pytest.raises(ValueError, match="reads intent.pt"):
        methods.build({**spec, "params": {**spec["params"], "path": str(out["policy_path"])}}, None)
    (row,) = _bench(tmp_path, "ppo_ewarenet", out["policy_path"], export_dir / "intent.pt", library)
    assert row["steps"] > 0 and "64 training steps" in row["note"]

    # the planner builds the policy's observation exactly as the training environment did
    artifact, library, intent = intent_inputs(cfg)
    venv = make_env(cfg, intent, library, "crossing", 1, 5)
    planner = LearnedPolicy(out["policy_path"], "ewarenet", intent)
    want = venv.reset()
    world = venv.venv.envs[0].unwrapped
    planner.reset(world)
    rng = np.random.default_rng(0)
    for step in range(4):
        have = planner.observe(world._observe())
        assert set(have) == set(want) and planner.builder.intent_calls == step + 1
        for k in want:
            np.testing.assert_array_equal(have[k], want[k], err_msg=k)
        a = rng.uniform(-1, 1, (1, 2)).astype(np.float32)
        want, _, done, _ = venv.step(a)
        assert not done[0]
    assert want["gaits_mask"].sum() > 0 and np.abs(want["gaits"]).sum() > 0     # people seen: f_traj has input


def test_config_errors_are_named(tmp_path):
    with pytest.raises(ValueError, match="policy.name must be one of"):
        check_config(tiny_cfg("crowdmove", tmp_path, policy={"name": "dqn"}))
    with pytest.raises(ValueError, match="total_timesteps"):
        check_config(tiny_cfg("crowdmove", tmp_path, total_timesteps=0))
    with pytest.raises(ValueError, match="optimizer"):
        check_config(tiny_cfg("crowdmove", tmp_path, optimizer="sgd"))
    with pytest.raises(FileNotFoundError, match="train_policy policy=crowdmove"):
        methods.build(methods.load_method("ppo_crowdmove", {"path": None, "outputs": str(tmp_path)}))
    bad = methods.load_method("ppo_crowdmove", {"policy": "dqn", "path": str(tmp_path / "p.pt")})
    with pytest.raises(ValueError, match="params.policy"):
        methods.build(bad)


def test_hydra_composes_both_policies_and_names_an_unknown_one():
    from hydra import compose, initialize_config_dir
    from hydra.errors import MissingConfigException

    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("train_policy", overrides=["policy=crowdmove", "total_timesteps=64"])
        assert cfg.policy.name == "crowdmove" and cfg.total_timesteps == 64 and cfg.n_envs >= 1
        assert compose("train_policy", overrides=["budget=full"]).optimizer == "rmsprop"
        with pytest.raises(MissingConfigException, match="policy"):
            compose("train_policy", overrides=["policy=dqn"])
