"""Crowd-world speed: environment steps per second with 10 and 50 pedestrians, and with intent.pt
in the loop (one batched call for all visible pedestrians at every control step).

    python benchmarks/bench_nav.py [--steps 2000] [--scenario dense] [--artifact path/to/intent.pt]
                                   [--library path/to/gait_library.npz] [--threads 1] [--quick]

Each step is the world's whole ``step`` (robot, social-force crowd, 512-beam lidar, observation)
under a fixed action. Prints steps per second of wall time and of this process's CPU time (on a
shared machine the CPU figure is the steadier one; both are indicative only). Rows: the world
without bodies, with bodies (``--library``, default the ``gait_library.npz`` next to
``--artifact``: every pedestrian's full-body gait window in the observation), and with bodies and
``intent.pt`` called once per step for all visible pedestrians on the observation's gaits;
``--threads`` caps torch's (and ONNX Runtime's OpenMP) threads, set before the loader imports
torch: on a busy machine the default thread count slows TorchScript tenfold.
Synthetic crowds only (a replay scenario brings its own people; ``--scenario`` names a
synthetic one). Printed, never asserted. ``--quick``: a few steps (for the test that keeps every
benchmark running; its numbers mean nothing).
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from ewarenet.navigation.intent import IntentModel  # noqa: E402
from ewarenet.navigation.world import SocialNavEnv  # noqa: E402

def timed(fn, steps: int, warmup: int = 3) -> tuple[float, float]:
    """(steps per wall second, steps per CPU second) of ``fn`` called ``steps`` times, after
    ``warmup`` calls (TorchScript optimises its graph during the first calls)."""
    for _ in range(warmup):
        fn()
    wall, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        fn()
    return steps / (time.perf_counter() - wall), steps / max(time.process_time() - cpu, 1e-9)


def stepper(env: SocialNavEnv, seed: int, intent: IntentModel | None = None):
    """One control step (reset when an episode ends), plus the batched intent call if given."""
    env.reset(seed=seed)
    action = np.array([0.5, 0.1])

    def step():
        obs, _, terminated, truncated, info = env.step(action)
        if intent is not None:
            seen = obs["pedestrians_visible"].astype(bool)
            if seen.any():
                intent.predict(obs["gaits"][seen])
        if terminated or truncated:
            env.reset()
    return step


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--scenario", default="dense")
    ap.add_argument("--artifact", default=None, help="intent.pt (or .onnx) to run in the loop as well")
    ap.add_argument("--library", default=None, help="gait library .npz (default: gait_library.npz next to --artifact)")
    ap.add_argument("--fps", type=float, default=30.0, help="the bodies' frame rate")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1, help="OMP_NUM_THREADS for the artifact's runtime")
    ap.add_argument("--quick", action="store_true", help="a few steps (a smoke run; numbers mean nothing)")
    args = ap.parse_args()
    os.environ["OMP_NUM_THREADS"] = str(args.threads)             # read when the loader imports torch
    steps = 20 if args.quick else args.steps
    print(f"bench_nav: scenario {args.scenario!r}, {steps} steps, seed {args.seed}; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, {args.threads} runtime thread(s), "
          f"python {platform.python_version()}, numpy {np.__version__}")
    print(f"{'world':<40}{'steps/s (wall)':>16}{'steps/s (CPU)':>16}")
    for n in (10, 50):
        env = SocialNavEnv(args.scenario, crowd={"n": n})
        wall, cpu = timed(stepper(env, args.seed), steps)
        print(f"{f'n = {n}, no bodies':<40}{wall:>16,.0f}{cpu:>16,.0f}")
    library = args.library or (args.artifact and str(Path(args.artifact).parent / "gait_library.npz"))
    if not library:
        print("bodies and intent.pt in the loop: pass --artifact <run>/export/intent.pt (and --library)")
        return
    intent = IntentModel(args.artifact, fps=args.fps) if args.artifact else None   # the window covering T_obs
    body = {"library": library, "fps": args.fps, "window": intent.window if intent else 30}
    for n in (10, 50):
        env = SocialNavEnv(args.scenario, crowd={"n": n}, body=body)
        wall, cpu = timed(stepper(env, args.seed), steps)
        print(f"{f'n = {n}, bodies':<40}{wall:>16,.0f}{cpu:>16,.0f}")
    if intent is None:
        return
    for n in (10, 50):
        env = SocialNavEnv(args.scenario, crowd={"n": n}, body=body)
        wall, cpu = timed(stepper(env, args.seed, intent), max(2, steps // 10))
        print(f"{f'n = {n}, bodies + intent.pt':<40}{wall:>16,.1f}{cpu:>16,.1f}")
    print(f"real time is {1 / env.scenario.dt:g} steps/s")


if __name__ == "__main__":
    main()
