"""End-to-end: real fit -> test(best) -> reload -> export -> load in a clean process; resume; evaluate; DDP."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from ewarenet.models.ecn import split_probabilities
from ewarenet.training.tasks.emotion import EmotionTask

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow

CLEAN_LOAD = r"""
import json, sys, torch
files = {"manifest.json": ""}
m = torch.jit.load(sys.argv[1], _extra_files=files)
case = torch.load(sys.argv[2])
out = {"lightning_imported": any(k.split(".")[0] in ("lightning", "pytorch_lightning", "ewarenet") for k in sys.modules),
       "manifest": json.loads(files["manifest.json"]), "diffs": []}
for x, emo, view in zip(case["inputs"], case["emotion"], case["view"]):
    e, v = m(x)
    out["diffs"].append(max(float((e - emo).abs().max()), float((v - view).abs().max())))
    out["sums"] = float(e.sum(1).mean())
print(json.dumps(out))
"""


def test_fit_test_reload_export_roundtrip(train_cfg, tmp_path):
    from train import train

    cfg = train_cfg(["experiment=smoke"])
    metrics = train(cfg)
    run = Path(cfg.paths.output_dir)
    for f in ["config.yaml", "metrics.json", "split.json", "export/ecn.pt", "export/manifest.json", "checkpoints/last.ckpt"]:
        assert (run / f).is_file(), f
    assert list((run / "tensorboard").glob("events.out.tfevents.*"))
    assert json.loads((run / "metrics.json").read_text())["test"] == metrics["test"]
    best = run / metrics["best_checkpoint"]
    assert best.name.startswith("best-") and best.is_file()
    # the best checkpoint is the one with the best *validation* score, and test used it
    state = torch.load(best, map_location="cpu", weights_only=False)
    cb = next(v for k, v in state["callbacks"].items() if k.startswith("ModelCheckpoint"))
    assert float(cb["best_model_score"]) == pytest.approx(metrics["best_val"]["val/emotion_acc"])
    for k in ("emotion_acc", "emotion_balanced_acc", "view_acc", "emotion_recall_sad"):
        assert 0.0 <= metrics["test"][f"test/{k}"] <= 1.0

    # reload from the checkpoint (Lightning loads with weights_only=True: hparams must be plain)
    task = EmotionTask.load_from_checkpoint(best, map_location="cpu").eval()
    assert isinstance(task.hparams.net, dict)

    # the artifact, loaded in a fresh interpreter that never imports lightning or ewarenet
    g = torch.Generator().manual_seed(1)
    inputs = [torch.randn(1, 33, 16, 3, generator=g), torch.randn(9, 75, 16, 3, generator=g)]
    with torch.no_grad():
        outs = [split_probabilities(task(x)) for x in inputs]
    case = tmp_path / "case.pt"
    torch.save({"inputs": inputs, "emotion": [o[0] for o in outs], "view": [o[1] for o in outs]}, case)
    res = subprocess.run([sys.executable, "-c", CLEAN_LOAD, str(run / "export/ecn.pt"), str(case)],
                         capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["lightning_imported"] is False
    assert max(out["diffs"]) < 1e-5 and out["sums"] == pytest.approx(1.0, abs=1e-5)
    man = out["manifest"]
    assert man["emotions"] == ["happy", "sad", "angry", "neutral"] and len(man["skeleton"]["joints"]) == 16
    assert man["image_size"] == [32, 32] and man["fps"] == 30.0 and man["package_version"]
    assert json.loads((run / "export/manifest.json").read_text())["ecn.pt"]["config_hash"] == metrics["config_hash"]


def test_artifact_rejects_bad_input(train_cfg):
    from train import train

    cfg = train_cfg(["experiment=smoke", "test=false", "trainer.max_epochs=1"])
    train(cfg)
    m = torch.jit.load(str(Path(cfg.paths.output_dir) / "export/ecn.pt"))
    with pytest.raises(Exception, match=r"\(N, T, 16, 3\)"):
        m(torch.randn(2, 30, 17, 3))
    bad = torch.randn(2, 30, 16, 3)
    bad[1, 4, 2, 0] = float("nan")
    with pytest.raises(Exception, match="NaN"):
        m(bad)


def test_interrupted_run_resumes_from_last_checkpoint(train_cfg):
    from train import train

    cfg = train_cfg(["experiment=smoke", "trainer.max_epochs=1", "test=false", "export=false"], name="r")
    first = train(cfg)
    last = Path(cfg.paths.output_dir) / "checkpoints/last.ckpt"
    state = torch.load(last, map_location="cpu", weights_only=False)
    steps_per_epoch = state["global_step"]
    assert first["epochs_trained"] == 1 and first["started_at_epoch"] == 0 and steps_per_epoch > 0
    second = train(train_cfg(["experiment=smoke", "trainer.max_epochs=3", "resume=true"], name="r"))
    assert second["resumed_from"] == "checkpoints/last.ckpt"
    assert second["started_at_epoch"] == 1 and second["epochs_trained"] == 3      # continued, not restarted
    state = torch.load(last, map_location="cpu", weights_only=False)
    assert state["global_step"] == 3 * steps_per_epoch
    # the cosine schedule was stretched to the resumed run's 3 epochs, not kept at the first run's 1
    assert state["lr_schedulers"][0]["T_max"] == 3


def test_resume_without_checkpoint_is_a_clear_error(train_cfg):
    from train import train

    with pytest.raises(FileNotFoundError, match="resume=true"):
        train(train_cfg(["experiment=smoke", "resume=true"], name="fresh"))


def test_evaluate_aggregates_seeds(train_cfg, tmp_path):
    from omegaconf import OmegaConf

    from evaluate import evaluate
    from train import train

    runs = []
    for seed in (0, 1):
        cfg = train_cfg(["experiment=smoke", f"seed={seed}", "export=false"], name=f"sweep/{seed}")
        runs.append(train(cfg))
    out = tmp_path / "eval"
    table = evaluate(OmegaConf.create({"runs": [str(tmp_path / "sweep")], "checkpoint": "best", "split": "test",
                                       "batch_size": 64, "out_dir": str(out)}))
    assert len(table) == 1 and table.iloc[0]["n"] == 2 and table.iloc[0]["seeds"] == "0 1"
    accs = [r["test"]["test/emotion_acc"] for r in runs]
    assert table.iloc[0]["emotion_acc_mean"] == pytest.approx(sum(accs) / 2, abs=1e-6)
    md = (out / "table.md").read_text()
    assert "synthetic" in md and "ecn_cpu" in md and "±" in md and (out / "table.csv").is_file()


def test_ddp_two_cpu_processes(tmp_path):
    run = tmp_path / "ddp"
    res = subprocess.run([sys.executable, "train.py", "experiment=smoke", "trainer=ddp", "trainer.accelerator=cpu",
                          "trainer.devices=2", f"hydra.run.dir={run}"], cwd=ROOT, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    metrics = json.loads((run / "metrics.json").read_text())
    assert "test/emotion_acc" in metrics["test"] and (run / "export/ecn.pt").is_file()
    assert "world_size=2" in res.stderr or "Initializing distributed: GLOBAL_RANK: 1" in res.stderr + res.stdout


def test_evaluate_forecast_table_with_baselines(train_cfg, tmp_path):
    """Baselines (no checkpoint) and a learned model on the same windows -> one table, plot."""
    from omegaconf import OmegaConf

    from evaluate import evaluate
    from train import train

    common = ["data=synthetic_walks", "data.source.n=40", "data.source.frames=80", "data.stride=20",
              "trainer.max_epochs=2", "trainer.enable_progress_bar=false", "export=false"]
    for model in ("zero_velocity", "constant_velocity"):
        train(train_cfg([*common, f"model={model}"], name=f"t/{model}"))
    for seed in (0, 1):
        train(train_cfg([*common, "model=dct_mlp", f"seed={seed}"], name=f"t/dct{seed}"))
    out = tmp_path / "eval"
    table = evaluate(OmegaConf.create({"runs": [str(tmp_path / "t")], "checkpoint": "best", "split": "test",
                                       "batch_size": 64, "out_dir": str(out)}))
    assert sorted(table["model"]) == ["constant_velocity", "dct_mlp", "zero_velocity"]
    dct = table[table["model"] == "dct_mlp"].iloc[0]
    assert dct["n"] == 2 and dct["seeds"] == "0 1"
    md = (out / "table.md").read_text()
    assert "## synthetic_walks (forecast, test split)" in md and "mpjpe@30" in md
    # bold marks the lowest error: the row of the model with the smallest mean mpjpe@30
    best_model = table.loc[table["mpjpe@30_mean"].idxmin(), "model"]
    header = next(line for line in md.splitlines() if line.startswith("| model"))
    col = header.split("|").index(" mpjpe@30 ")
    best_row = next(line for line in md.splitlines() if line.startswith(f"| {best_model} |"))
    assert best_row.split("|")[col].strip().startswith("**")
    assert (out / "horizon_synthetic_walks.png").is_file()
    zv = table[table["model"] == "zero_velocity"].iloc[0]
    cv = table[table["model"] == "constant_velocity"].iloc[0]
    assert cv["mpjpe@30_mean"] < zv["mpjpe@30_mean"]
