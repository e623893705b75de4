"""Every script in benchmarks/ runs from a clean process with its smallest settings (``--quick``)
and prints measured numbers, so a benchmark the README quotes cannot rot unnoticed. The figures
themselves are never asserted (no timing assertions): only that each one was measured."""
import re
import subprocess
import sys
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "benchmarks"

pytestmark = pytest.mark.slow     # about 30 s together on 2 cores: each script imports torch afresh

# per script: lines it must print, each with its measured figure as the first group
NUM = r"(\d[\d,]*(?:\.\d+)?)"
MEASURED = {
    "bench_emotion.py": [rf"244 x 244\s+{NUM}\s+[\d,]+\s+[\d,]+\s+[\d,]+", rf"32 x 32\s+{NUM}",
                         rf"paper 244 x 244\s+334,849\s+{NUM}", rf"cpu 32 x 32\s+[\d,]+\s+{NUM}"],
    "bench_intent.py": [rf"parallel\s+2\s+{NUM} / ", rf"autoregressive\s+2\s+[\d.]+ / [\d.]+\s+{NUM} / ",
                        rf"encode once \+ KV cache {NUM} ms"],
    "bench_readers_ntu.py": [rf"parse_skeleton\s+{NUM} ms", rf"workers=2\s+{NUM} ms",
                             rf"second call {NUM} ms \(\d+ records from the cache\)"],
    "bench_readers_posetrack.py": [rf"workers=1: [\d.]+ s per read, {NUM} annotated",
                                   rf"second call \(from cache\) {NUM} s"],
    "bench_nav.py": [rf"n = 10, no bodies\s+{NUM}\s+[\d,]+", rf"n = 50, no bodies\s+[\d,]+\s+{NUM}"],
    "bench_planner.py": [rf"constant_velocity\s+True\s+5\s+[\d.]+\s+{NUM}"],
    "bench_intent_stages.py": [rf"intent.pt \(whole call\)\s+{NUM}", rf"ECN convolutions\s+{NUM}",
                               rf"forecaster: encoder\s+{NUM}"],
    "bench_perception.py": [rf"1 person\s+\d+\s+[\d.]+\s+{NUM}", rf"3 people\s+\d+\s+[\d.]+\s+{NUM}"],
}


def run_benchmark(script: str, *args: str, cwd: Path) -> str:
    """``python benchmarks/<script> --quick``, from a directory outside the checkout (as a user would)."""
    res = subprocess.run([sys.executable, str(BENCHMARKS / script), "--quick", *args], capture_output=True,
                         text=True, cwd=cwd, timeout=300)
    assert res.returncode == 0, f"{script} exited {res.returncode}:\n{res.stderr[-3000:]}"
    return res.stdout


def assert_measured(out: str, patterns: list[str]) -> None:
    for pattern in patterns:
        found = re.search(pattern, out)
        assert found, f"no measurement matching {pattern!r} in:\n{out}"
        assert float(found.group(1).replace(",", "")) > 0, found.group(0)


def test_every_benchmark_script_is_covered():
    assert sorted(p.name for p in BENCHMARKS.glob("bench_*.py")) == sorted(MEASURED)      # _common.py: their helpers


@pytest.mark.parametrize("script", sorted(set(MEASURED) - {"bench_intent.py"}))
def test_benchmark_runs_and_measures(script, tmp_path):
    if script == "bench_perception.py":       # the [perception] extra and the demo video
        pytest.importorskip("ai_edge_litert")
        if not (ROOT.parent / "shared" / "data" / "video" / "sports2d_demo.mp4").is_file():
            pytest.skip("the demo video ../shared/data/video/sports2d_demo.mp4 is absent")
    assert_measured(run_benchmark(script, cwd=tmp_path), MEASURED[script])


def _onnx_installed() -> bool:
    from ewarenet.export.onnx import available

    return available()


def test_intent_benchmark_runs_with_an_exported_artifact(tmp_path):
    """bench_intent.py with --artifact: its own models (built from the composed config) and a real
    intent.pt as export writes it (untrained: latency does not depend on the weights)."""
    from ewarenet.export.intent import export_intent
    from ewarenet.training.tasks.forecast import ForecastTask

    task = ForecastTask({"name": "transformer", "d_model": 16, "heads": 2, "enc_layers": 1, "dec_layers": 1,
                         "ff": 32}, obs_frames=30, pred_frames=10)
    stats = {"position_mean": torch.zeros(16, 3).tolist(), "position_std": torch.full((16, 3), 0.35).tolist()}
    path = export_intent(task.net, task.norm_mean, task.norm_std, tmp_path / "export", obs_frames=30, pred_frames=10,
                         coords="last_frame", fps=30.0, stats=stats, emotion_net=None, onnx=False)["intent"]
    out = run_benchmark("bench_intent.py", "--artifact", str(path), cwd=tmp_path)
    # TorchScript and ONNX Runtime side by side (the onnxruntime column where the extra is installed)
    onnx = [rf"parallel\s+2\s+[\d.]+ / [\d.]+\s+[\d.]+ / [\d.]+\s+{NUM} / "] if _onnx_installed() else []
    assert_measured(out, MEASURED["bench_intent.py"] + onnx + [re.escape(str(path)) + rf": N = 2: {NUM} / "])
    assert _onnx_installed() or "not installed" in out
