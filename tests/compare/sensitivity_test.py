"""Tests of the sensitivity section of `imrl_compare.py` (imrl_sensitivity.py) on a synthetic run
directory of a 2 x 2 sweep whose values are chosen so that the answers are known.

Usage: sensitivity_test.py IMRL_COMPARE_PY [unittest arguments]
"""

import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy

SCRIPT = None  # the imrl_compare.py under test, from the command line
RESAMPLES = "300"
STEPS = 1000
EVERY = 40  # 25 evaluations, of which the last 20 count
SEEDS = (0, 1, 2, 3, 4, 5)
A, B = "/learner/params/a", "/motivation/0/params/b"
# Evaluations among the last 20 in which light_on occurred, per seed: a=1,b=x is best; a=1,b=y is
# the same on every seed (indistinguishable); the others are worse on every seed by a constant,
# so the paired difference is that constant in every bootstrap sample.
BEST = (20, 19, 18, 20, 17, 18)
POINTS = {
    "a=1,b=x": ({A: 1, B: "x"}, BEST),
    "a=1,b=y": ({A: 1, B: "y"}, BEST),
    "a=2,b=x": ({A: 2, B: "x"}, tuple(k - 10 for k in BEST)),
    "a=2,b=y": ({A: 2, B: "y"}, tuple(k - 16 for k in BEST)),
}


def make_run_dir(path):
    os.makedirs(path)
    manifest = {"name": "synthetic-sweep", "steps": STEPS, "run_base": True, "variants": {},
                "seeds": {"count": len(SEEDS), "root": 5},
                "evaluation": {"enabled": True, "every": EVERY, "horizon": 150},
                "sweep": {A: [1, 2], B: ["x", "y"]}, "sweep_mode": "product"}
    with open(os.path.join(path, "manifest.resolved.json"), "w", encoding="utf-8") as stream:
        json.dump(manifest, stream)
    summary = {"name": "synthetic-sweep", "steps": STEPS,
               "acquisition": {"window": 10, "needed": 8}, "variants": {}}
    evaluation, episodes = [], []
    for variant, (point, hits) in POINTS.items():
        summary["variants"][variant] = {
            "runs": len(SEEDS), "seeds": list(SEEDS), "steps": STEPS, "over": "base",
            "point": point,
            "events": {"light_on": {"acquisition_step": {"per_seed": [300] * len(SEEDS)}}}}
        for seed, hit in zip(SEEDS, hits):
            for index in range(STEPS // EVERY):
                # The last 20 evaluations hold `hit` successes; the first 5 none.
                achieved = int(index >= 5 and index - 5 < hit)
                evaluation.append((variant, seed, (index + 1) * EVERY, "light_on",
                                   20 if achieved else 150, achieved))
            episodes.append((variant, seed, 0, 0, STEPS, 0, 0))
    with open(os.path.join(path, "summary.json"), "w", encoding="utf-8") as stream:
        json.dump(summary, stream)
    # csv.writer quotes the variant names, which hold commas, as the host does.
    for name, header, rows in (
            ("evaluation.csv", ("variant", "seed", "step", "event", "steps", "achieved"), evaluation),
            ("episodes.csv", ("variant", "seed", "episode", "start_step", "steps", "return_ext",
                              "return_int"), episodes)):
        with open(os.path.join(path, name), "w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow(header)
            writer.writerows(rows)


def final_rates_from_csv(path):
    """Per variant, each seed's share of its last 20 evaluations with light_on, from the CSV."""
    rows = {}
    with open(os.path.join(path, "evaluation.csv"), newline="", encoding="utf-8") as stream:
        for row in csv.DictReader(stream):
            rows.setdefault((row["variant"], row["seed"]), []).append(
                (int(row["step"]), int(row["achieved"])))
    rates = {}
    for (variant, _), evaluations in sorted(rows.items()):
        final = [achieved for _, achieved in sorted(evaluations)[-20:]]
        rates.setdefault(variant, []).append(sum(final) / len(final))
    return rates


def iqm(values):
    ordered = sorted(values)
    cut = len(ordered) // 4
    return float(numpy.mean(ordered[cut:len(ordered) - cut]))


class sensitivity_test(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.mkdtemp(prefix="imrl-sensitivity-")
        cls.run_dir = os.path.join(cls.folder, "run")
        make_run_dir(cls.run_dir)
        result = subprocess.run([sys.executable, SCRIPT, cls.run_dir, "--resamples", RESAMPLES],
                                capture_output=True, text=True, check=False)
        if result.returncode != 0:
            raise AssertionError(result.stderr)
        with open(os.path.join(cls.run_dir, "comparison.json"), encoding="utf-8") as stream:
            cls.report = json.load(stream)
        with open(os.path.join(cls.run_dir, "comparison.md"), encoding="utf-8") as stream:
            cls.markdown = stream.read()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.folder)

    def metric(self, group):
        (analysis,) = self.report["sensitivity"]
        (entry,) = [g for g in analysis["groups"] if g["id"] == group]
        (metric,) = entry["metrics"]
        return analysis, metric

    def test_best_point_and_indistinguishable_points(self):
        analysis, rate = self.metric("achievement-rate")
        self.assertEqual(analysis["over"], "base")
        self.assertEqual(analysis["parameters"], [A, B])
        rates = final_rates_from_csv(self.run_dir)
        best = max(POINTS, key=lambda variant: iqm(rates[variant]))
        self.assertEqual(rate["best"]["variant"], best)
        self.assertEqual(best, "a=1,b=x")
        self.assertAlmostEqual(rate["best"]["iqm"], iqm(rates[best]))
        self.assertAlmostEqual(rate["best"]["iqm"], 0.9375)  # (18 + 18 + 19 + 20) / 4 / 20
        self.assertEqual(rate["best"]["indistinguishable"], ["a=1,b=y"])
        self.assertEqual(rate["best"]["compared"], 3)
        # Every point acquires at step 300 on every seed: all tie with the first.
        _, acquisition = self.metric("acquisition-step")
        self.assertEqual(acquisition["best"]["variant"], "a=1,b=x")
        self.assertEqual(len(acquisition["best"]["indistinguishable"]), 3)

    def test_grid_table_holds_the_iqm_of_each_point_computed_from_the_csv(self):
        rates = final_rates_from_csv(self.run_dir)
        section = self.markdown[self.markdown.index("## Sensitivity"):]
        rate_table = section[section.index("Final achievement rate: light on"):]
        grid = rate_table[rate_table.index("| a \\ b | x | y |"):].splitlines()
        self.assertEqual(grid[1], "| --- | ---: | ---: |")
        for line, a in zip(grid[2:4], (1, 2)):
            cells = [cell.strip() for cell in line.strip("|").split("|")]
            self.assertEqual(cells[0], str(a))
            for cell, b in zip(cells[1:], ("x", "y")):
                self.assertTrue(cell.strip("*").startswith(f"{iqm(rates[f'a={a},b={b}']):.3f} ["),
                                (cell, a, b))
        self.assertIn("**0.938 [", grid[2])  # the best point in bold
        self.assertIn("| light on | a=1,b=x | 0.938 [", section)
        self.assertIn("| 1 of 3 |", section)

    def test_figures_and_no_section_without_a_sweep(self):
        figures = os.path.join(self.run_dir, "figures")
        self.assertIn("![Final achievement rate against the swept parameters]"
                      "(figures/sensitivity-achievement-rate.png)", self.markdown)
        for stem in ("sensitivity-achievement-rate", "sensitivity-acquisition-step"):
            for extension in (".png", ".svg"):
                self.assertTrue(os.path.isfile(os.path.join(figures, stem + extension)), stem)
        # A copy of the run directory without the points recorded: no section, and the old
        # figures go.
        run_dir = os.path.join(self.folder, "unswept")
        shutil.copytree(self.run_dir, run_dir)
        figures = os.path.join(run_dir, "figures")
        summary_path = os.path.join(run_dir, "summary.json")
        with open(summary_path, encoding="utf-8") as stream:
            summary = json.load(stream)
        for entry in summary["variants"].values():
            del entry["over"], entry["point"]
        with open(summary_path, "w", encoding="utf-8") as stream:
            json.dump(summary, stream)
        result = subprocess.run([sys.executable, SCRIPT, run_dir, "--resamples", RESAMPLES],
                                capture_output=True, text=True, check=False)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(run_dir, "comparison.json"), encoding="utf-8") as stream:
            self.assertNotIn("sensitivity", json.load(stream))
        self.assertFalse([name for name in os.listdir(figures) if name.startswith("sensitivity-")])


if __name__ == "__main__":
    SCRIPT = sys.argv[1]
    unittest.main(argv=[sys.argv[0]] + sys.argv[2:])
