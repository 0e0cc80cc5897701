#!/usr/bin/env python3
"""Checks a run directory of manifests/playworld.json against the paper's claims.

Usage: check_playworld.py RUN_DIR [--json]

Prints one line per claim (PASS/FAIL with the measured value) and exits 1 if any claim fails.
The claims and their thresholds are those docs/reproduction.md discusses:
  1. light_on is acquired by a median of at most 5,000 steps;
  2. door_open and bell are acquired by a median of at most 20,000 steps;
  3. over the last 20 evaluations light_on, door_open and bell are achieved in at least 85% of
     seed-evaluation pairs, with median steps at most 60;
  4. light_on is acquired before door_open, and door_open no later than bell, in at least 80% of seeds;
  5. light_on's intrinsic reward over its first 5 occurrences is at least 5 times its mean over
     the last 5,000 steps (both means pooled over seeds; the smallest per-seed ratio is reported);
and reports what happens to light_off and door_close.
"""
import csv
import gzip
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path

VARIANT = "base"
KEY_EVENTS = ("light_on", "door_open", "bell")
FINAL_EVALUATIONS = 20


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    run = Path(argv[1])
    summary = json.loads((run / "summary.json").read_text())
    manifest = json.loads((run / "manifest.resolved.json").read_text())
    steps_total = manifest["steps"]
    events = summary["variants"][VARIANT]["events"]
    seeds = summary["variants"][VARIANT]["seeds"]

    evaluation = defaultdict(list)  # (seed, event) -> [(step, steps, achieved)]
    with open(run / "evaluation.csv", newline="") as f:
        for row in csv.DictReader(f):
            if row["variant"] == VARIANT:
                evaluation[(int(row["seed"]), row["event"])].append(
                    (int(row["step"]), int(row["steps"]), row["achieved"] == "1"))
    intrinsic = defaultdict(list)  # seed -> [(step, reward)] for light_on
    with gzip.open(run / "intrinsic.csv.gz", "rt", newline="") as f:
        for row in csv.DictReader(f):
            if row["variant"] == VARIANT and row["event"] == "light_on":
                intrinsic[int(row["seed"])].append((int(row["step"]), float(row["reward"])))

    results = []

    def claim(name, ok, measured):
        results.append({"claim": name, "pass": bool(ok), "measured": measured})

    def median_acquisition(event):
        return events[event]["acquisition_step"]["median"]

    m = median_acquisition("light_on")
    claim("light_on acquired by a median of <= 5000 steps", m is not None and m <= 5000, m)
    for event in ("door_open", "bell"):
        m = median_acquisition(event)
        claim(f"{event} acquired by a median of <= 20000 steps", m is not None and m <= 20000, m)

    for event in KEY_EVENTS:
        last = [r for s in seeds for r in evaluation[(s, event)][-FINAL_EVALUATIONS:]]
        rate = sum(r[2] for r in last) / len(last) if last else 0.0
        med = statistics.median(r[1] for r in last) if last else None
        claim(f"{event} achieved in >= 85% of the last 20 evaluations", rate >= 0.85, round(rate, 4))
        claim(f"{event} median steps <= 60 in the last 20 evaluations", med is not None and med <= 60, med)

    per_seed = {e: events[e]["acquisition_step"]["per_seed"] for e in KEY_EVENTS}
    ordered = 0
    for i in range(len(seeds)):
        light, door, bell = (per_seed[e][i] for e in KEY_EVENTS)
        if None not in (light, door, bell) and light < door <= bell:
            ordered += 1
    share = ordered / len(seeds) if seeds else 0.0
    claim("light_on before door_open no later than bell in >= 80% of seeds", share >= 0.8, round(share, 4))

    first, late, ratios = [], [], []
    for s in seeds:
        rewards = intrinsic[s]
        seed_first = [r for _, r in rewards[:5]]
        seed_late = [r for step, r in rewards if step > steps_total - 5000]
        first += seed_first
        late += seed_late
        if seed_first and seed_late:
            ratios.append(statistics.fmean(seed_first) / statistics.fmean(seed_late))
    ratio = statistics.fmean(first) / statistics.fmean(late) if first and late else 0.0
    claim("light_on reward over its first 5 occurrences >= 5x its mean over the last 5000 steps",
          ratio >= 5.0, {"pooled": round(ratio, 3), "smallest_seed": round(min(ratios), 3) if ratios else None,
                         "seeds_at_least_5": sum(r >= 5.0 for r in ratios)})

    for event in ("light_off", "door_close"):
        last = [r for s in seeds for r in evaluation[(s, event)][-FINAL_EVALUATIONS:]]
        rate = sum(r[2] for r in last) / len(last) if last else 0.0
        results.append({"report": f"{event} achieved in the last 20 evaluations", "measured": round(rate, 4),
                        "acquired_seeds": events[event]["acquisition_step"]["acquired"]})

    if "--json" in argv:
        print(json.dumps(results, indent=2))
    else:
        for r in results:
            if "claim" in r:
                print(f"{'PASS' if r['pass'] else 'FAIL'}  {r['claim']}: {r['measured']}")
            else:
                print(f"info  {r['report']}: {r['measured']} (acquired in {r['acquired_seeds']} seeds)")
    return 0 if all(r.get("pass", True) for r in results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
