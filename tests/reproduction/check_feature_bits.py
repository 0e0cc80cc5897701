#!/usr/bin/env python3
"""Checks that the feature-space signals give the same bits whatever the number of threads and
whatever the build: the Release build (g++) and the sanitizer build (clang) both run this test
against one committed list of file digests.

Usage: check_feature_bits.py HOST WORK_DIR DIGESTS

Runs short forms of manifests/noisy-tv-features.json (every signal: RND, forward model raw and
ICM, learning progress, episodic novelty, hashed counts, event novelty) and of
manifests/explore-features.json (the same signals with evaluation, so that the learner's frozen
policy is exercised) twice, with --jobs 1 and --jobs 2, and checks that
  1. the two runs' deterministic files are byte-identical;
  2. their SHA-256 digests are those in DIGESTS (tests/reproduction/feature-bits.sha256).
A change that moves any signal's numbers fails 2. If the change is meant to, for instance a
corrected formula, write the digests this prints into DIGESTS and say why in the commit.
"""
import gzip
import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

# Everything but provenance.json (timestamps), runs.csv (wall times) and manifest.resolved.json
# (which records the run directory).
DETERMINISTIC = ("episodes.csv", "intrinsic.csv.gz", "intrinsic_bins.json", "evaluation.csv", "occupancy.csv",
                 "summary.json", "learner.csv")
SHORT = {"noisy-tv-features": ["--set", "/steps=3000", "--seeds", "2"],
         "explore-features": ["--set", "/steps=3000", "--set", "/evaluation/every=1000", "--seeds", "2"]}


def run(host, source, name, out, jobs):
    manifest = source / "manifests" / f"{name}.json"
    command = [host, "run", str(manifest), "--out", str(out), "--force", "--no-plot", "--jobs", str(jobs)]
    done = subprocess.run(command + SHORT[name], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"FAIL  {' '.join(command + SHORT[name])} exited with {done.returncode}:\n{done.stderr}")


def content(path):
    """The file's bytes; a gzip file's unpacked, so that its digest is that of its rows whatever
    zlib's version packed them."""
    data = path.read_bytes()
    return gzip.decompress(data) if path.suffix == ".gz" else data


def digests(directory):
    return {name: hashlib.sha256(content(directory / name)).hexdigest()
            for name in DETERMINISTIC if (directory / name).exists()}


def main(argv):
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[3], file=sys.stderr)
        return 2
    host, work, expected_file = argv[1], Path(argv[2]), Path(argv[3])
    source = Path(__file__).resolve().parents[2]
    shutil.rmtree(work, ignore_errors=True)
    expected = {}
    for line in expected_file.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            digest, key = line.split()
            expected[key] = digest
    measured = {}
    failed = 0
    for name in SHORT:
        one, two = work / f"{name}-jobs1", work / f"{name}-jobs2"
        run(host, source, name, one, 1)
        run(host, source, name, two, 2)
        first, second = digests(one), digests(two)
        same = first == second
        print(f"{'PASS' if same else 'FAIL'}  {name}: --jobs 1 and --jobs 2 give the same {', '.join(first)}")
        failed += not same
        measured.update({f"{name}/{file}": digest for file, digest in first.items()})
    unchanged = measured == expected
    print(f"{'PASS' if unchanged else 'FAIL'}  the files' digests are those of {expected_file.name}")
    if not unchanged:
        failed += 1
        for key in sorted(set(measured) | set(expected)):
            mark = "  " if measured.get(key) == expected.get(key) else "! "
            print(f"{mark}{key}: expected {expected.get(key, '-')}, measured {measured.get(key, '-')}")
        print(f"the digests measured, for {expected_file} if the change is meant:")
        for key, digest in sorted(measured.items()):
            print(f"{digest}  {key}")
    if not failed:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
