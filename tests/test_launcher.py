"""Sweeps beyond one machine: hydra/launcher=submitit_slurm (the optional extra ``.[slurm]``)
composes with train.yaml and turns a sweep into the sbatch script SLURM would get; submitit's local
executor runs a sweep for real. Skipped where hydra-submitit-launcher is not installed."""
import json
import subprocess
import sys

import pytest

from ewarenet.training.runs import is_rank_zero
from tests.conftest import ROOT

pytest.importorskip("hydra_plugins.hydra_submitit_launcher", reason="the .[slurm] extra is not installed")
submitit = pytest.importorskip("submitit")

SLURM = ["hydra/launcher=submitit_slurm", "hydra.launcher.partition=gpu", "hydra.launcher.timeout_min=240",
         "hydra.launcher.gpus_per_node=4", "hydra.launcher.tasks_per_node=4", "hydra.launcher.nodes=2",
         "hydra.launcher.mem_gb=64", "trainer=ddp", "trainer.accelerator=gpu", "trainer.devices=4",
         "trainer.num_nodes=2"]


def _compose(tmp_path, overrides):
    from hydra import compose, initialize_config_dir
    from hydra.core.hydra_config import HydraConfig

    import train  # noqa: F401  (registers ${run_tag:}, as python train.py does)

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=[f"hydra.sweep.dir={tmp_path}/sweep", *overrides],
                      return_hydra_config=True)
    HydraConfig.instance().set_config(cfg)
    return cfg


class _Submitted(Exception):
    """Raised instead of calling sbatch, with the script that would have been submitted."""


def test_a_sweep_becomes_one_sbatch_array_with_the_launcher_settings(tmp_path, monkeypatch):
    import hydra
    from submitit.slurm.slurm import SlurmExecutor

    cfg = _compose(tmp_path, SLURM)
    assert cfg.hydra.launcher._target_.endswith("SlurmLauncher")
    assert (cfg.hydra.launcher.partition, cfg.hydra.launcher.gpus_per_node) == ("gpu", 4)
    assert cfg.trainer.devices * cfg.trainer.num_nodes == cfg.hydra.launcher.gpus_per_node * cfg.hydra.launcher.nodes

    def submit(self, path):
        raise _Submitted(path.read_text())

    monkeypatch.setattr(SlurmExecutor, "affinity", classmethod(lambda cls: 1))     # "srun is here"
    monkeypatch.setattr(SlurmExecutor, "_make_submission_command", submit)
    launcher = hydra.utils.instantiate(cfg.hydra.launcher)
    launcher.setup(hydra_context=None, task_function=lambda c: None, config=cfg)
    with pytest.raises(_Submitted) as sent:
        launcher.launch([["seed=0"], ["seed=1"]], initial_job_idx=0)
    script = str(sent.value)
    for line in ("#SBATCH --partition=gpu", "#SBATCH --time=240", "#SBATCH --gpus-per-node=4",
                 "#SBATCH --ntasks-per-node=4", "#SBATCH --nodes=2", "#SBATCH --mem=64GB", "#SBATCH --array=0-1"):
        assert line in script, (line, script)
    assert f"{tmp_path}/sweep/.submitit/" in script          # the jobs' logs sit in the sweep directory
    assert "srun " in script and "-m submitit.core._submit" in script    # one srun task per DDP rank


def test_srun_ranks_other_than_0_write_nothing(monkeypatch):
    """With tasks_per_node > 1 srun starts every DDP rank at once, naming it in SLURM_PROCID only."""
    monkeypatch.delenv("LOCAL_RANK", raising=False)
    monkeypatch.delenv("NODE_RANK", raising=False)
    monkeypatch.setenv("SLURM_PROCID", "0")
    assert is_rank_zero()
    monkeypatch.setenv("SLURM_PROCID", "3")
    assert not is_rank_zero()


@pytest.mark.slow
def test_a_local_submitit_sweep_runs_in_one_sweep_directory(tmp_path):
    """Each job runs in a fresh process that unpickles the launcher: the sweep's ${run_tag:} (random
    per process) must still name one directory, holding both runs."""
    res = subprocess.run([sys.executable, "train.py", "-m", "experiment=smoke", "seed=0,1", "trainer.max_epochs=1",
                          "test=false", "export=false", "hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10",
                          f"hydra.sweep.dir={tmp_path}/sweep/" + "${run_tag:}"],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    (sweep,) = (tmp_path / "sweep").iterdir()
    runs = {p.parent.name: json.loads(p.read_text()) for p in sweep.glob("*/metrics.json")}
    assert sorted(runs) == ["0", "1"] and [runs[k]["seed"] for k in ("0", "1")] == [0, 1]
    assert runs["0"]["config_hash"] == runs["1"]["config_hash"] and runs["0"]["epochs_trained"] == 1
    assert (sweep / ".submitit").is_dir()
