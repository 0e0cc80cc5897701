"""A sweep on the test Slurm (tests/cluster/slurm.sh) as 4 array tasks plus the gather job,
against the same sweep in one process, and where the difference goes. Prints one line per
figure: the median over the repetitions, with the extremes.

Usage: /usr/bin/python3 bench/slurm_sweep.py IMRL_HOST [REPETITIONS]
Starts its own Slurm in a scratch folder and stops it at the end; needs root and Debian's
slurmctld, slurmd, slurm-client and munge.
"""

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SLURM_SH = os.path.join(TOP, "tests", "cluster", "slurm.sh")
MANIFEST = os.path.join(TOP, "manifests", "compare-motivation.json")
# compare-motivation at 5 seeds of 10,000 steps: 40 runs, a few seconds in one process.
SWEEP = [MANIFEST, "--seeds", "5", "--set", "/steps=10000", "--no-plot"]


def main():
    host = os.path.abspath(sys.argv[1])
    repetitions = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    scratch = tempfile.mkdtemp(prefix="imrl-bench-slurm-")
    os.chmod(scratch, 0o755)
    slurm_dir = os.path.join(scratch, "slurm")
    env = {**{k: v for k, v in os.environ.items() if not k.startswith("SLURM_")},
           "SLURM_CONF": os.path.join(slurm_dir, "slurm.conf"), "IMRL_PLUGIN_PATH": ""}
    subprocess.run([SLURM_SH, "start", slurm_dir], check=True, stdout=subprocess.DEVNULL)
    figures = {}
    try:
        for _ in range(repetitions):
            for name, value in once(host, scratch, env).items():
                figures.setdefault(name, []).append(value)
    finally:
        subprocess.run([SLURM_SH, "stop", slurm_dir], check=False, stdout=subprocess.DEVNULL)
        shutil.rmtree(scratch, ignore_errors=True)
    print(f"load average {open('/proc/loadavg').read().split()[:3]}, {repetitions} repetitions, "
          f"{os.cpu_count()} cores")
    for name, values in figures.items():
        print(f"{name}: median {statistics.median(values):.2f} (min {min(values):.2f}, max {max(values):.2f})")


def squeue(env, *jobs):
    out = subprocess.run(["squeue", "-h", "-j", ",".join(jobs), "-o", "%i %T"], env=env, check=False,
                         stdout=subprocess.PIPE, text=True).stdout
    return [line.split() for line in out.splitlines() if line.strip()]


def once(host, scratch, env):
    one = os.path.join(scratch, "one")
    start = time.monotonic()
    subprocess.run([host, "run", *SWEEP, "--jobs", "2", "--out", one], check=True, env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    one_process = time.monotonic() - start
    shutil.rmtree(one)

    out = os.path.join(scratch, "array")
    start = time.monotonic()
    submitted = subprocess.run([host, "submit", *SWEEP, "--tasks", "4", "--out", out], check=True, env=env,
                               stdout=subprocess.PIPE, text=True).stdout
    submit_done = time.monotonic()
    array = submitted.split("array job ")[1].split(":")[0]
    gather = submitted.split("gather job ")[1].split(":")[0]
    first_task = array_done = gather_start = None
    while True:
        listed = squeue(env, array, gather)
        now = time.monotonic()
        tasks = [state for job, state in listed if job.startswith(array + "_") or job == array]
        if first_task is None and "RUNNING" in tasks:
            first_task = now
        if array_done is None and first_task is not None and not tasks:
            array_done = now
        if gather_start is None and any(job == gather and state == "RUNNING" for job, state in listed):
            gather_start = now
        if not listed:
            break
        time.sleep(0.05)
    end = time.monotonic()
    gather_start = gather_start or array_done  # a gather too short to be seen running
    if not os.path.exists(os.path.join(out, "runs.csv")):
        raise SystemExit(f"the gather job wrote no results: see {out}/slurm/logs")
    shutil.rmtree(out)
    return {"one process, --jobs 2: wall s": one_process,
            "4 array tasks + gather job: wall s (from imrl submit to the gather job's end)": end - start,
            "  imrl submit (validation, scripts, two sbatch calls) s": submit_done - start,
            "  until the first task runs s": first_task - submit_done,
            "  first task running to last task done s": array_done - first_task,
            "  last task done to the gather job's end s": end - array_done,
            "  of which the gather job running s": end - gather_start}


if __name__ == "__main__":
    main()
