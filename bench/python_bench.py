#!/usr/bin/env python3
"""The Python benchmarks of docs/performance.md (protocol as imrl-bench's, README.md).

  step    imrl.make(world) stepped from Python through Gymnasium's API (random actions drawn
          beforehand; reset at an episode's end): steps per second of wall time and of the
          process's CPU time.
  signal  the paper's experiment (manifests/playworld.json, evaluation off) with count novelty as the
          signal: the C++ plugin (imrl/count-novelty-v1), the same signal in Python through
          imrl/python-v1 (examples/python/count_novelty.py), a Python signal that returns 0 at once,
          and no signal; each repetition runs one sweep per signal (imrl run, --jobs 1), in a
          rotating order: steps per second per run (wall time, from runs.csv), steps per second
          of the sweep's CPU time (the child's rusage), and the CPU cost per step of the Python
          call (returns 0 - no signal) and of the Python signal (Python - C++), each the median
          over repetitions of the per-repetition differences.

Run with Debian's python3 and PYTHONPATH=<build>/python:
  PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--smoke] [--repetitions N]
"""

import argparse
import json
import os
import pathlib
import platform
import resource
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
    rates, cpu_rates = [], []
    for repetition in range(warmups + repetitions):
        env.reset(seed=1)
        step, reset = env.step, env.reset
        start, cpu_start = time.perf_counter(), time.process_time()
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()
        elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu_start
        if repetition >= warmups:
            rates.append(steps / elapsed)
            cpu_rates.append(steps / cpu)
    line(f"step: {world} from Python, wall time", rates, "steps/s")
    # On a shared machine the process waits for a core: its own CPU time is what the step costs.
    line(f"step: {world} from Python, CPU time", cpu_rates, "steps/s")


def child_cpu_seconds():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def bench_signal(steps, seeds, repetitions, warmups):
    with open(SOURCE / "manifests" / "playworld.json") as f:
        base = json.load(f)
    base.pop("description", None)
    work = pathlib.Path(tempfile.mkdtemp(prefix="imrl-python-bench-"))
    (work / "zero.py").write_text(ZERO_SIGNAL)
    count = {"beta": 0.1, "over": "state", "scope": "transitions"}
    signals = {
        "C++ count novelty": [{"plugin": "imrl/count-novelty-v1", "params": count}],
        "Python count novelty": [{"plugin": "imrl/python-v1", "params": {
            "module": str(SOURCE / "examples" / "python" / "count_novelty.py"), "class": "CountNovelty",
            "args": count}}],
        "Python, returns 0": [{"plugin": "imrl/python-v1", "params": {"module": str(work / "zero.py"),
                                                                      "class": "Zero"}}],
        "no signal": [],
    }
    names = list(signals)
    # (signal, steps, seeds): the sweeps of one repetition; one-step sweeps measure what starting
    # the interpreter costs (once per process), which the per-step costs leave out.
    sweeps = [(name, steps, seeds) for name in names] + [(name, 1, 1) for name in ("Python, returns 0", "no signal")]
    rate = {sweep: [] for sweep in sweeps}
    cpu = {sweep: [] for sweep in sweeps}
    for repetition in range(warmups + repetitions):
        # The sweeps in a rotating order, so that a change of load spreads over all of them.
        shift = repetition % len(sweeps)
        for sweep in sweeps[shift:] + sweeps[:shift]:
            name, length, count = sweep
            manifest = dict(base, name="python-signal-bench", steps=length, seeds={"count": count, "root": 2005},
                            evaluation={"enabled": False}, motivation=signals[name])
            before = child_cpu_seconds()
            run = imrl.run(manifest, out=work / "runs", jobs=1, plot=False, force=True, quiet=True)
            used = child_cpu_seconds() - before
            if not run.ok:
                sys.exit(f"python_bench: a run failed: {run.runs[run.runs.status != 'ok'].to_string()}")
            if repetition >= warmups:
                # The median run is not the first of its process, which starts the interpreter.
                rate[sweep].append(length / max(run.runs["seconds"].median(), 1e-3))
                cpu[sweep].append(used)
    start = [x - y for x, y in zip(cpu[("Python, returns 0", 1, 1)], cpu[("no signal", 1, 1)])]
    rate = {name: rate[(name, steps, seeds)] for name in names}
    cpu = {name: cpu[(name, steps, seeds)] for name in names}
    for name in names:
        line(f"signal: playworld + options, {name}", rate[name], "steps/s per run (wall)")
    for name in names:
        line(f"signal: playworld + options, {name}", [seeds * steps / c for c in cpu[name]],
             "steps/s (CPU, whole sweep)")
    line("signal: starting Python in a process (once per process)", [x * 1e3 for x in start], "ms (CPU)")
    per_step = lambda a, b: [(x - y - z) / (seeds * steps) * 1e6 for x, y, z in zip(cpu[a], cpu[b], start)]
    line("signal: the Python call (returns 0) per step, vs no signal", per_step("Python, returns 0", "no signal"),
         "us (CPU)")
    line("signal: Python count novelty per step, vs C++", per_step("Python count novelty", "C++ count novelty"),
         "us (CPU)")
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
        repetitions, warmups, steps, run_steps, seeds = args.repetitions, args.warmups, 2_000_000, 100_000, 3
    if "step" in groups:
        for world in ("imrl/playworld-v1", "imrl/gridworld-v1"):
            bench_step(world, steps, repetitions, warmups)
    if "signal" in groups:
        bench_signal(run_steps, seeds, repetitions, warmups)


if __name__ == "__main__":
    main()
