#!/usr/bin/env python3
"""The Python benchmarks of docs/performance.md (protocol as imrl-bench's, README.md).

  step    imrl.make(world) stepped from Python through Gymnasium's API (random actions from the
          action space, drawn beforehand; reset at an episode's end): steps per second.
  signal  the paper's experiment (manifests/playworld.json, evaluation off) with count novelty as the
          signal: the C++ plugin (imrl/count-novelty-v1), the same signal in Python through
          imrl/python-v1 (examples/python/count_novelty.py), a Python signal that returns 0 at once,
          and no signal; one sweep per repetition (imrl run, --jobs 1, the variants' runs
          interleaved seed by seed), each run's own time from runs.csv: steps per second per run,
          and the cost per step of the Python call (zero - none) and of the Python signal
          (Python - C++), each the median over repetitions of the per-repetition differences.

Run with Debian's python3 and PYTHONPATH=<build>/python:
  PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--smoke] [--repetitions N]
"""

import argparse
import json
import os
import pathlib
import platform
import shutil
import statistics
import sys
import tempfile
import time

import numpy as np

import imrl

SOURCE = pathlib.Path(__file__).resolve().parents[1]
ZERO_SIGNAL = '''
class Zero:
    def __init__(self, spec, seed):
        pass

    def reward(self, t):
        return 0.0

    def reset(self):
        pass
'''


def describe_machine():
    with open("/proc/loadavg") as f:
        load = " ".join(f.read().split()[:3])
    model = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")),
                 "unknown CPU")
    return f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cores, {model}, load {load}"


def line(name, values, unit):
    values = sorted(values)
    print(f"{name:<58} {statistics.median(values):>12.4g} {unit}  (min {values[0]:.4g}, max {values[-1]:.4g})",
          flush=True)


def bench_step(world, steps, repetitions, warmups):
    env = imrl.make(world)
    env.action_space.seed(1)
    actions = [int(a) for a in np.random.default_rng(1).integers(env.action_space.n, size=steps)]
    rates = []
    for repetition in range(warmups + repetitions):
        env.reset(seed=1)
        step, reset = env.step, env.reset
        start = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()
        elapsed = time.perf_counter() - start
        if repetition >= warmups:
            rates.append(steps / elapsed)
    line(f"step: {world} from Python", rates, "steps/s")
    return rates


def bench_signal(steps, seeds, repetitions, warmups, jobs):
    with open(SOURCE / "manifests" / "playworld.json") as f:
        manifest = json.load(f)
    work = pathlib.Path(tempfile.mkdtemp(prefix="imrl-python-bench-"))
    (work / "zero.py").write_text(ZERO_SIGNAL)
    count = {"beta": 0.1, "over": "state", "scope": "transitions"}
    manifest.update(
        name="python-signal-bench", steps=steps, seeds={"count": seeds, "root": 2005},
        evaluation={"enabled": False}, output=str(work / "runs"),
        motivation=[{"plugin": "imrl/count-novelty-v1", "params": count}],
        variants={
            "python": {"motivation": [{"plugin": "imrl/python-v1", "params": {
                "module": str(SOURCE / "examples" / "python" / "count_novelty.py"), "class": "CountNovelty",
                "args": count}}]},
            "python-zero": {"motivation": [{"plugin": "imrl/python-v1", "params": {
                "module": str(work / "zero.py"), "class": "Zero"}}]},
            "none": {"motivation": []},
        })
    manifest.pop("description", None)
    per_variant = {}
    for repetition in range(warmups + repetitions):
        run = imrl.run(manifest, out=work / "runs", jobs=jobs, plot=False, force=True, quiet=True)
        if not run.ok:
            sys.exit(f"python_bench: a run failed: {run.runs[run.runs.status != 'ok'].to_string()}")
        if repetition < warmups:
            continue
        seconds = run.runs.groupby("variant", observed=True)["seconds"].median()
        for variant, s in seconds.items():
            per_variant.setdefault(variant, []).append(s)
    for variant in ("base", "python", "python-zero", "none"):
        label = {"base": "C++ count novelty", "python": "Python count novelty", "python-zero": "Python, returns 0",
                 "none": "no signal"}[variant]
        line(f"signal: playworld + options, {label}", [steps / s for s in per_variant[variant]], "steps/s per run")
    us = lambda a, b: [(x - y) / steps * 1e6 for x, y in zip(per_variant[a], per_variant[b])]
    line("signal: the Python call (returns 0) per step, vs no signal", us("python-zero", "none"), "us")
    line("signal: Python count novelty per step, vs C++", us("python", "base"), "us")
    shutil.rmtree(work)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="tiny sizes, once each: what CTest runs")
    parser.add_argument("--repetitions", type=int, default=7)
    parser.add_argument("--warmups", type=int, default=1)
    parser.add_argument("--only", action="append", choices=["step", "signal"])
    args = parser.parse_args()
    groups = args.only or ["step", "signal"]
    print(describe_machine(), flush=True)
    if args.smoke:
        repetitions, warmups, steps, run_steps, seeds = 1, 0, 10000, 500, 1
    else:
        repetitions, warmups, steps, run_steps, seeds = args.repetitions, args.warmups, 2_000_000, 25000, 3
    if "step" in groups:
        for world in ("imrl/playworld-v1", "imrl/gridworld-v1"):
            bench_step(world, steps, repetitions, warmups)
    if "signal" in groups:
        bench_signal(run_steps, seeds, repetitions, warmups, jobs=1)


if __name__ == "__main__":
    main()
