#!/usr/bin/env python3
"""Checks the comparison of a run directory of manifests/noisy-tv.json, manifests/playroom.json,
manifests/noisy-tv-features.json or manifests/explore-features.json against the results
docs/comparisons.md reports, and of manifests/transfer.json or manifests/transfer-playroom.json
against those docs/reproduction.md reports.

Usage: check_comparisons.py noisy-tv|playroom|noisy-tv-features|explore-features|transfer|transfer-playroom RUN_DIR

Reads RUN_DIR/comparison.json (written by `imrl compare`), prints one line per claim (PASS/FAIL
with the measured interquartile mean and its 95% bootstrap interval over seeds) and exits 1 if
any claim fails. The claims:
  noisy-tv  1. the prediction-error variant spends more than 60% of the last quarter of the run at
               the random station (station 1), the whole interval above 0.6;
            2. so does the surprisal variant;
            3. the signed learning-progress variant spends less than 20% there, the whole
               interval below 0.2;
  playroom  4. late in the run the intrinsically motivated agent needs fewer steps between
               extrinsic rewards than the extrinsic-only agent, with intervals that do not overlap.
  noisy-tv-features
            5. the forward-model variant spends at least twice the share of late steps facing the
               screen that the RND variant spends, its interval above RND's;
            6. the same against the signed learning-progress variant (imrl/iac-v1);
  explore-features
            7. on extrinsic reward alone the charger (bell) is acquired within 2,000 steps (IQM and
               its whole interval);
            8. forward-model error and learning progress delay it: their intervals lie above the
               extrinsic-only agent's.
  transfer  9. after play the bell task is acquired sooner than by the same agent from scratch,
               intervals apart;
           10. so is the light_off task;
           11. after play the door_close task earns less reward late in the phase than from
               scratch, intervals apart;
  transfer-playroom
           12. the agent from scratch earns its first monkey reward sooner (IQM) than after play,
               and sooner than from scratch without optimistic initial values.
"""
import json
import sys
from pathlib import Path

RANDOM_STATION = "1"


class MissingResult(Exception):
    pass


def entry(report, group_id, metric_id, variant):
    for group in report["groups"]:
        for metric in group["metrics"] if group["id"] == group_id else []:
            if metric["id"] == metric_id and variant in metric["variants"]:
                return metric["variants"][variant]
    raise MissingResult(f"comparison.json has no {group_id} / {metric_id} for variant {variant}")


def describe(e):
    return f"IQM {e['iqm']:.4g} [{e['ci'][0]:.4g}, {e['ci'][1]:.4g}] over {e['n']} seeds"


def noisy_tv_claims(report):
    share = lambda variant: entry(report, "occupancy-station", RANDOM_STATION, variant)  # noqa: E731
    claims = []
    for variant in ("prediction-error", "surprisal"):
        e = share(variant)
        claims.append((f"{variant} spends more than 60% of late steps at the random station",
                       e["ci"][0] > 0.6, describe(e)))
    e = share("learning-progress")
    claims.append(("signed learning progress spends less than 20% of late steps at the random station",
                   e["ci"][1] < 0.2, describe(e)))
    return claims


def playroom_claims(report):
    intrinsic = entry(report, "steps-between-rewards", "steps-between-rewards", "intrinsic")
    extrinsic = entry(report, "steps-between-rewards", "steps-between-rewards", "extrinsic-only")
    return [("the intrinsic agent needs fewer late steps between extrinsic rewards, intervals apart",
             intrinsic["ci"][1] < extrinsic["ci"][0],
             f"intrinsic {describe(intrinsic)}; extrinsic-only {describe(extrinsic)}")]


def noisy_tv_features_claims(report):
    share = lambda variant: entry(report, "occupancy-faces_tv", "1", variant)  # noqa: E731
    forward = share("forward-model")
    claims = []
    for other in ("rnd", "learning-progress"):
        e = share(other)
        claims.append((f"forward-model spends at least twice {other}'s share of late steps facing the screen, "
                       "intervals apart",
                       forward["iqm"] >= 2 * e["iqm"] and forward["ci"][0] > e["ci"][1],
                       f"forward-model {describe(forward)}; {other} {describe(e)}"))
    return claims


def explore_features_claims(report):
    bell = lambda variant: entry(report, "acquisition-step", "bell", variant)  # noqa: E731
    alone = bell("extrinsic-only")
    claims = [("on extrinsic reward alone the charger is acquired within 2,000 steps",
               alone["ci"][1] <= 2000, describe(alone))]
    for variant in ("forward-model", "learning-progress"):
        e = bell(variant)
        claims.append((f"{variant} delays the charger's acquisition, intervals apart",
                       e["ci"][0] > alone["ci"][1], f"{variant} {describe(e)}; extrinsic-only {describe(alone)}"))
    return claims


def transfer_claims(report):
    claims = []
    for task in ("bell", "light_off"):
        played, scratch = (entry(report, f"phase-{task}-acquisition-step", task, f"{task}-{start}")
                           for start in ("after-play", "from-scratch"))
        claims.append((f"after play the {task} task is acquired sooner than from scratch, intervals apart",
                       played["ci"][1] < scratch["ci"][0],
                       f"after play {describe(played)}; from scratch {describe(scratch)}"))
    played, scratch = (entry(report, "phase-door_close-late-reward", "late-reward", f"door_close-{start}")
                       for start in ("after-play", "from-scratch"))
    claims.append(("after play the door_close task earns less late reward than from scratch, intervals apart",
                   played["ci"][1] < scratch["ci"][0],
                   f"after play {describe(played)}; from scratch {describe(scratch)}"))
    return claims


def transfer_playroom_claims(report):
    first = lambda variant: entry(report, "phase-monkey-first-reward", "first-reward", variant)  # noqa: E731
    scratch = first("monkey-from-scratch")
    return [(f"from scratch the first monkey reward comes sooner than {other.removeprefix('monkey-')}",
             scratch["iqm"] < first(other)["iqm"], f"from scratch {describe(scratch)}; {other} {describe(first(other))}")
            for other in ("monkey-after-play", "monkey-from-scratch-no-optimism")]


def main(argv):
    checks = {"noisy-tv": noisy_tv_claims, "playroom": playroom_claims,
              "noisy-tv-features": noisy_tv_features_claims, "explore-features": explore_features_claims,
              "transfer": transfer_claims, "transfer-playroom": transfer_playroom_claims}
    if len(argv) != 3 or argv[1] not in checks:
        print(__doc__.strip().splitlines()[3], file=sys.stderr)
        return 2
    report = json.loads((Path(argv[2]) / "comparison.json").read_text())
    try:
        claims = checks[argv[1]](report)
    except MissingResult as e:
        print(f"FAIL  {e}")
        return 1
    failed = 0
    for name, ok, measured in claims:
        print(f"{'PASS' if ok else 'FAIL'}  {name}: {measured}")
        failed += not ok
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
