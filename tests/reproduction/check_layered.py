#!/usr/bin/env python3
"""Checks a run directory of manifests/continuous-playworld.json against the claim docs/layered.md makes.

Usage: check_layered.py RUN_DIR [--json]

Prints one line per claim (PASS/FAIL with the measured value) and exits 1 if any claim fails. Over
the variant "base" (the paper's agent over imrl/grid-v1), with the acquisition step of
summary.json (first evaluation achieved, then at least 8 of the next 10):
  1. light_on, door_open and bell are each acquired in at least 80% of seeds, and all three
     together in at least 80%;
  2. light_on is acquired strictly before door_open in at least 70% of seeds.
"""
import json
import sys
from pathlib import Path

VARIANT = "base"
KEY_EVENTS = ("light_on", "door_open", "bell")


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    summary = json.loads((Path(argv[1]) / "summary.json").read_text())
    block = summary["variants"][VARIANT]
    seeds = len(block["seeds"])
    per_seed = {e: block["events"][e]["acquisition_step"]["per_seed"] for e in KEY_EVENTS}

    results = []

    def claim(name, share, threshold, count):
        results.append({"claim": name, "pass": share >= threshold, "measured": f"{count}/{seeds} = {share:.2f}"})

    for event in KEY_EVENTS:
        count = sum(step is not None for step in per_seed[event])
        claim(f"{event} acquired in >= 80% of seeds", count / seeds, 0.8, count)
    together = sum(all(per_seed[e][i] is not None for e in KEY_EVENTS) for i in range(seeds))
    claim("light_on, door_open and bell all acquired in >= 80% of seeds", together / seeds, 0.8, together)
    ordered = sum(per_seed["light_on"][i] is not None and per_seed["door_open"][i] is not None
                  and per_seed["light_on"][i] < per_seed["door_open"][i] for i in range(seeds))
    claim("light_on acquired before door_open in >= 70% of seeds", ordered / seeds, 0.7, ordered)

    if "--json" in argv:
        print(json.dumps(results, indent=2))
    else:
        for r in results:
            print(f"{'PASS' if r['pass'] else 'FAIL'}  {VARIANT}: {r['claim']}: {r['measured']}")
    return 0 if all(r["pass"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
