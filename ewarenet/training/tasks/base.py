"""What the emotion and forecasting tasks share: validation and test are one step function and one
epoch-end function each, told which split they score (``_eval_step(batch, split)``,
``_eval_epoch_end(split)``), and the cosine schedule's horizon is fixed when training starts."""
from __future__ import annotations

import lightning as L

from ewarenet.training.tasks.optim import sync_cosine_horizon


class SplitScoredTask(L.LightningModule):
    """A LightningModule whose subclass defines ``_eval_step(batch, split)`` and ``_eval_epoch_end(split)``."""

    def validation_step(self, batch, batch_idx):
        self._eval_step(batch, "val")

    def on_validation_epoch_end(self):
        self._eval_epoch_end("val")

    def test_step(self, batch, batch_idx):
        self._eval_step(batch, "test")

    def on_test_epoch_end(self):
        self._eval_epoch_end("test")

    def on_train_start(self):
        sync_cosine_horizon(self.trainer)
