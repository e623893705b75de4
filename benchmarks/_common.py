"""What every benchmark script shares: timing a call and saying which machine the numbers are from.
(Not a benchmark itself: ``tests/test_benchmarks.py`` runs the ``bench_*.py`` scripts.)"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path


def call_times(fn, repeats: int, warmup: int = 0) -> list[float]:
    """Wall seconds of each of ``repeats`` calls of ``fn``, after ``warmup`` untimed calls."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return times


def median_time(fn, repeats: int, warmup: int = 0) -> float:
    return statistics.median(call_times(fn, repeats, warmup))


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown CPU"


def print_machine(*versions: str) -> None:
    """One line naming the CPU, the core count and ``versions`` (e.g. ``"torch 2.13.0"``), then the
    load average before the run (numbers measured on a busy machine are slower)."""
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; "
          + ", ".join((f"python {platform.python_version()}", *versions)))
    if hasattr(os, "getloadavg"):
        print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def size_arguments(doc: str, sizes: dict, quick: dict, **more) -> argparse.Namespace:
    """The command line of a benchmark: ``--<size> N`` for each of ``sizes`` (name -> default), any
    ``more`` (name -> argparse keywords), and ``--quick``, which sets the ``quick`` sizes (a smoke run
    for the test that keeps every benchmark running; its numbers mean nothing)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    for name, default in sizes.items():
        ap.add_argument(f"--{name}", type=type(default), default=default)
    for name, kwargs in more.items():
        ap.add_argument(f"--{name}", **kwargs)
    ap.add_argument("--quick", action="store_true", help="smallest settings (a smoke run; numbers mean nothing)")
    args = ap.parse_args()
    if args.quick:
        vars(args).update(quick)
    return args
