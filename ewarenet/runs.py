"""One directory, one run: a run's identity, the claim on its directory, and its checkpoints.

A run directory belongs to exactly one run, named by ``run.json`` (a random ``run_id``). A fresh
run claims an empty directory atomically (so two runs started together can never share one); a
resumed run keeps the directory's identity. Every file the run writes that ``evaluate.py`` combines
- ``config.yaml``, ``split.json``, ``metrics.json`` and each checkpoint - carries the ``run_id``, so
a checkpoint can be checked against the config and split it is evaluated with.
"""
from __future__ import annotations

import json
import os
import secrets
import socket
import time
import uuid
from pathlib import Path

RUN_FILE = "run.json"
# what a run leaves in its directory: any of them means the directory is taken
RUN_OUTPUTS = (RUN_FILE, "config.yaml", "metrics.json", "split.json", "checkpoints", "export")
CHECKPOINT_KEY = "ewarenet_run"      # where a checkpoint carries its run's identity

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
