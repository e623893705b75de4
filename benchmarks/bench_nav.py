"""Crowd-world speed: environment steps per second with 10 and 50 pedestrians, and with intent.pt
in the loop (one batched call for all visible pedestrians at every control step).

    python benchmarks/bench_nav.py [--steps 2000] [--scenario dense] [--artifact path/to/intent.pt]
                                   [--threads 1] [--quick]

A replay scenario (``--scenario eth``) runs once, with its own people. Each step is the world's
whole ``step`` (robot, social-force crowd, 512-beam lidar, observation) under a fixed action.
Prints steps per second of wall time and of this process's CPU time (on a shared machine the CPU
figure is the steadier one; both are indicative only). With ``--artifact`` the pedestrians' gait
windows are their simulated 2D paths carried by one fixed standing pose:
a stand-in load until the body model exists (an artifact's latency does not depend on what the
gait looks like); ``--threads`` caps torch's (and ONNX Runtime's OpenMP) threads, set before
the loader imports torch: on a busy machine the default thread count slows TorchScript tenfold.
Printed, never asserted. ``--quick``: a few steps (for the test that keeps every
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

from ewarenet.navigation.intent import IntentModel, plane_to_gait  # noqa: E402
from ewarenet.navigation.scenario import load_scenario  # noqa: E402
from ewarenet.navigation.world import SocialNavEnv  # noqa: E402

STANDING = np.random.default_rng(0).normal(0.0, 0.15, (16, 3)) + [0.0, 1.0, 0.0]   # stand-in pose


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
                windows = plane_to_gait(info["people_history"][seen])[:, :, None] + STANDING
                intent.predict(windows)
        if terminated or truncated:
            env.reset()
    return step


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--scenario", default="dense")
    ap.add_argument("--artifact", default=None, help="intent.pt (or .onnx) to run in the loop as well")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1, help="OMP_NUM_THREADS for the artifact's runtime")
    ap.add_argument("--quick", action="store_true", help="a few steps (a smoke run; numbers mean nothing)")
    args = ap.parse_args()
    os.environ["OMP_NUM_THREADS"] = str(args.threads)             # read when the loader imports torch
    steps = 20 if args.quick else args.steps
    print(f"bench_nav: scenario {args.scenario!r}, {steps} steps, seed {args.seed}; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, {args.threads} runtime thread(s), "
          f"python {platform.python_version()}, numpy {np.__version__}")
    print(f"{'pedestrians':<14}{'steps/s (wall)':>16}{'steps/s (CPU)':>16}")
    replayed = load_scenario(args.scenario).crowd.replay is not None
    for n in ((None,) if replayed else (10, 50)):    # a replay brings its own people (slots: the most at once)
        env = SocialNavEnv(args.scenario, **({} if replayed else {"crowd": {"n": n}}))
        wall, cpu = timed(stepper(env, args.seed), steps)
        print(f"{'n = ' + str(env.slots) + (' (replay)' if replayed else ''):<14}{wall:>16,.0f}{cpu:>16,.0f}")
    if args.artifact is None:
        print("intent.pt in the loop: pass --artifact <run>/export/intent.pt")
        return
    if replayed:
        print("intent.pt in the loop: measured on synthetic crowds only")
        return
    for n in (10, 50):
        dt = SocialNavEnv(args.scenario).scenario.dt
        intent = IntentModel(args.artifact, fps=1 / dt)                 # the window that covers T_obs
        env = SocialNavEnv(args.scenario, crowd={"n": n}, observation={"history": intent.window})
        wall, cpu = timed(stepper(env, args.seed, intent), max(2, steps // 10))
        print(f"with {args.artifact}: n = {n}: {wall:,.1f} steps/s (wall), {cpu:,.1f} steps/s (CPU); "
              f"real time is {1 / env.scenario.dt:g} steps/s")


if __name__ == "__main__":
    main()
