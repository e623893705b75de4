"""Time one planner step (``act``: for ``intent`` the intent model on the visible people, the
rollouts, their costs and the people-safety layer) with N pedestrians, safety on and off:

    python benchmarks/bench_planner.py --artifact <run>/export/intent.pt [--people 10 50] [--steps 100]

The ``dense`` scenario's social-force crowd with ``--people`` pedestrians (bodies from the gait
library beside the artifact), the robot driven by the planner being timed; the world's own step is
not timed. ``constant_velocity`` (no intent model), ``intent`` with ``intent.pt`` and, where the
onnx extra is installed and ``intent.onnx`` lies beside it, ``intent`` with that ONNX Runtime twin.
Prints the median and 90th percentile of the planner's wall time per step and how many pedestrians
were visible on average. Printed, never asserted. ``--quick``: 5 people, 6 steps, constant velocity
only without an artifact (the smoke test's; its numbers mean nothing).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from _common import print_machine  # noqa: E402

from ewarenet.export.onnx import available as onnx_available  # noqa: E402
from ewarenet.navigation import methods  # noqa: E402
from ewarenet.navigation.world import SocialNavEnv  # noqa: E402


def time_planner(env, planner, steps: int, seed: int) -> tuple[np.ndarray, float]:
    obs, info = env.reset(seed=seed)
    planner.reset(env)
    walls, seen = [], []
    for _ in range(steps):
        t0 = time.perf_counter()
        action = planner.act(obs, info)
        walls.append(time.perf_counter() - t0)
        seen.append(int(np.sum(obs["pedestrians_visible"])))
        obs, _, term, trunc, info = env.step(action)
        if term or trunc:
            obs, info = env.reset(seed=seed + len(walls))
            planner.reset(env)
    return np.array(walls[3:]) * 1000, float(np.mean(seen))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--artifact", default=None, help="intent.pt: also time the intent predictor")
    ap.add_argument("--people", type=int, nargs="+", default=[10, 50])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenario", default="dense")
    ap.add_argument("--quick", action="store_true", help="smallest settings (a smoke run; numbers mean nothing)")
    args = ap.parse_args(argv)
    if args.quick:
        args.people, args.steps = [5], 6
    print_machine(f"OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}")
    models, body = {"constant_velocity": ("constant_velocity", None)}, {}
    if args.artifact:
        from ewarenet.navigation.intent import IntentModel
        models["intent (intent.pt)"] = ("intent", IntentModel(args.artifact, fps=30.0))
        twin = Path(args.artifact).with_suffix(".onnx")
        if twin.is_file() and onnx_available():
            models["intent (intent.onnx)"] = ("intent", IntentModel(str(twin), fps=30.0))
        else:
            print(f"(no ONNX Runtime row: {twin.name} {'not beside the artifact' if not twin.is_file() else 'needs the onnx extra'})")
        body = {"body": {"library": str(Path(args.artifact).parent / "gait_library.npz"), "fps": 30.0,
                         "window": models["intent (intent.pt)"][1].window}}
    print(f"{'method':<22} {'safety':<7} {'N':>3} {'seen':>5} {'median ms':>10} {'p90 ms':>8}")
    for n in args.people:
        env = SocialNavEnv(args.scenario, crowd={"n": n}, **body)
        for label, (method, model) in models.items():
            for on in (False, True):
                spec = methods.load_method(method, {"safety": on})
                planner = methods.build(spec, model, env.scenario)
                ms, seen = time_planner(env, planner, args.steps, args.seed)
                print(f"{label:<22} {str(on):<7} {n:>3} {seen:>5.1f} {np.median(ms):>10.1f} {np.percentile(ms, 90):>8.1f}",
                      flush=True)


if __name__ == "__main__":
    main()
