"""Forecasting task: evaluates (and, from the learned forecasters on, trains) a model on windows.

Until the learned forecaster lands, the models here are the zero- and constant-velocity
baselines, which have nothing to train: ``train.py`` then evaluates them on validation and test.
Metrics (see ``ewarenet.metrics``): mpjpe (the paper's 'MSE') and mse per future step and
averaged, at the horizons in ``horizons`` (frames), and root ADE / FDE.
"""
from __future__ import annotations

import lightning as L
import torch
from torchmetrics import Metric

from ewarenet.metrics import per_step_errors
from ewarenet.models.baselines import ConstantVelocity, ZeroVelocity

MODELS = {"zero_velocity": ZeroVelocity, "constant_velocity": ConstantVelocity}


class ForecastErrors(Metric):
    full_state_update = False

    def __init__(self, pred_frames: int):
        super().__init__()
        for name in ("l2", "sq", "root", "n", "n_root"):
            self.add_state(name, default=torch.zeros(pred_frames, dtype=torch.float64), dist_reduce_fx="sum")

    def update(self, pred, true, mask):
        for name, v in zip(("l2", "sq", "root", "n", "n_root"), per_step_errors(pred, true, mask)):
            getattr(self, name).add_(v.double())

    def compute(self) -> dict:
        step = self.l2 / self.n.clamp(min=1)
        return {"mpjpe_step": step, "mse_step": self.sq / self.n.clamp(min=1),
                "mpjpe": self.l2.sum() / self.n.sum().clamp(min=1), "mse": self.sq.sum() / self.n.sum().clamp(min=1),
                "ade": self.root.sum() / self.n_root.sum().clamp(min=1),
                "fde": self.root[-1] / self.n_root[-1].clamp(min=1)}


class ForecastTask(L.LightningModule):
    datamodule_kind = "forecast"
    monitor, monitor_mode = "val/mpjpe", "min"

    def __init__(self, model: dict, pred_frames: int, horizons: list[int] | None = None):
        super().__init__()
        self.save_hyperparameters()
        spec = dict(model)
        name = spec.pop("name")
        if name not in MODELS:
            raise ValueError(f"unknown forecasting model {name!r}; known: {sorted(MODELS)}")
        self.model = MODELS[name](pred_frames=pred_frames, **spec)
        self.horizons = [h for h in (horizons or [5, 10, 15, 30]) if 1 <= h <= pred_frames]
        self.errors = torch.nn.ModuleDict({s: ForecastErrors(pred_frames) for s in ("val", "test")})

    @property
    def trainable(self) -> bool:
        return any(p.requires_grad for p in self.parameters())

    def forward(self, obs, obs_mask):
        return self.model(obs, obs_mask)

    def _eval_step(self, batch, split):
        pred = self(batch["obs"], batch["obs_mask"])
        self.errors[split].update(pred, batch["future"], batch["future_mask"])

    def _eval_epoch_end(self, split):
        e = self.errors[split].compute()
        self.errors[split].reset()
        logs = {f"{split}/{k}": e[k].float() for k in ("mpjpe", "mse", "ade", "fde")}
        for h in self.horizons:
            logs[f"{split}/mpjpe@{h}"] = e["mpjpe_step"][h - 1].float()
            logs[f"{split}/mse@{h}"] = e["mse_step"][h - 1].float()
        self.log_dict(logs, sync_dist=True)

    def validation_step(self, batch, batch_idx):
        self._eval_step(batch, "val")

    def on_validation_epoch_end(self):
        self._eval_epoch_end("val")

    def test_step(self, batch, batch_idx):
        self._eval_step(batch, "test")

    def on_test_epoch_end(self):
        self._eval_epoch_end("test")

    def configure_optimizers(self):
        return None
