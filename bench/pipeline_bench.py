#!/usr/bin/env python3
"""The results pipeline's benchmarks of docs/performance.md: what `imrl run` costs end to end, with
its figures, and where that time goes (protocol as imrl-bench's, bench/README.md).

  run20     imrl run manifests/playworld.json (20 seeds, figures drawn)
  run100    imrl run manifests/playworld.json --seeds 100 --jobs 2, and its run directory's size
  compare   imrl compare on the run directory of manifests/compare-motivation.json (5 variants x 20
            seeds, run once beforehand with --no-plot)
  parts     for the 20 seeds: the same run with --no-plot (computing and writing the files), the
            figure script alone on its run directory, and the script's imports alone

Each repetition runs the commands of a group one after the other in a fresh output folder; a line
gives the median wall time over repetitions with the fastest and the slowest, and the median CPU
time (user + system, children included). Sizes are bytes on disk (`du -sb`), per file and per seed.

Usage: bench/pipeline_bench.py BUILD_DIR [--repetitions N] [--smoke] [--json FILE]
"""

import argparse
import json
import os
import pathlib
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

SOURCE = pathlib.Path(__file__).resolve().parents[1]
PYTHON = "/usr/bin/python3"


def timed(command, **options):
    """Wall and CPU seconds (this child's user + system) of `command`, which must succeed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          **options)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{' '.join(map(str, command))} failed ({done.returncode}):\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def size_of(path):
    return int(subprocess.run(["du", "-sb", str(path)], capture_output=True, text=True,
                              check=True).stdout.split()[0])


def summary(name, samples, target=None):
    walls = sorted(wall for wall, _ in samples)
    line = {"what": name, "median_s": statistics.median(walls), "fastest_s": walls[0],
            "slowest_s": walls[-1], "cpu_s": statistics.median(cpu for _, cpu in samples),
            "repetitions": len(samples)}
    if target is not None:
        line["target_s"] = target
    mark = "" if target is None else f"  (target <= {target:g} s)"
    print(f"{name:<44} {line['median_s']:6.2f} s [{line['fastest_s']:.2f} .. {line['slowest_s']:.2f}]"
          f"  cpu {line['cpu_s']:5.2f} s{mark}", flush=True)
    return line


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build", type=pathlib.Path, help="the build folder (holding bin/imrl)")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--smoke", action="store_true",
                        help="tiny sizes, once each: that the benchmark runs, not what it measures")
    parser.add_argument("--json", type=pathlib.Path, help="also write every figure as JSON")
    args = parser.parse_args(argv)
    host = str(args.build / "bin" / "imrl")
    plot = str(args.build / "share" / "imrl" / "imrl_plot.py")
    manifest = str(SOURCE / "manifests" / "playworld.json")
    repetitions = 1 if args.smoke else max(1, args.repetitions)
    small = ["--set", "/steps=2000", "--seeds", "2"] if args.smoke else []
    many = ["--set", "/steps=2000", "--seeds", "4"] if args.smoke else ["--seeds", "100"]
    env = dict(os.environ, IMRL_PLUGIN_PATH="")
    lines, sizes = [], {}
    with tempfile.TemporaryDirectory() as work:
        work = pathlib.Path(work)
        run20, run100, compare, no_plot, figures, imports = [], [], [], [], [], []
        motivation = work / "compare-motivation"
        timed([host, "run", str(SOURCE / "manifests" / "compare-motivation.json"), "--out",
               str(motivation), "--no-plot"] + small, env=env)
        for _ in range(repetitions + 1):  # the first, untimed, warms the caches
            samples = []
            # Each run writes a fresh run directory, as the commands are written (without --force,
            # whose clearing of the earlier one would be timed too).
            for stale in ("run20", "run100", "parts"):
                shutil.rmtree(work / stale, ignore_errors=True)
            for name, command in (
                    ("run20", [host, "run", manifest, "--out", str(work / "run20")] + small),
                    ("run100", [host, "run", manifest, "--out", str(work / "run100"), "--jobs", "2"]
                     + many),
                    ("compare", [host, "compare", str(motivation)]),
                    ("no_plot", [host, "run", manifest, "--out", str(work / "parts"), "--no-plot"]
                     + small),
                    ("figures", [PYTHON, plot, str(work / "parts"), "--out", str(work / "figures")]),
                    ("imports", [PYTHON, "-c", f"import sys; sys.path.insert(0, {os.path.dirname(plot)!r}); "
                                 "import imrl_plot"])):
                samples.append(timed(command, env=env))
            for bucket, sample in zip((run20, run100, compare, no_plot, figures, imports), samples):
                bucket.append(sample)
        for bucket in (run20, run100, compare, no_plot, figures, imports):
            del bucket[0]
        lines.append(summary("imrl run playworld.json (20 seeds)", run20, 1.5))
        lines.append(summary("imrl run ... --seeds 100 --jobs 2", run100, 3.0))
        lines.append(summary("imrl compare (compare-motivation)", compare, 2.0))
        lines.append(summary("  20 seeds, --no-plot (compute and write)", no_plot))
        lines.append(summary("  20 seeds, imrl_plot.py alone", figures))
        lines.append(summary("  20 seeds, imrl_plot.py's imports alone", imports))
        seeds = 4 if args.smoke else 100
        for name in sorted(os.listdir(work / "run100")):
            sizes[name] = size_of(work / "run100" / name)
        sizes["total"] = size_of(work / "run100")
        print(f"run directory of {seeds} seeds: {sizes['total'] / 1e6:.1f} MB "
              f"({sizes['total'] / seeds / 1e3:.0f} kB a seed; target <= 40 MB for 100)")
        for name, size in sorted(sizes.items(), key=lambda item: -item[1]):
            if name != "total":
                print(f"  {name:<28} {size / 1e6:7.2f} MB")
    if args.json:
        args.json.write_text(json.dumps({"timings": lines, "run_directory_bytes": sizes,
                                         "seeds": seeds}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
