"""Optimiser and schedule from plain-dict config (shared by every task)."""
from __future__ import annotations

import torch


def build_optimizer(params, optim: dict, scheduler: dict | None):
    optim = dict(optim)
    name = optim.pop("name", "adam").lower()
    if name == "adam":
        opt = torch.optim.Adam(params, lr=optim.get("lr", 1e-3), betas=tuple(optim.get("betas", (0.9, 0.999))),
                               weight_decay=optim.get("weight_decay", 0.0))
    elif name == "adamw":
        opt = torch.optim.AdamW(params, lr=optim.get("lr", 1e-3), betas=tuple(optim.get("betas", (0.9, 0.999))),
                                weight_decay=optim.get("weight_decay", 0.01))
    elif name == "sgd":
        opt = torch.optim.SGD(params, lr=optim.get("lr", 1e-2), momentum=optim.get("momentum", 0.9),
                              weight_decay=optim.get("weight_decay", 0.0))
    else:
        raise ValueError(f"unknown optimiser {name!r} (adam, adamw, sgd)")
    if not scheduler or scheduler.get("name", "none") == "none":
        return opt
    sched = dict(scheduler)
    kind = sched.pop("name")
    if kind == "step":      # the paper: 10% decay every 250 epochs -> step_size 250, gamma 0.9
        s = torch.optim.lr_scheduler.StepLR(opt, step_size=sched.get("step_size", 250), gamma=sched.get("gamma", 0.9))
    elif kind == "cosine":
        s = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=sched["t_max"], eta_min=sched.get("eta_min", 0.0))
    else:
        raise ValueError(f"unknown scheduler {kind!r} (none, step, cosine)")
    return {"optimizer": opt, "lr_scheduler": {"scheduler": s, "interval": "epoch"}}


def sync_cosine_horizon(trainer) -> None:
    """A resumed run restores its scheduler, T_max included: when ``max_epochs`` was raised for the
    resumed run, stretch the cosine to the new horizon instead of letting the rate climb again."""
    for cfg in getattr(trainer, "lr_scheduler_configs", []):
        sched = cfg.scheduler
        if isinstance(sched, torch.optim.lr_scheduler.CosineAnnealingLR) and trainer.max_epochs:
            sched.T_max = max(int(trainer.max_epochs), sched.last_epoch + 1)
