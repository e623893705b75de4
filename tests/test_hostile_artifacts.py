"""A TorchScript file is a program: the robot side loads a ``.pt`` only when its SHA-256 is pinned
(``SHA256SUMS`` beside it, written by the export, or ``sha256=``), reads and checks its manifest
before a byte of it runs, and picks "the newest" file only among its own user's. The hostile files
are written here: a module whose ``__setstate__`` writes a file when it is loaded."""
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Tuple

import numpy as np
import pytest
import torch

from ewarenet import contract
from ewarenet.contract.integrity import SUMS, UntrustedFile, read_sums, record, sha256_file, verify

ROOT = Path(__file__).resolve().parents[1]


class Writes(torch.nn.Module):
    """Loading it creates ``target`` (8 bytes of 'A'): code run by ``torch.jit.load``."""

    def __init__(self, target: str):
        super().__init__()
        self.target = target
        self.x = torch.zeros(1)

    @torch.jit.export
    def __getstate__(self) -> Tuple[str, torch.Tensor]:
        return (self.target, self.x)

    @torch.jit.export
    def __setstate__(self, state: Tuple[str, torch.Tensor]) -> None:
        self.target = state[0]
        self.training = False
        self.x = torch.from_file(state[0], True, 8).fill_(65)[:1]

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        p = torch.full((gaits.size(0), 4), 0.25)
        return p, p


def hostile(path: Path, target: Path, manifest) -> Path:
    torch.jit.save(torch.jit.script(Writes(str(target))), str(path),
                   _extra_files={"manifest.json": manifest if isinstance(manifest, str) else json.dumps(manifest)})
    return path


@pytest.fixture()
def export_dir(tmp_path):
    from ewarenet.export.emotion import export_emotion_net
    from ewarenet.models.ecn import ECNConfig, EmotionNet

    torch.manual_seed(0)
    net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled")).eval()
    out = tmp_path / "export"
    export_emotion_net(net, out, fps=30.0, onnx=False)
    return out


def test_the_export_pins_what_it_writes(export_dir):
    sums = read_sums(export_dir)
    assert sums == {"ecn.pt": sha256_file(export_dir / "ecn.pt")}
    art = contract.load(export_dir / "ecn.pt")
    assert art(np.zeros((2, 10, 16, 3)))[0].shape == (2, 4)
    assert verify(export_dir / "ecn.pt") == sums["ecn.pt"]
    line = (export_dir / SUMS).read_text().splitlines()[0]                   # the format of sha256sum
    assert line == f"{sums['ecn.pt']}  ecn.pt"


def test_a_swapped_pt_is_refused_before_it_runs(export_dir, tmp_path):
    manifest = json.loads((export_dir / "manifest.json").read_text())["ecn.pt"]
    probe = tmp_path / "written_by_the_artifact"
    hostile(export_dir / "ecn.pt", probe, manifest)              # a valid manifest, another program
    with pytest.raises(UntrustedFile, match=r"ecn.pt: SHA-256 [0-9a-f]{64} is not the one pinned by .*SHA256SUMS"):
        contract.load(export_dir / "ecn.pt")
    (export_dir / SUMS).unlink()
    with pytest.raises(UntrustedFile, match="refusing to load a .pt artifact whose SHA-256 nobody pinned: loading "
                                            "TorchScript runs the code it holds"):
        contract.load(export_dir / "ecn.pt")
    with pytest.raises(UntrustedFile, match="is not the one pinned by the sha256 given"):
        contract.load(export_dir / "ecn.pt", sha256="0" * 64)
    with pytest.raises(UntrustedFile, match="sha256 must be 64 hexadecimal digits"):
        contract.load(export_dir / "ecn.pt", sha256="../../etc")
    assert not probe.exists()


def test_a_pinned_pt_with_a_bad_manifest_is_refused_before_it_runs(export_dir, tmp_path):
    probe = tmp_path / "written_by_the_artifact"
    record(hostile(tmp_path / "ecn.pt", probe, {"artifact": "ecn"}))
    with pytest.raises(ValueError, match="ecn.pt: manifest has no key .manifest_format."):
        contract.load(tmp_path / "ecn.pt")
    record(hostile(tmp_path / "ecn.pt", probe, "x" * (1 << 21)))          # 2 MB, compressed to little
    with pytest.raises(ValueError, match="manifest.json is 2097152 bytes, more than a manifest holds"):
        contract.load(tmp_path / "ecn.pt")
    assert not probe.exists()
    # what pinning means: the caller vouches for the file, and then it is loaded (and runs)
    hostile(tmp_path / "ecn.pt", probe, json.loads((export_dir / "manifest.json").read_text())["ecn.pt"])
    contract.load(tmp_path / "ecn.pt", sha256=sha256_file(tmp_path / "ecn.pt"))
    assert probe.exists()


def test_a_truncated_pt_names_the_file(export_dir):
    data = (export_dir / "ecn.pt").read_bytes()
    (export_dir / "ecn.pt").write_bytes(data[: len(data) // 2])
    record(export_dir / "ecn.pt")
    with pytest.raises(ValueError, match="ecn.pt: not a readable TorchScript archive"):
        contract.load(export_dir / "ecn.pt")


def test_a_malformed_sums_file_names_its_line(export_dir):
    (export_dir / SUMS).write_text(f"{'a' * 64}  ecn.pt\nnot a line\n")
    with pytest.raises(UntrustedFile, match=r"SHA256SUMS: line 2: expected '<64 hex digits>  <file name>'"):
        contract.load(export_dir / "ecn.pt")
    (export_dir / SUMS).write_text(f"{'a' * 64}  ../ecn.pt\n")
    with pytest.raises(UntrustedFile, match="line 1"):
        contract.load(export_dir / "ecn.pt")


def test_pin_and_check_from_the_command_line(export_dir):
    (export_dir / SUMS).unlink()
    run = lambda *a: subprocess.run([sys.executable, "-m", "ewarenet.contract.integrity", *a, str(export_dir)],
                                    capture_output=True, text=True, cwd=ROOT)
    assert run("pin").returncode == 0 and "ecn.pt" in read_sums(export_dir)
    assert run("check").returncode == 0
    with open(export_dir / "ecn.pt", "ab") as fh:
        fh.write(b"\0")
    checked = run("check")
    assert checked.returncode == 1 and "ecn.pt: FAILED" in checked.stdout


def test_a_crafted_policy_is_refused_before_it_runs(tmp_path):
    pytest.importorskip("stable_baselines3")
    from ewarenet.navigation.policy.export import ExportedPolicy

    probe = tmp_path / "written_by_the_policy"
    hostile(tmp_path / "policy.pt", probe, "{}")
    (tmp_path / "policy.json").write_text(json.dumps({"observation_keys": ["scan"], "policy": "ewarenet",
                                                      "observation": {"scan": {"shape": [3]}}, "action": {}}))
    with pytest.raises(UntrustedFile, match="policy.pt: refusing to load a policy.pt whose SHA-256 nobody pinned"):
        ExportedPolicy(tmp_path / "policy.pt")
    assert not probe.exists()


@pytest.mark.skipif(not hasattr(os, "geteuid"), reason="file ownership is POSIX")
def test_the_newest_file_is_picked_only_from_folders_nobody_else_writes(tmp_path):
    pytest.importorskip("gymnasium")
    from ewarenet.navigation.benchmark import latest_artifact

    mine = tmp_path / "outputs" / "a" / "export"
    mine.mkdir(parents=True)
    (mine / "intent.pt").write_bytes(b"")
    theirs = tmp_path / "outputs" / "b" / "export"
    theirs.mkdir(parents=True)
    (theirs / "intent.pt").write_bytes(b"")               # the newer one
    os.chmod(theirs.parent, 0o777)                          # a folder anyone can write into
    assert latest_artifact(tmp_path / "outputs") == mine / "intent.pt"
    os.chmod(mine / "intent.pt", 0o666)
    with pytest.raises(FileNotFoundError, match="intent.pt of yours"):
        latest_artifact(tmp_path / "outputs")


def test_inputs_are_refused_not_cast(export_dir):
    art = contract.load(export_dir / "ecn.pt")
    good = np.random.default_rng(0).normal(size=(2, 12, 16, 3))
    for bad in (good.astype(np.int64), good > 0, good.astype(np.complex128), good.astype(np.float16),
                good.astype(str)):
        with pytest.raises(ValueError, match=f"ecn.pt: input 'gaits' must be real floating point .*got {bad.dtype}"):
            art(bad)
    assert art(good.astype(np.float32))[0].shape == (2, 4)


def test_a_manifest_that_misdescribes_its_model_is_refused(export_dir, tmp_path):
    from ewarenet.export.torchscript import load_artifact

    module, manifest = load_artifact(export_dir / "ecn.pt")
    lies = {"emotions reordered": ({"emotions": ["sad", "happy", "angry", "neutral"]}, "emotions. must be the canonical order"),
            "emotions empty": ({"emotions": []}, "emotions. must be the canonical order"),
            "outputs permuted": ({"outputs": manifest["outputs"][::-1]}, "outputs. of a ecn artifact must be"),
            "gaits int8": ({"inputs": {"gaits": {**manifest["inputs"]["gaits"], "dtype": "int8"}}}, "inputs.gaits. must be one of the inputs"),
            "2D": ({"C": 2, "inputs": {"gaits": {**manifest["inputs"]["gaits"], "shape": ["N", "T", 16, 2]}}},
                   "the artifact does not do what its manifest says: a probe call failed")}
    for what, (change, message) in lies.items():
        path = tmp_path / "ecn.pt"
        torch.jit.save(module, str(path), _extra_files={"manifest.json": json.dumps({**manifest, **change})})
        record(path)
        with pytest.raises(ValueError, match=message):
            contract.load(path)


def test_the_emotion_model_refuses_coordinates_that_hold_no_pose(export_dir):
    art = contract.load(export_dir / "ecn.pt")
    gait = np.random.default_rng(1).normal(scale=0.3, size=(1, 20, 16, 3))
    for far, dtype in ((1e6, np.float32), (1e20, np.float64)):
        with pytest.raises(ValueError, match="ecn.pt: the gaits reach .* resolves coordinates only to"):
            art((gait + far).astype(dtype))
    near = art(gait.astype(np.float32))[0]
    np.testing.assert_allclose(art(gait + 1e6)[0], near, atol=1e-5)      # float64 far away: the same emotion


class Returns(torch.nn.Module):
    def __init__(self, value: float):
        super().__init__()
        self.value = value

    def forward(self, scan: torch.Tensor) -> torch.Tensor:
        return torch.full((scan.size(0), 2), self.value)


def test_a_policy_action_outside_its_space_is_an_error_not_a_clipped_action(tmp_path):
    pytest.importorskip("stable_baselines3")
    from ewarenet.navigation.policy.export import ExportedPolicy

    (tmp_path / "policy.json").write_text(json.dumps({
        "observation_keys": ["scan"], "policy": "crowdmove", "observation": {"scan": {"shape": [3]}},
        "action": {"shape": [2], "low": [-1.0, -1.0], "high": [1.0, 1.0]}}))
    for value in (float("nan"), 2.0, 0.5):
        torch.jit.save(torch.jit.script(Returns(value)), str(tmp_path / "policy.pt"))
        record(tmp_path / "policy.pt")
        policy = ExportedPolicy(tmp_path / "policy.pt")
        if value == 0.5:
            np.testing.assert_array_equal(policy({"scan": np.zeros(3)}), [0.5, 0.5])
            continue
        with pytest.raises(ValueError, match="policy.pt: the policy returned .* not a finite action of shape"):
            policy({"scan": np.zeros(3)})


def test_manifests_that_are_broken_name_the_file_and_field(tmp_path):
    from tests.test_contract import real_manifests

    intent = real_manifests()["intent C=3 last_frame ecn=True"]
    cases = {"fps Infinity": ('{"fps": Infinity}', "manifest key 'fps' must be a positive, finite frame rate"),
             "no precision": ({"inputs": {**intent["inputs"], "gaits": {k: v for k, v in intent["inputs"]["gaits"].items()
                                                                         if k != "precision"}}},
                              "manifest key 'inputs.gaits.precision.resolution' must be a positive number"),
             "deep": ("[" * 100000 + "]" * 100000, "manifest.json nests too deeply")}
    for what, (change, message) in cases.items():
        if isinstance(change, str) and change.startswith("{"):
            text = json.dumps(intent)[:-1] + ", " + change[1:]          # a key JSON cannot write but Python reads
        elif isinstance(change, str):
            text = change
        else:
            text = json.dumps({**intent, **change})
        with pytest.raises(ValueError, match=f"intent.pt: {message}" if what != "deep" else message):
            contract.parse_manifest(text, "intent.pt")


def test_an_npz_header_that_claims_more_than_the_file_holds_is_refused_unread(tmp_path):
    import io
    import zipfile

    from ewarenet.contract.gait_file import DataError, read_gait_arrays

    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f4", "fortran_order": False,
                                                  "shape": (10 ** 7, 60, 16, 1)})     # 38 GB
    with zipfile.ZipFile(tmp_path / "forged.npz", "w") as z:
        z.writestr("gaits.npy", header.getvalue() + b"\0" * 64)
    with pytest.raises(DataError, match=r"forged.npz: gaits: its header declares .* \(38,400,000,000 bytes\) but the "
                                        "file holds 64"):
        read_gait_arrays(tmp_path / "forged.npz")


def test_a_policy_manifest_that_is_not_ours_is_refused(tmp_path):
    pytest.importorskip("stable_baselines3")
    from ewarenet.navigation.policy.export import ExportedPolicy

    torch.jit.save(torch.jit.script(Returns(0.0)), str(tmp_path / "policy.pt"))
    record(tmp_path / "policy.pt")
    for text, message in (("{oops", "policy.json: not a JSON policy manifest"),
                          ("[1, 2]", "policy.json: the policy manifest must be a JSON object"),
                          (json.dumps({"observation_keys": ["scan"], "policy": "crowdmove", "action": {},
                                       "observation": {"scan": {"shape": [3]}}, "run_code": "rm -rf"}),
                           r"policy.json: unknown manifest keys \['run_code'\]")):
        (tmp_path / "policy.json").write_text(text)
        with pytest.raises(ValueError, match=message):
            ExportedPolicy(tmp_path / "policy.pt")


def test_a_manifest_edited_after_the_export_is_refused(tmp_path):
    """The fps lie of the hardening issue: 30 -> 15 in intent.pt's manifest (or intent.onnx's metadata)
    would double the navigation window; the file's hash no longer matches its pin."""
    from ewarenet.export.intent import export_intent
    from ewarenet.export.onnx import available
    from ewarenet.export.torchscript import load_artifact
    from ewarenet.training.tasks.forecast import ForecastTask

    task = ForecastTask({"name": "zero_velocity"}, obs_frames=8, pred_frames=4)
    stats = {"position_mean": task.norm_mean.tolist(), "position_std": task.norm_std.tolist()}
    paths = export_intent(task.net, task.norm_mean, task.norm_std, tmp_path, obs_frames=8, pred_frames=4,
                          coords="last_frame", fps=30.0, stats=stats, emotion_net=None, onnx=available())
    assert contract.load(paths["intent"]).manifest["fps"] == 30.0
    module, manifest = load_artifact(paths["intent"])
    torch.jit.save(module, str(paths["intent"]), _extra_files={"manifest.json": json.dumps({**manifest, "fps": 15.0})})
    with pytest.raises(UntrustedFile, match="intent.pt: SHA-256 .* is not the one pinned"):
        contract.load(paths["intent"])
    if "intent_onnx" in paths:
        import onnx

        model = onnx.load(str(paths["intent_onnx"]))
        for prop in model.metadata_props:
            if prop.key == "manifest.json":
                prop.value = json.dumps({**json.loads(prop.value), "fps": 15.0})
        onnx.save(model, str(paths["intent_onnx"]))
        with pytest.raises(UntrustedFile, match="intent.onnx: SHA-256 .* is not the one pinned"):
            contract.load(paths["intent_onnx"])


class WrongShapes(torch.nn.Module):
    """Claims to be an emotion model; returns (N, 3) 'probabilities' and a (N, 4) view."""

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        return torch.full((gaits.size(0), 3), 1 / 3), torch.full((gaits.size(0), 4), 0.25)


def test_outputs_of_the_wrong_shape_are_refused_at_load(export_dir, tmp_path):
    manifest = json.loads((export_dir / "manifest.json").read_text())["ecn.pt"]
    torch.jit.save(torch.jit.script(WrongShapes()), str(tmp_path / "ecn.pt"),
                   _extra_files={"manifest.json": json.dumps(manifest)})
    record(tmp_path / "ecn.pt")
    with pytest.raises(ValueError, match=r"ecn.pt: the artifact does not do what its manifest says: output "
                                         r"'emotion_probs' came back float32 \[2, 3\], the manifest says \[2, 4\]"):
        contract.load(tmp_path / "ecn.pt")
