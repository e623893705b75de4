"""Forecasting task: trains and evaluates any forecasting model on (observed, future) windows.

``net`` configures the network: ``net["name"]`` is a registered forecaster
(``ewarenet.models.registry``), the other keys are its own. Every forecaster is called the same
way, so the task never asks which one it holds: in training it gets the teacher signal too.

Batches come in the data's own (global) coordinates; the task's ``frame`` (``ewarenet.models.frame``, the
one definition the exported artifacts share) moves them to the forecaster's coordinates (``coords``,
taken from the datamodule) and normalises them with the training split's per-joint statistics
(``(x - mean) / std``, buffers so checkpoints and exports carry them); models see and predict
normalised coordinates; losses are masked MSE in normalised space; metrics are computed in the
frame's coordinates in the data's units (metres or pixels). Validation and test always decode free-running
(what users get), never teacher-forced.

Emotion for the gate (``emotion_source``): ``labels`` (the dataset's own, one-hot; unlabelled
windows get a uniform vector), ``ecn`` (the exported emotion network ``ecn.pt`` run on the
observed window, how NTU and PoseTrack get emotion), or ``none`` (uniform). Evaluation may feed a
trained gate another source without retraining (``use_emotion``: ``TEST_EMOTIONS``), to see whether
the gate uses emotion at all.
Metrics (``ewarenet.training.metrics``): mpjpe (the paper's 'MSE'), root-relative rr_mpjpe and mse (squared
l2 per joint), averaged and per horizon in ``horizons`` (frames), and root ADE / FDE.
"""
from __future__ import annotations

from pathlib import Path

import torch

from ewarenet.models.frame import COORDS, ForecastFrame
from ewarenet.training.metrics import ForecastErrors
from ewarenet.models.masks import last_observed
from ewarenet.models.registry import build_forecaster
from ewarenet.data.skeleton import NUM_EMOTIONS, NUM_JOINTS
from ewarenet.training.tasks.base import SplitScoredTask
from ewarenet.training.tasks.optim import build_optimizer

EMOTION_SOURCES = ("labels", "ecn", "none")
# what evaluation may feed the gate instead (use_emotion): "uniform" is "none"; "shuffled" is the labels
# permuted across the windows of each batch (counts kept, pairing with the gait broken)
TEST_EMOTIONS = ("labels", "ecn", "uniform", "shuffled")


class ForecastTask(SplitScoredTask):
    datamodule_kind = "forecast"
    monitor, monitor_mode = "val/mpjpe", "min"

    def __init__(self, net: dict, obs_frames: int = 30, pred_frames: int = 30, channels: int = 3,
                 horizons: list[int] | None = None, emotion_source: str = "labels", ecn_path: str | None = None,
                 optim: dict | None = None, scheduler: dict | None = None, coords: str | None = None):
        super().__init__()
        if emotion_source not in EMOTION_SOURCES:
            raise ValueError(f"emotion_source must be one of {EMOTION_SOURCES}, got {emotion_source!r}")
        if coords is not None and coords not in COORDS:
            raise ValueError(f"coords must be one of {COORDS}, got {coords!r}")
        self.save_hyperparameters()
        self.net = build_forecaster(net, obs_frames, pred_frames, channels)
        self.horizons = [h for h in (horizons or [5, 10, 15, 30]) if 1 <= h <= pred_frames]
        # coords=None: the datamodule's, recorded in hparams at setup (so checkpoints carry it)
        self.frame = ForecastFrame.identity(coords or "last_frame", NUM_JOINTS, channels)
        self.errors = torch.nn.ModuleDict({s: ForecastErrors(pred_frames) for s in ("val", "test")})
        self._ecn: dict = {}     # path -> frozen ECN; a plain dict: not part of this task's state_dict
        self._test_emotion: tuple | None = None     # (source, ecn path, shuffling generator): use_emotion

    @property
    def norm_mean(self) -> torch.Tensor:
        return self.frame.mean

    @property
    def norm_std(self) -> torch.Tensor:
        return self.frame.std

    @property
    def trainable(self) -> bool:
        return any(p.requires_grad for p in self.net.parameters())

    def setup(self, stage: str) -> None:
        dm = getattr(self.trainer, "datamodule", None) if self._trainer is not None else None
        if dm is not None and getattr(dm, "coords", None):
            self.use_coords(dm.coords)
        if stage == "fit" and dm is not None and getattr(dm, "stats", None):
            if dm.channels != self.hparams.channels:
                raise ValueError(f"the data has C = {dm.channels} coordinates but the model was built for "
                                 f"channels={self.hparams.channels}")
            self.norm_mean.copy_(torch.tensor(dm.stats["position_mean"]))
            self.norm_std.copy_(torch.tensor(dm.stats["position_std"]))

    def use_coords(self, coords: str) -> None:
        """The data's coordinate frame; a task trained in another one refuses it."""
        if self.hparams.get("coords") not in (None, coords):
            raise ValueError(f"this forecaster was trained in coords={self.hparams.coords!r}, the data has "
                             f"coords={coords!r}")
        self.hparams["coords"] = self.frame.coords = coords

    # --- emotion ------------------------------------------------------------------------------
    def use_emotion(self, source: str | None, ecn_path: str | None = None, seed: int = 0) -> None:
        """Feed the gate emotion from ``source`` (``TEST_EMOTIONS``) in validation and test from now on,
        without retraining; None restores the task's own ``emotion_source``. ``ecn``: the network at
        ``ecn_path``, else the task's own ``ecn_path``. ``shuffled``: permutations seeded by ``seed``,
        one per batch in loader order, so a rerun over the same loader gets the same pairing.
        Training always uses ``emotion_source``."""
        if source is None:
            self._test_emotion = None
            return
        if source not in TEST_EMOTIONS:
            raise ValueError(f"test-time emotion must be one of {TEST_EMOTIONS}, got {source!r}")
        path = ecn_path or self.hparams.ecn_path
        if source == "ecn":
            self._load_ecn(path)        # fails now, with the path, not in the middle of a loop
        self._test_emotion = (source, path, torch.Generator().manual_seed(int(seed)))

    def emotion(self, batch, source: str | None = None) -> torch.Tensor:
        """The gate's input for ``batch``: from ``source``, else the test-time one (``use_emotion``), else
        ``emotion_source``."""
        n = batch["obs"].shape[0]
        uniform = torch.full((n, NUM_EMOTIONS), 1.0 / NUM_EMOTIONS, device=batch["obs"].device)
        override = self._test_emotion if source is None else None
        src, path = override[:2] if override else (source or self.hparams.emotion_source, self.hparams.ecn_path)
        if src in ("none", "uniform"):
            return uniform
        if src in ("labels", "shuffled"):
            lab = batch["emotion"]
            if src == "shuffled":
                lab = lab[torch.randperm(n, generator=override[2]).to(lab.device)]
            one_hot = torch.nn.functional.one_hot(lab.clamp(min=0), NUM_EMOTIONS).float()
            return torch.where((lab >= 0).unsqueeze(1), one_hot, uniform)
        ecn = self._load_ecn(path)
        with torch.no_grad():       # what intent.pt feeds its emotion network (one definition: the frame's)
            gaits = self.frame.emotion_input(batch["obs"], batch["obs_mask"]).cpu()
            probs, _ = ecn(gaits)
        return probs.to(batch["obs"].device)

    def _load_ecn(self, path: str | None):
        if not path:
            raise ValueError("emotion_source=ecn needs ecn_path: an emotion run's export/ecn.pt "
                             "(train.py trains one first when it is null)")
        if path not in self._ecn:
            if not Path(path).is_file():
                raise FileNotFoundError(f"emotion_source=ecn: no exported emotion network at {path}")
            self._ecn[path] = torch.jit.load(str(path), map_location="cpu").eval()
        return self._ecn[path]

    # --- the forecaster's frame (ewarenet.models.frame: coordinates + normalisation, as in intent.pt) ---------
    def normalise(self, rel: torch.Tensor) -> torch.Tensor:
        """Frame coordinates -> the network's (normalised, float32)."""
        return self.frame.normalise(rel)

    def denormalise(self, y: torch.Tensor) -> torch.Tensor:
        return self.frame.denormalise(y)

    def in_frame(self, batch) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """A batch's observed and true future gaits in the frame's coordinates, and the future's origin."""
        obs, origin = self.frame.relative(batch["obs"], batch["obs_mask"])
        return obs, self.frame.future_relative(batch["future"], batch["future_mask"], origin), origin

    def forward(self, obs: torch.Tensor, obs_mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        """Observed gaits in the data's coordinates -> the free-running forecast in them (as intent.pt)."""
        x, origin = self.frame.encode(obs, obs_mask)
        return self.frame.decode(self.net(x, obs_mask, emotion), origin)

    def predict_in_frame(self, batch) -> tuple[torch.Tensor, torch.Tensor]:
        """(free-running forecast, true future), both in the frame's coordinates: what the metrics compare."""
        obs, future, _ = self.in_frame(batch)
        pred = self.denormalise(self.net(self.normalise(obs), batch["obs_mask"], self.emotion(batch)))
        return pred, future

    def training_step(self, batch, batch_idx):
        obs, future, _ = self.in_frame(batch)
        obs_n, fut_n = self.normalise(obs), self.normalise(future)
        e = self.emotion(batch, self.hparams.emotion_source)     # never a test-time override
        # the teacher signal (models that teacher-force read it, the others ignore it) must not carry
        # the fill values of unobserved future joints: they hold their last observed position
        anchor = last_observed(obs_n, batch["obs_mask"]).unsqueeze(1)
        teacher = torch.where(batch["future_mask"].unsqueeze(-1), fut_n, anchor)
        pred = self.net(obs_n, batch["obs_mask"], e, teacher)
        m = batch["future_mask"].unsqueeze(-1).float()
        loss = (((pred - fut_n) ** 2) * m).sum() / (m.sum() * pred.shape[-1]).clamp(min=1)
        self.log("train/loss", loss, on_step=False, on_epoch=True, prog_bar=True, batch_size=len(pred), sync_dist=True)
        return loss

    def _eval_step(self, batch, split):
        pred, future = self.predict_in_frame(batch)
        self.errors[split].update(pred, future, batch["future_mask"])

    def _eval_epoch_end(self, split):
        e = self.errors[split].compute()
        self.errors[split].reset()
        logs = {f"{split}/{k}": e[k].float() for k in ("mpjpe", "rr_mpjpe", "mse", "ade", "fde")}
        for h in self.horizons:
            for k in ("mpjpe", "rr_mpjpe", "mse"):
                logs[f"{split}/{k}@{h}"] = e[f"{k}_step"][h - 1].float()
        self.log(f"{split}/mpjpe", logs.pop(f"{split}/mpjpe"), prog_bar=True, sync_dist=True)
        self.log_dict(logs, sync_dist=True)

    def test_step(self, batch, batch_idx):
        self._eval_step(batch, "test")
        if batch_idx == 0:
            self._picture_batch = batch

    def on_test_epoch_end(self):
        self._eval_epoch_end("test")
        self._draw_predictions()

    def _draw_predictions(self, k: int = 3) -> None:
        """Predicted vs true skeletons for a few test windows: PNG in the run directory + TensorBoard."""
        batch = getattr(self, "_picture_batch", None)
        if batch is None or self._trainer is None or not self.trainer.is_global_zero:
            return
        from ewarenet.training.plots import forecast_figure
        from ewarenet.data.skeleton import PARENTS

        n = batch["obs"].shape[0]
        pick = torch.unique(torch.linspace(0, n - 1, min(k, n)).long())      # spread over the batch
        sub = {key: (v[pick] if torch.is_tensor(v) else v) for key, v in batch.items()}
        with torch.no_grad():
            pred, future = self.predict_in_frame(sub)
            obs = self.in_frame(sub)[0]
        fig = forecast_figure(obs.cpu().numpy(), future.cpu().numpy(),
                              pred.cpu().numpy(), PARENTS, title=self.hparams.net["name"])
        root = getattr(self.trainer, "default_root_dir", None)
        if root:
            fig.savefig(Path(root) / "predictions.png")
        exp = getattr(self.logger, "experiment", None)
        if exp is not None and hasattr(exp, "add_figure"):
            exp.add_figure("test/predictions", fig, self.current_epoch)
        import matplotlib.pyplot as plt

        plt.close(fig)
        self._picture_batch = None

    def configure_optimizers(self):
        if not self.trainable:
            return None
        return build_optimizer(self.parameters(), self.hparams.optim or {"name": "adamw", "lr": 1e-3},
                               self.hparams.scheduler)

    def export(self, out_dir, datamodule, extra: dict | None = None, onnx: bool = True) -> dict:
        """``forecaster.pt`` and ``intent.pt`` of this model, in the datamodule's coordinate frame and with
        its normalisation (see ewarenet.export.intent.export_forecaster)."""
        from ewarenet.export.intent import export_forecaster

        hp = self.hparams
        if hp.get("coords") not in (None, datamodule.coords):      # None: a task that never saw data
            raise ValueError(f"this forecaster was trained in coords={hp.coords!r}, not coords={datamodule.coords!r}")
        return export_forecaster(self.net, self.norm_mean, self.norm_std, out_dir, emotion_source=hp.emotion_source,
                                 ecn_path=hp.ecn_path, obs_frames=hp.obs_frames, pred_frames=hp.pred_frames,
                                 coords=datamodule.coords, fps=datamodule.fps, stats=datamodule.stats,
                                 extra={"model": dict(hp.net), **(extra or {})}, onnx=onnx)
