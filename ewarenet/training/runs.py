"""One directory, one run: a run's identity, the claim on its directory, and its checkpoints.

A run directory belongs to exactly one run, named by ``run.json`` (a random ``run_id``). A fresh
run claims an empty directory atomically (so two runs started together can never share one); a
resumed run keeps the directory's identity. Every file the run writes that ``evaluate.py`` combines
- ``config.yaml``, ``split.json``, ``metrics.json`` and each checkpoint - carries the ``run_id``, so
a checkpoint can be checked against the config and split it is evaluated with.

Also here: what identifies a run's computation (``config_hash``), the resume rules, and the files a
run writes besides its checkpoints (``config.yaml``, ``split.json``, ``metrics.json``).
"""
from __future__ import annotations

import hashlib
import json
import logging
import os
import secrets
import socket
import time
import uuid
from pathlib import Path

from ewarenet.training.legacy import hashed_targets

RUN_FILE = "run.json"
# what a run leaves in its directory: any of them means the directory is taken
RUN_OUTPUTS = (RUN_FILE, "config.yaml", "metrics.json", "split.json", "checkpoints", "export")
CHECKPOINT_KEY = "ewarenet_run"      # where a checkpoint carries its run's identity
# keys that do not change what a run computes: excluded from the config hash (the logger and the
# callbacks record a run; which checkpoint is tested is the hashed ``checkpoint`` key)
_NOT_HASHED = ("seed", "paths", "resume", "test", "export", "export_onnx", "choices", "hydra", "experiment_supports",
               "callbacks", "logger")
# the k-fold test fold: like the seed, runs differing only in it are one row (mean +- std over folds)
_NOT_HASHED_DATA = ("fold",)

log = logging.getLogger(__name__)

# one per process: Hydra resolves hydra.run.dir / hydra.sweep.dir once, and DDP ranks are handed
# the resolved directory, so every rank of a run agrees on it
_PROCESS_TAG = secrets.token_hex(3)


def register_resolvers() -> None:
    """``${run_tag:}``: a random tag per process, which makes default run directories unique even
    for runs started in the same second."""
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver("run_tag"):
        OmegaConf.register_new_resolver("run_tag", lambda: _PROCESS_TAG)


def is_resume(resume) -> bool:
    return resume not in (None, False, "false", "False", "")


def read_identity(run_dir: Path) -> dict | None:
    path = Path(run_dir) / RUN_FILE
    if not path.is_file():
        return None
    try:
        identity = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ValueError(f"{path} is not readable JSON ({e}); it names the run this directory belongs to") from e
    if not isinstance(identity, dict) or not identity.get("run_id"):
        raise ValueError(f"{path} has no run_id; it names the run this directory belongs to")
    return identity


def claim_run_dir(run_dir: Path, resume, parent: str | None = None) -> dict:
    """This run's identity, written to ``run_dir/run.json``.

    ``resume`` as in train.yaml: a resumed run continues the identity it finds (``resume=true``
    needs a run to continue). A fresh run needs a directory holding no run - except the stage of
    a pipeline (``parent``: the pipeline's run_id) restarting in the directory it claimed before.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    existing = read_identity(run_dir)
    taken = [name for name in RUN_OUTPUTS if (run_dir / name).exists()]
    if is_resume(resume):
        if existing is not None:
            return existing
        if resume in (True, "true", "True") and not taken:
            raise FileNotFoundError(
                f"resume=true: {run_dir} holds no run to resume (no {RUN_FILE}, no checkpoints/last.ckpt). "
                "To continue an interrupted run, start it again with its own directory: "
                "hydra.run.dir=<that run's directory> resume=true; to start a new run, leave out resume=true")
        # a run from before run.json existed, or a new run starting from another run's checkpoint
    elif existing is not None and parent is not None and existing.get("parent") == parent:
        return existing
    elif taken:
        raise FileExistsError(
            f"{run_dir} already holds a run ({', '.join(taken)}); a directory holds one run. "
            f"To continue that run add resume=true; to start a new one choose another hydra.run.dir "
            f"(or leave it out: default directories are unique), or delete {run_dir}")
    identity = {"run_id": uuid.uuid4().hex, "parent": parent, "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "host": socket.gethostname(), "pid": os.getpid()}
    try:
        with open(run_dir / RUN_FILE, "x") as f:      # "x": exactly one of two racing runs gets it
            json.dump(identity, f, indent=1)
    except FileExistsError:
        raise FileExistsError(f"{run_dir}: another run claimed this directory at the same moment; "
                              "choose another hydra.run.dir") from None
    return identity


def check_checkpoint(path: str | Path) -> dict:
    """Load a checkpoint as Lightning will (``weights_only``), naming the file if it cannot be read."""
    import torch

    path = Path(path)
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:      # torch reports a cut-off file as OSError [Errno 22] or a zip error, nameless
        others = sorted(p for p in path.parent.glob("*.ckpt") if p.name != path.name)
        instead = f"resume={others[-1]}" if others else "resume=<another checkpoint of the run>"
        raise RuntimeError(
            f"checkpoint {path} is truncated or corrupt ({type(e).__name__}: {e}). Delete it and continue from "
            f"another checkpoint ({instead}), or start a new run in a new directory") from e


def checkpoint_run_id(path: str | Path) -> str | None:
    """The run_id a checkpoint was saved with (None for checkpoints from before run identities)."""
    return (check_checkpoint(path).get(CHECKPOINT_KEY) or {}).get("run_id")


# --- what a run computes, and resuming it ---------------------------------------------------------

def config_hash(cfg) -> str:
    """Identifies what a run computes, apart from its seed and k-fold fold: runs differing only in
    those share it."""
    from omegaconf import OmegaConf

    c = OmegaConf.create(OmegaConf.to_container(cfg, resolve=False))
    c.seed = 0                      # everything interpolated from ${seed} drops out with it
    c = OmegaConf.to_container(c, resolve=True)
    for k in _NOT_HASHED:
        c.pop(k, None)
    for k in _NOT_HASHED_DATA:
        c.get("data", {}).pop(k, None)
    c.get("model", {}).pop("ecn_path", None)     # where stage 1 wrote its artifact, not what it is
    c = hashed_targets(c)          # where code lives is not what it computes (``legacy``)
    return hashlib.sha1(json.dumps(c, sort_keys=True, default=str).encode()).hexdigest()[:10]


def resume_checkpoint(resume, run_dir: Path, after_stage_1: bool = False) -> str | None:
    """``resume``: false | true (this run directory's last.ckpt) | a .ckpt path. ``after_stage_1``: a
    pipeline whose stage 1 just trained or was reused; with resume=true and no main last.ckpt yet it
    was interrupted during stage 1, so its main stage starts fresh."""
    if not is_resume(resume):
        return None
    last = Path(run_dir) / "checkpoints" / "last.ckpt"
    if resume in (True, "true", "True") and after_stage_1 and not last.is_file():
        return None
    path = last if resume in (True, "true", "True") else Path(str(resume))
    if not path.is_file():
        raise FileNotFoundError(f"resume={resume!r}: no checkpoint at {path}. To continue an interrupted run, "
                                "start it again with the same hydra.run.dir and resume=true")
    check_checkpoint(path)      # a cut-off file fails here, by name, not inside fit
    return str(path)


# --- the files of a run -------------------------------------------------------------------------

# where a process learns its rank: Lightning's own DDP launcher sets LOCAL_RANK / NODE_RANK for the
# processes it starts; under SLURM (hydra/launcher=submitit_slurm with tasks_per_node > 1) srun
# starts every rank at once and names it SLURM_PROCID
_RANK_VARIABLES = ("LOCAL_RANK", "NODE_RANK", "SLURM_PROCID")


def is_rank_zero() -> bool:
    """The process that writes the run's files."""
    return all(int(os.environ.get(v, 0)) == 0 for v in _RANK_VARIABLES)


def start_run(run_dir: Path, cfg, parent: str | None = None) -> str | None:
    """Claim ``run_dir`` and write its ``config.yaml``: the run_id. The other ranks of a DDP run write
    nothing; they take the identity if rank 0 claimed it already (Lightning's launcher starts them after
    the claim, srun at the same time)."""
    if not is_rank_zero():
        return (read_identity(run_dir) or {}).get("run_id")
    run_id = claim_run_dir(run_dir, cfg.resume, parent)["run_id"]
    write_config(run_dir, cfg, run_id)
    return run_id


def write_config(run_dir: Path, cfg, run_id: str | None) -> None:
    """The resolved config, with the run_id that evaluate.py matches against the checkpoint and split."""
    from omegaconf import OmegaConf

    (Path(run_dir) / "config.yaml").write_text(
        OmegaConf.to_yaml({**OmegaConf.to_container(cfg, resolve=True), "run_id": run_id}))


def run_record(cfg, run_id: str | None) -> dict:
    """The head of metrics.json: which run, which seed, which computation, which options."""
    from omegaconf import OmegaConf

    return {"run_id": run_id, "seed": int(cfg.seed), "config_hash": config_hash(cfg),
            "choices": OmegaConf.to_container(cfg.choices, resolve=True)}


def environment() -> dict:
    """What a bit-for-bit repeat of the run needs besides its config: CPU kernels reduce in an order
    that depends on the thread count, so a run with other threads gives (slightly) other numbers."""
    import platform

    import torch

    return {"torch": torch.__version__, "threads": torch.get_num_threads(), "machine": platform.machine(),
            "deterministic": torch.are_deterministic_algorithms_enabled()}


def write_split(run_dir: Path, datamodule, run_id: str | None) -> dict:
    """``split.json`` (which gait went where); returns the data report that metrics.json keeps."""
    (Path(run_dir) / "split.json").write_text(json.dumps({"run_id": run_id, **datamodule.split_record()}, indent=1))
    return datamodule.report


def finish_run(run_dir: Path, metrics: dict, t0: float) -> dict:
    metrics["wall_time_s"] = round(time.time() - t0, 1)
    (Path(run_dir) / "metrics.json").write_text(json.dumps(metrics, indent=1))
    log.info("run directory: %s", run_dir)
    if "test" in metrics:
        log.info("test metrics: %s", json.dumps(metrics["test"], indent=1))
    return metrics
