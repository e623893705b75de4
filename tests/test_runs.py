"""One directory, one run: unique default directories, refusal of a directory that holds another run,
resume errors that say what to do, checks before any training, evaluate.py matching a checkpoint to
its config and split, and runs that repeat bit for bit."""
import hashlib
import json
import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from ewarenet.training.runs import CHECKPOINT_KEY, RUN_FILE, claim_run_dir
from tests.conftest import ROOT, compose_train

SMOKE = ["experiment=smoke", "trainer.max_epochs=1", "test=false", "export=false"]


# --- directories ------------------------------------------------------------------------------

RESOLVE_RUN_DIR = r"""
import sys
sys.path.insert(0, sys.argv[1])
import train                                    # registers ${run_tag:}
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from omegaconf import OmegaConf
with initialize_config_dir(config_dir=sys.argv[1] + "/conf", version_base="1.3"):
    OmegaConf.register_new_resolver("now", lambda fmt: "2026-12-12/10-00-00", replace=True)   # the same second
    cfg = compose("train", return_hydra_config=True)
HydraConfig.instance().set_config(cfg)
dirs = [OmegaConf.select(cfg, "hydra.run.dir"), OmegaConf.select(cfg, "hydra.sweep.dir")]
print(dirs[0], dirs[1], OmegaConf.select(cfg, "hydra.run.dir"))
"""


@pytest.mark.slow
def test_runs_started_in_the_same_second_get_their_own_directories():
    procs = [subprocess.Popen([sys.executable, "-c", RESOLVE_RUN_DIR, str(ROOT)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = []
    for p in procs:
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, err[-2000:]
        outs.append(out.split())
    (run_a, sweep_a, again_a), (run_b, sweep_b, _) = outs
    assert run_a == again_a                          # stable within a process (DDP ranks get this one)
    assert run_a != run_b and sweep_a != sweep_b
    assert run_a.startswith("outputs/synthetic_walks-transformer/2026-12-12/10-00-00")


@pytest.mark.slow
def test_a_directory_holding_a_run_is_refused_and_left_intact(tmp_path):
    from train import train

    run = tmp_path / "run"
    train(compose_train(run, SMOKE))
    before = {p: p.read_bytes() for p in run.rglob("*") if p.is_file()}
    with pytest.raises(FileExistsError, match=r"already holds a run .*resume=true.*hydra\.run\.dir"):
        train(compose_train(run, [*SMOKE, "seed=1"]))
    assert {p: p.read_bytes() for p in run.rglob("*") if p.is_file()} == before


def test_a_failed_config_check_leaves_the_directory_free(tmp_path):
    from train import train

    run = tmp_path / "run"
    with pytest.raises(ValueError, match="experiment=smoke supports"):
        train(compose_train(run, [*SMOKE, "model=transformer"]))
    assert not (run / RUN_FILE).exists()


def _claim(run_dir, queue):
    try:
        queue.put(claim_run_dir(Path(run_dir), False)["run_id"])
    except FileExistsError:
        queue.put(None)


def test_racing_runs_claim_a_directory_once(tmp_path):
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    procs = [ctx.Process(target=_claim, args=(tmp_path / "run", queue)) for _ in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    ids = [queue.get(timeout=10) for _ in procs]
    winners = [i for i in ids if i]
    assert len(winners) == 1
    assert json.loads((tmp_path / "run" / RUN_FILE).read_text())["run_id"] == winners[0]


def test_stage_1_restarts_only_inside_its_own_pipeline(tmp_path):
    first = claim_run_dir(tmp_path / "ecn", False, parent="pipeline-a")
    assert claim_run_dir(tmp_path / "ecn", False, parent="pipeline-a") == first
    with pytest.raises(FileExistsError):
        claim_run_dir(tmp_path / "ecn", False, parent="pipeline-b")
    with pytest.raises(FileExistsError):
        claim_run_dir(tmp_path / "ecn", False)


# --- resume -----------------------------------------------------------------------------------

@pytest.mark.slow
def test_truncated_last_checkpoint_is_named_on_resume(tmp_path):
    from train import train

    run = tmp_path / "run"
    train(compose_train(run, SMOKE))
    last = run / "checkpoints" / "last.ckpt"
    with open(last, "r+b") as f:
        f.truncate(last.stat().st_size // 2)
    with pytest.raises(RuntimeError, match="truncated or corrupt") as err:
        train(compose_train(run, [*SMOKE, "trainer.max_epochs=2", "resume=true"]))
    msg = str(err.value)
    assert str(last) in msg and "best-epoch=000.ckpt" in msg and "new run" in msg


def test_pipeline_resume_in_an_empty_directory_is_an_error(tmp_path):
    from train import train

    run = tmp_path / "run"
    with pytest.raises(FileNotFoundError, match=r"resume=true: .* holds no run to resume"):
        train(compose_train(run, ["experiment=smoke_intent", "resume=true"]))
    assert not (run / "ecn").exists()                # nothing trained


# --- checks before training -------------------------------------------------------------------

def test_2d_forecasting_data_with_a_3d_emotion_stage_fails_before_training(tmp_path):
    from tests.test_dataset_configs_e2e import posetrack_corpus
    from train import train

    run = tmp_path / "run"
    with pytest.raises(ValueError, match=r"C = 2 .*data@ecn\.data=synthetic \(C = 3\).*data@ecn\.data=synthetic_2d"):
        train(compose_train(run, posetrack_corpus(tmp_path / "posetrack")))
    assert not (run / "ecn").exists() and not (run / RUN_FILE).exists()


def test_2d_forecasting_data_with_a_3d_ecn_path_fails_before_training(tmp_path):
    from ewarenet.export.emotion import export_emotion_net
    from ewarenet.models.ecn import ECNConfig, EmotionNet
    from tests.test_dataset_configs_e2e import posetrack_corpus
    from train import train

    net = EmotionNet(ECNConfig(image_size=(32, 32), channels=(4, 8, 4), padding=1, head="pooled"))
    ecn = export_emotion_net(net, tmp_path / "ecn3d", fps=30.0)
    with pytest.raises(ValueError, match=rf"ecn_path={ecn}.* takes C = 3"):
        train(compose_train(tmp_path / "run", [*posetrack_corpus(tmp_path / "posetrack"), f"model.ecn_path={ecn}"]))


# --- evaluate.py ------------------------------------------------------------------------------

def _evaluate(entries, out):
    from omegaconf import OmegaConf

    from evaluate import evaluate

    return evaluate(OmegaConf.create({"runs": [str(e) for e in entries], "checkpoint": "best", "split": "test",
                                      "batch_size": 64, "out_dir": str(out)}))


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    from train import train

    base = tmp_path_factory.mktemp("two_runs")
    runs = []
    for seed in (0, 1):
        run = base / f"seed{seed}"
        metrics = train(compose_train(run, [*SMOKE, f"seed={seed}"]))
        runs.append((run, run / metrics["best_checkpoint"]))
    return runs


@pytest.mark.slow
def test_every_run_file_carries_the_run_id(two_runs):
    (run, best), _ = two_runs
    run_id = json.loads((run / RUN_FILE).read_text())["run_id"]
    from omegaconf import OmegaConf

    assert OmegaConf.load(run / "config.yaml").run_id == run_id
    assert json.loads((run / "split.json").read_text())["run_id"] == run_id
    assert json.loads((run / "metrics.json").read_text())["run_id"] == run_id
    for ckpt in (best, run / "checkpoints" / "last.ckpt"):
        assert torch.load(ckpt, map_location="cpu", weights_only=True)[CHECKPOINT_KEY]["run_id"] == run_id


@pytest.mark.slow
def test_evaluate_refuses_another_runs_checkpoint(two_runs, tmp_path):
    (run0, _), (_, best1) = two_runs
    stray = run0 / "checkpoints" / "stray-from-seed1.ckpt"
    stray.write_bytes(best1.read_bytes())
    try:
        with pytest.raises(ValueError, match="do not come from one run") as err:
            _evaluate([stray], tmp_path / "eval")
    finally:
        stray.unlink()
    assert str(stray) in str(err.value) and str(run0 / "config.yaml") in str(err.value)


@pytest.mark.slow
def test_evaluate_refuses_a_split_that_is_not_the_runs(two_runs, tmp_path):
    (run0, _), _ = two_runs
    split_path = run0 / "split.json"
    original = split_path.read_text()
    split = json.loads(original)
    split["keys"]["train"].append(split["keys"]["test"].pop())     # a test gait the model trained on
    split_path.write_text(json.dumps(split))
    try:
        with pytest.raises(ValueError, match=r"split rebuilt from .*config\.yaml differs from .*split\.json "
                                             r"\(1 train keys, 1 test keys\)"):
            _evaluate([run0], tmp_path / "eval")
    finally:
        split_path.write_text(original)
    assert len(_evaluate([run0], tmp_path / "eval2")) == 1        # untouched, it evaluates


# --- reproducibility --------------------------------------------------------------------------

REPEAT = r"""
import hashlib, json, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
import torch
from tests.conftest import compose_train
from train import train
run = Path(sys.argv[2])
m = train(compose_train(run, ["experiment=smoke", "trainer.max_epochs=2", "export=false", "data.num_workers=2"]))
sd = torch.load(run / m["best_checkpoint"], map_location="cpu", weights_only=True)["state_dict"]
digest = hashlib.sha256(b"".join(sd[k].numpy().tobytes() for k in sorted(sd))).hexdigest()
print(json.dumps({"weights": digest, "test": m["test"], "best_val": m["best_val"], "env": m["environment"]}))
"""


@pytest.mark.slow
def test_two_identical_runs_agree_bit_for_bit(tmp_path):
    """Two processes with different hash seeds (set / dict order of strings), data-loading workers
    (per-worker seeds) and the same seed: the same weights and metrics, deterministic algorithms on."""
    procs = [subprocess.Popen([sys.executable, "-c", REPEAT, str(ROOT), str(tmp_path / f"r{i}")],
                              env={**os.environ, "PYTHONHASHSEED": str(i)}, cwd=tmp_path,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for i in (1, 2)]
    results = []
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err[-3000:]
        results.append(json.loads(out.strip().splitlines()[-1]))
    a, b = results
    assert a["env"]["deterministic"] is True and a["env"]["threads"] == torch.get_num_threads()
    assert set(a["test"]) >= {"test/emotion_acc", "test/loss"}
    assert a == b
