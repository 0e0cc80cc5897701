"""Tests of imrl_compare.py and of `imrl compare` on synthetic run directories with values worked
out by hand.

Usage: compare_test.py IMRL_COMPARE_PY IMRL_HOST [unittest arguments, e.g. a test class name]
"""

import csv
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as element_tree

try:
    # imrl_compare.py needs both: say so here rather than in a traceback from a subprocess.
    importlib.import_module("matplotlib")
    import numpy
except ImportError as missing:
    sys.exit(f"the compare tests need matplotlib and numpy for {sys.executable}: {missing} "
             "(on Debian: apt-get install python3-matplotlib python3-numpy)")

SCRIPT = None  # the imrl_compare.py under test, from the command line
HOST = None  # the imrl host, from the command line
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SVG_NAMESPACE = "{http://www.w3.org/2000/svg}"
RESAMPLES = "300"  # enough for intervals that are checked for shape, not for precision

STEPS = 1000  # the late tenth starts at step 900
EVERY = 40  # 25 evaluations, of which the last 20 count
SEEDS = (0, 1, 2, 3, 4)
EVENTS = ("light_on", "bell")
# Acquisition step of light_on per seed (None: never acquired); bell is acquired at 300 always.
ACQUISITION = {"base": (200, 400, None, 600, 800), "better": (100,) * 5, "worse": (None,) * 5}
# Evaluations among the last 20 in which light_on occurred; bell occurs in all of them.
ACHIEVED = {"base": (4, 8, 12, 16, 20), "better": (20,) * 5, "worse": (0,) * 5}
# Extrinsic returns of the two late episodes (steps 900-940 and 940-1000) of each seed.
LATE_RETURNS = {"base": ((1, 1), (1, 0), (0, 1), (-1, 0), (1, 1)), "better": ((1, 1),) * 5,
                "worse": ((0, 0),) * 5}
# Steps at each station (feature "station") that occupancy.csv records for each seed; every seed
# also has the light on for 20 of its recorded steps and off for 30.
STATIONS = {"base": {"0": 30, "2": 90}, "better": {"0": 30, "2": 90}, "worse": {"10": 50}}


def write_csv(path, header, rows):
    with open(path, "w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        writer.writerows(rows)


def write_json(path, document):
    with open(path, "w", encoding="utf-8") as stream:
        json.dump(document, stream)


def make_run_dir(path, variants=("base", "better", "worse"), manifest_extra=None,
                 occupancy=True):
    """A run directory as the host writes it, for the variants of ACQUISITION with the values
    above; the manifest also names a variant "broken" whose every run failed."""
    os.makedirs(path)
    patches = {name: {} for name in variants if name != "base"}
    patches["broken"] = {}
    manifest = {"name": "synthetic-comparison", "steps": STEPS,
                "seeds": {"count": len(SEEDS), "root": 5},
                "evaluation": {"enabled": True, "every": EVERY, "horizon": 150},
                "run_base": "base" in variants, "variants": patches}
    manifest.update(manifest_extra or {})
    write_json(os.path.join(path, "manifest.resolved.json"), manifest)
    summary_variants = {"broken": {"runs": 0, "seeds": [], "events": {}}}
    evaluation, episodes, occupancy_rows = [], [], []
    for variant in variants:
        events = {
            "light_on": {"acquisition_step": {"per_seed": list(ACQUISITION[variant])}},
            "bell": {"acquisition_step": {"per_seed": [300] * len(SEEDS)}},
        }
        summary_variants[variant] = {"runs": len(SEEDS), "seeds": list(SEEDS), "events": events}
        for seed in SEEDS:
            # Newest first, so that only sorting by step finds the last 20 evaluations; the first
            # five all achieve light_on, which must not count.
            for index in reversed(range(25)):
                achieved = index < 5 or index - 5 < ACHIEVED[variant][seed]
                evaluation.append((variant, seed, EVERY * (index + 1), "light_on", 10,
                                   int(achieved)))
                evaluation.append((variant, seed, EVERY * (index + 1), "bell", 20, 1))
            first, second = LATE_RETURNS[variant][seed]
            # The first two episodes start before step 900, the second ending right on it: their
            # large returns must not count.
            episodes += [(variant, seed, 0, 0, 880, 50, 0.5), (variant, seed, 1, 880, 20, 50, 0.5),
                         (variant, seed, 2, 900, 40, first, 0.5),
                         (variant, seed, 3, 940, 60, second, 0.5)]
            for station, steps in STATIONS[variant].items():
                occupancy_rows.append((variant, seed, "station", station, steps))
            occupancy_rows += [(variant, seed, "light", "1", 20), (variant, seed, "light", "0", 30)]
    write_json(os.path.join(path, "summary.json"),
               {"name": "synthetic-comparison", "steps": STEPS,
                "acquisition": {"window": 10, "needed": 8}, "variants": summary_variants})
    write_csv(os.path.join(path, "evaluation.csv"),
              ("variant", "seed", "step", "event", "steps", "achieved"), evaluation)
    write_csv(os.path.join(path, "episodes.csv"),
              ("variant", "seed", "episode", "start_step", "steps", "return_ext", "return_int"),
              episodes)
    if occupancy:
        write_csv(os.path.join(path, "occupancy.csv"),
                  ("variant", "seed", "feature", "value", "steps"), occupancy_rows)


def run_compare(run_dir, *arguments):
    return subprocess.run([sys.executable, SCRIPT, run_dir, "--resamples", RESAMPLES, *arguments],
                          capture_output=True, text=True, check=False)


def read_json(path):
    with open(path, encoding="utf-8") as stream:
        return json.load(stream)


def group_of(report, key):
    return next(group for group in report["groups"] if group["id"] == key)


def metric_of(report, group, key):
    return next(item for item in group_of(report, group)["metrics"] if item["id"] == key)


def file_bytes(folder):
    """Every file below `folder` (relative path -> content)."""
    contents = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            with open(path, "rb") as stream:
                contents[os.path.relpath(path, folder)] = stream.read()
    return contents


def load_compare_module():
    spec = importlib.util.spec_from_file_location("imrl_compare", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class statistics_test(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.compare = load_compare_module()

    def iqm(self, values):
        return float(self.compare.interquartile_mean(values))

    def test_iqm_of_a_multiple_of_four_seeds_is_the_mean_of_the_middle_half(self):
        # Sorted: 0 1 | 2 3 4 7 | 50 100.
        self.assertEqual(self.iqm([4, 1, 100, 2, 3, 7, 0, 50]), 4.0)
        self.assertEqual(self.iqm([4, 1, 3, 2]), 2.5)

    def test_iqm_of_five_or_six_seeds_drops_one_on_each_side_as_trim_mean_does(self):
        # int(0.25 n) = 1 for n = 5, 6 and 7: sorted 1 | 3 7 10 | 100 gives 20/3, where a mean
        # weighting the edge seeds by the fraction of them inside the quartiles would give 6.7.
        self.assertAlmostEqual(self.iqm([10, 1, 3, 7, 100]), 20 / 3, places=12)
        self.assertEqual(self.iqm([5, 1, 100, 2, 4, 3]), 3.5)
        self.assertEqual(self.iqm([1, 2, 3, 4, 5, 6, 70]), 4.0)

    def test_iqm_of_fewer_than_four_seeds_is_their_mean(self):
        self.assertEqual(self.iqm([1, 2, 9]), 4.0)
        self.assertEqual(self.iqm([7]), 7.0)

    def test_iqm_and_its_interval_are_scipys_trim_mean_and_percentile_bootstrap(self):
        # The script computes them with numpy, which spares importing scipy.stats (about half a
        # second) and keeps comparison.json as it was; scipy gives the same numbers to rounding
        # (trim_mean sums the kept values in another order, bootstrap takes its percentiles its
        # own way).
        import scipy.stats
        for count in (4, 5, 7, 20):
            values = numpy.random.default_rng(count).normal(size=count) * 1000
            numpy.testing.assert_allclose(self.iqm(values), scipy.stats.trim_mean(values, 0.25),
                                          rtol=1e-12)
            ours = self.compare.iqm_interval(values, self.compare.random_stream(2021, "x"), 2000)
            theirs = scipy.stats.bootstrap(
                (values,), lambda x, axis=-1: self.compare.interquartile_mean(x),
                n_resamples=2000, method="percentile", vectorized=True,
                random_state=self.compare.random_stream(2021, "x")).confidence_interval
            numpy.testing.assert_allclose(ours, [theirs.low, theirs.high], rtol=1e-12)

    def test_iqm_works_along_the_last_axis(self):
        numpy.testing.assert_array_equal(
            self.compare.interquartile_mean([[1, 2, 3, 4], [40, 10, 30, 20]]), [2.5, 25.0])

    def test_probability_of_improvement_counts_every_pair_and_ties_half(self):
        x, y = [1, 2, 3], [2, 2, 0]
        # x > y: 1 beats 0; 2 ties twice (1) and beats 0; 3 beats all three: 6 of 9 pairs.
        self.assertAlmostEqual(float(self.compare.probability_of_improvement(x, y, "higher")),
                               2 / 3, places=12)
        # x < y: 1 beats both 2s; 2 ties twice: 3 of 9 pairs.
        self.assertAlmostEqual(float(self.compare.probability_of_improvement(x, y, "lower")),
                               1 / 3, places=12)
        self.assertEqual(float(self.compare.probability_of_improvement(x, x, "higher")), 0.5)
        self.assertEqual(float(self.compare.probability_of_improvement([5, 6], [1, 2], "higher")),
                         1.0)
        self.assertEqual(float(self.compare.probability_of_improvement([5, 6], [1, 2], "lower")),
                         0.0)

    def test_interval_holds_the_estimate_and_is_reproducible(self):
        values = [3, 5, 8, 9, 12, 15, 20, 26]
        point = self.iqm(values)
        first = self.compare.iqm_interval(values, self.compare.random_stream(7, "m", "v"), 2000)
        again = self.compare.iqm_interval(values, self.compare.random_stream(7, "m", "v"), 2000)
        other = self.compare.iqm_interval(values, self.compare.random_stream(7, "m", "w"), 2000)
        self.assertEqual(first, again)
        self.assertNotEqual(first, other)
        self.assertLess(first[0], point)
        self.assertGreater(first[1], point)
        self.assertGreaterEqual(first[0], min(values))
        self.assertLessEqual(first[1], max(values))

    def test_interval_of_equal_values_or_one_seed_is_that_value(self):
        rng = self.compare.random_stream(1, "m")
        self.assertEqual(self.compare.iqm_interval([4, 4, 4], rng, 100), [4.0, 4.0])
        self.assertEqual(self.compare.iqm_interval([9], rng, 100), [9.0, 9.0])

    def test_improvement_interval_holds_the_estimate_and_stays_in_zero_one(self):
        x, y = [3, 6, 7, 9, 12], [1, 4, 5, 8, 10]
        point = float(self.compare.probability_of_improvement(x, y, "higher"))
        self.assertAlmostEqual(point, 16 / 25, places=12)
        low, high = self.compare.improvement_interval(x, y, "higher",
                                                      self.compare.random_stream(3, "p"), 2000)
        self.assertTrue(0.0 <= low < point < high <= 1.0, (low, point, high))
        dominated = self.compare.improvement_interval([20, 30], y, "higher",
                                                      self.compare.random_stream(3, "p"), 500)
        self.assertEqual(dominated, [1.0, 1.0])


class metrics_test(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.temporary = tempfile.TemporaryDirectory()
        cls.run_dir = os.path.join(cls.temporary.name, "run")
        make_run_dir(cls.run_dir)
        cls.result = run_compare(cls.run_dir)
        cls.report = read_json(os.path.join(cls.run_dir, "comparison.json"))

    @classmethod
    def tearDownClass(cls):
        cls.temporary.cleanup()

    def entry(self, group, key, variant):
        return metric_of(self.report, group, key)["variants"][variant]

    def assert_entry(self, group, key, variant, values, iqm, censored=None, p_beats=None):
        entry = self.entry(group, key, variant)
        self.assertEqual(entry["seeds"], [str(seed) for seed in SEEDS])
        self.assertEqual(entry["n"], len(SEEDS))
        numpy.testing.assert_allclose(entry["values"], values, rtol=0, atol=1e-12)
        self.assertAlmostEqual(entry["iqm"], iqm, places=12)
        low, high = entry["ci"]
        self.assertLessEqual(low, entry["iqm"])
        self.assertGreaterEqual(high, entry["iqm"])
        if censored is not None:
            self.assertEqual(entry["censored"], censored)
        if p_beats is not None:
            self.assertAlmostEqual(entry["p_beats_baseline"], p_beats, places=12)
            p_low, p_high = entry["p_ci"]
            self.assertTrue(0.0 <= p_low <= p_beats <= p_high <= 1.0, entry["p_ci"])

    def test_succeeds(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertEqual(self.result.stderr, "")

    def test_variants_leave_out_those_without_a_successful_run(self):
        self.assertEqual(self.report["variants"], ["base", "better", "worse"])
        self.assertEqual(self.report["baseline"], "base")

    def test_groups_come_in_order(self):
        self.assertEqual([group["id"] for group in self.report["groups"]],
                         ["acquisition-step", "achievement-rate", "extrinsic-return",
                          "steps-between-rewards", "occupancy-station", "occupancy-light"])
        self.assertEqual([item["id"] for item in group_of(self.report, "acquisition-step")
                          ["metrics"]], list(EVENTS))

    def test_acquisition_counts_a_seed_that_never_acquires_as_the_run_length(self):
        # Sorted 200 400 600 800 1000: the IQM is (400 + 600 + 800) / 3.
        self.assert_entry("acquisition-step", "light_on", "base", [200, 400, 1000, 600, 800], 600,
                          censored=1)
        self.assertIsNone(self.entry("acquisition-step", "light_on", "base")["p_beats_baseline"])
        # Lower is better: 100 beats every seed of base.
        self.assert_entry("acquisition-step", "light_on", "better", [100] * 5, 100, censored=0,
                          p_beats=1.0)
        # 1000 beats no seed of base and ties with one: 5 halves of 25 pairs.
        self.assert_entry("acquisition-step", "light_on", "worse", [1000] * 5, 1000, censored=5,
                          p_beats=0.1)
        self.assert_entry("acquisition-step", "bell", "worse", [300] * 5, 300, p_beats=0.5)
        self.assertIn("(1,000 steps)", group_of(self.report, "acquisition-step")["definition"])

    def test_achievement_rate_takes_the_last_20_evaluations_by_step(self):
        self.assert_entry("achievement-rate", "light_on", "base", [0.2, 0.4, 0.6, 0.8, 1.0], 0.6)
        # Higher is better: 1.0 beats four seeds of base and ties with one.
        self.assert_entry("achievement-rate", "light_on", "better", [1.0] * 5, 1.0, p_beats=0.9)
        self.assert_entry("achievement-rate", "light_on", "worse", [0.0] * 5, 0.0, p_beats=0.0)
        self.assert_entry("achievement-rate", "bell", "base", [1.0] * 5, 1.0)

    def test_late_return_is_per_1000_steps_of_the_episodes_starting_in_the_last_tenth(self):
        # 100 late steps per seed: 1000 x (first + second) / 100.
        self.assert_entry("extrinsic-return", "late-return", "base", [20, 10, 10, -10, 20], 40 / 3)
        # 20 beats three seeds of base and ties with two.
        self.assert_entry("extrinsic-return", "late-return", "better", [20] * 5, 20, p_beats=0.8)
        self.assert_entry("extrinsic-return", "late-return", "worse", [0] * 5, 0, p_beats=0.2)

    def test_steps_between_rewards_divide_late_steps_by_rewarded_episodes(self):
        # Seeds with two, one, one, no and two rewarded late episodes; the fourth is censored.
        self.assert_entry("steps-between-rewards", "steps-between-rewards", "base",
                          [50, 100, 100, 100, 50], 250 / 3, censored=1)
        # Lower is better: 50 beats three seeds of base and ties with two.
        self.assert_entry("steps-between-rewards", "steps-between-rewards", "better", [50] * 5, 50,
                          censored=0, p_beats=0.8)
        # 100 beats none and ties with three.
        self.assert_entry("steps-between-rewards", "steps-between-rewards", "worse", [100] * 5,
                          100, censored=5, p_beats=0.3)

    def test_occupancy_gives_shares_per_value_in_numeric_order_without_a_direction(self):
        station = group_of(self.report, "occupancy-station")
        self.assertIsNone(station["better"])
        self.assertEqual([item["id"] for item in station["metrics"]], ["0", "2", "10"])
        self.assert_entry("occupancy-station", "0", "base", [0.25] * 5, 0.25)
        self.assert_entry("occupancy-station", "10", "base", [0.0] * 5, 0.0)
        self.assert_entry("occupancy-station", "10", "worse", [1.0] * 5, 1.0)
        self.assertNotIn("p_beats_baseline", self.entry("occupancy-station", "10", "worse"))
        self.assert_entry("occupancy-light", "1", "better", [0.4] * 5, 0.4)

    def test_the_report_states_the_definitions_and_the_numbers(self):
        with open(os.path.join(self.run_dir, "comparison.md"), encoding="utf-8") as stream:
            report = stream.read()
        self.assertTrue(report.startswith("# Comparison of the variants of synthetic-comparison\n"))
        for definition in (group["definition"] for group in self.report["groups"]):
            self.assertIn(definition, report)
        self.assertIn("trim_mean(values, 0.25)", report)
        self.assertIn("| variant | IQM [95% CI] | P(beats base) [95% CI] | seeds | never |", report)
        self.assertIn("| better | 100 [100, 100] | 1.00 [1.00, 1.00] | 5 | 0 |", report)
        self.assertIn("| **base** | 600 [", report)
        self.assertIn("| baseline | 5 | 1 |", report)
        self.assertIn("| worse | 0.000 [0.000, 0.000] | 0.00 [0.00, 0.00] | 5 |", report)
        # The shares have no direction, hence no column for it.
        self.assertIn("| variant | IQM [95% CI] | seeds |\n| --- | ---: | ---: |\n"
                      "| **base** | 0.250 [0.250, 0.250] | 5 |", report)
        self.assertIn("![Acquisition step](figures/compare-acquisition-step.png)", report)


class outputs_test(unittest.TestCase):
    def setUp(self):
        self.temporary = tempfile.TemporaryDirectory()
        self.run_dir = os.path.join(self.temporary.name, "run")

    def tearDown(self):
        self.temporary.cleanup()

    def expected_files(self, groups):
        return [os.path.join(self.run_dir, "figures", f"compare-{group}.{extension}")
                for group in groups for extension in ("png", "svg")] + \
            [os.path.join(self.run_dir, name) for name in ("comparison.json", "comparison.md")]

    def test_writes_the_report_and_one_figure_per_group_and_prints_their_paths(self):
        make_run_dir(self.run_dir)
        result = run_compare(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        expected = self.expected_files(["acquisition-step", "achievement-rate", "extrinsic-return",
                                        "steps-between-rewards", "occupancy-station",
                                        "occupancy-light"])
        self.assertEqual(result.stdout.splitlines(), expected)
        for path in expected:
            with self.subTest(path=path):
                if path.endswith(".png"):
                    with open(path, "rb") as stream:
                        self.assertEqual(stream.read(8), PNG_MAGIC)
                if path.endswith(".svg"):
                    root = element_tree.parse(path).getroot()
                    self.assertEqual(root.tag, f"{SVG_NAMESPACE}svg")
        names = os.listdir(self.run_dir) + os.listdir(os.path.join(self.run_dir, "figures"))
        self.assertEqual([name for name in names if name.startswith(".")], [])
        text = " ".join("".join(node.itertext()) for node in element_tree.parse(
            expected[1]).getroot().iter(f"{SVG_NAMESPACE}text"))
        for fragment in ("synthetic-comparison \u2014 Acquisition step", "lower is better",
                         "base (baseline)", "better", "worse", "light on", "bell",
                         "run length (never acquired)"):
            self.assertIn(fragment, text)

    def test_the_same_run_directory_gives_the_same_files_byte_for_byte(self):
        make_run_dir(self.run_dir)
        self.assertEqual(run_compare(self.run_dir).returncode, 0)
        first = file_bytes(self.run_dir)
        copy = os.path.join(self.temporary.name, "copy")
        shutil.copytree(self.run_dir, copy)
        shutil.rmtree(os.path.join(copy, "figures"))
        self.assertEqual(run_compare(copy).returncode, 0)
        self.assertEqual(file_bytes(copy), first)

    def test_the_bootstrap_seed_moves_the_intervals_but_not_the_estimates(self):
        make_run_dir(self.run_dir)
        self.assertEqual(run_compare(self.run_dir).returncode, 0)
        first = read_json(os.path.join(self.run_dir, "comparison.json"))
        self.assertEqual(run_compare(self.run_dir, "--bootstrap-seed", "99").returncode, 0)
        second = read_json(os.path.join(self.run_dir, "comparison.json"))
        first_base = metric_of(first, "acquisition-step", "light_on")["variants"]["base"]
        second_base = metric_of(second, "acquisition-step", "light_on")["variants"]["base"]
        self.assertEqual(first_base["iqm"], second_base["iqm"])
        self.assertNotEqual(first_base["ci"], second_base["ci"])
        self.assertEqual(second["method"]["bootstrap_seed"], 99)

    def test_without_occupancy_csv_the_shares_are_left_out(self):
        make_run_dir(self.run_dir, occupancy=False)
        # A figure left by an earlier comparison with shares goes; the other figures stay.
        figures = os.path.join(self.run_dir, "figures")
        os.makedirs(figures)
        for name in ("compare-occupancy-station.png", "compare-occupancy-station.svg",
                     "fig3-steps-to-event.png"):
            open(os.path.join(figures, name), "wb").close()
        result = run_compare(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        report = read_json(os.path.join(self.run_dir, "comparison.json"))
        self.assertEqual([group["id"] for group in report["groups"]],
                         ["acquisition-step", "achievement-rate", "extrinsic-return",
                          "steps-between-rewards"])
        self.assertEqual(sorted(os.listdir(figures)),
                         sorted([f"compare-{group}.{extension}" for group in
                                 ("acquisition-step", "achievement-rate", "extrinsic-return",
                                  "steps-between-rewards") for extension in ("png", "svg")]
                                + ["fig3-steps-to-event.png"]))

    def test_steps_between_rewards_are_left_out_when_no_variant_was_rewarded_late(self):
        make_run_dir(self.run_dir, variants=("worse",), occupancy=False)
        result = run_compare(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        report = read_json(os.path.join(self.run_dir, "comparison.json"))
        self.assertEqual([group["id"] for group in report["groups"]],
                         ["acquisition-step", "achievement-rate", "extrinsic-return"])
        # A lone variant is its own baseline: it beats nothing.
        self.assertEqual(report["baseline"], "worse")
        entry = metric_of(report, "acquisition-step", "light_on")["variants"]["worse"]
        self.assertIsNone(entry["p_beats_baseline"])

    def test_a_run_without_evaluations_or_extrinsic_reward_reports_only_what_it_measured(self):
        make_run_dir(self.run_dir)
        write_csv(os.path.join(self.run_dir, "evaluation.csv"),
                  ("variant", "seed", "step", "event", "steps", "achieved"), [])
        with open(os.path.join(self.run_dir, "episodes.csv"), encoding="utf-8") as stream:
            rows = list(csv.reader(stream))
        write_csv(os.path.join(self.run_dir, "episodes.csv"), rows[0],
                  [row[:5] + ["0", row[6]] for row in rows[1:]])
        result = run_compare(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        report = read_json(os.path.join(self.run_dir, "comparison.json"))
        self.assertEqual([group["id"] for group in report["groups"]],
                         ["occupancy-station", "occupancy-light"])

    def test_a_variant_without_values_for_a_metric_is_reported_as_such(self):
        make_run_dir(self.run_dir, occupancy=False)
        path = os.path.join(self.run_dir, "episodes.csv")
        with open(path, newline="", encoding="utf-8") as stream:
            rows = [row for row in csv.reader(stream) if row[0] != "base"]
        write_csv(path, rows[0], rows[1:])
        result = run_compare(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        report = read_json(os.path.join(self.run_dir, "comparison.json"))
        self.assertEqual(sorted(metric_of(report, "extrinsic-return", "late-return")["variants"]),
                         ["better", "worse"])
        with open(os.path.join(self.run_dir, "comparison.md"), encoding="utf-8") as stream:
            text = stream.read()
        self.assertIn("| base | no data |  | 0 |\n"
                      "| better | 20.00 [20.00, 20.00] | no data for base | 5 |\n"
                      "| worse | 0.00 [0.00, 0.00] | no data for base | 5 |", text)

    def test_the_baseline_is_the_option_else_the_manifests_else_base_else_the_first(self):
        make_run_dir(self.run_dir, manifest_extra={"baseline": "worse"})
        self.assertEqual(run_compare(self.run_dir).returncode, 0)
        report = read_json(os.path.join(self.run_dir, "comparison.json"))
        self.assertEqual(report["baseline"], "worse")
        # Against worse, better's acquisition of light_on (100 < 1000) wins every pair.
        entry = metric_of(report, "acquisition-step", "light_on")["variants"]["better"]
        self.assertEqual(entry["p_beats_baseline"], 1.0)
        self.assertIsNone(metric_of(report, "acquisition-step", "light_on")["variants"]["worse"]
                          ["p_beats_baseline"])
        self.assertEqual(run_compare(self.run_dir, "--baseline", "better").returncode, 0)
        self.assertEqual(read_json(os.path.join(self.run_dir, "comparison.json"))["baseline"],
                         "better")
        without_base = os.path.join(self.temporary.name, "without-base")
        make_run_dir(without_base, variants=("worse", "better"))
        self.assertEqual(run_compare(without_base).returncode, 0)
        report = read_json(os.path.join(without_base, "comparison.json"))
        # The host's order: base (not run here), then the variants by name.
        self.assertEqual(report["variants"], ["better", "worse"])
        self.assertEqual(report["baseline"], "better")


class option_use_test(unittest.TestCase):
    """The option-use group, from learner.csv and learner_options.csv: the last report of each run
    counts; a variant whose learner has no options (empty cells) has no value."""

    @classmethod
    def setUpClass(cls):
        cls.temporary = tempfile.TemporaryDirectory()
        cls.run_dir = os.path.join(cls.temporary.name, "run")
        make_run_dir(cls.run_dir)
        scalars, options = [], []
        for seed in SEEDS:
            # An earlier report, whose counts must not count.
            scalars.append(("base", seed, 500, 100, 9, 500))
            options.append(("base", seed, 500, "light_on", 90, 90))
            # The last: base chose light_on on (seed + 1) of 100 decisions and ran inside it
            # 10 x (seed + 1) of 1000 steps; "better" formed the bell's option only, never used.
            scalars.append(("base", seed, STEPS, 100, 40, STEPS))
            options.append(("base", seed, STEPS, "light_on", seed + 1, 10 * (seed + 1)))
            scalars.append(("better", seed, STEPS, 400, 40, STEPS))
            options.append(("better", seed, STEPS, "bell", 0, 0))
            scalars.append(("worse", seed, STEPS, "", "", ""))
        write_csv(os.path.join(cls.run_dir, "learner.csv"),
                  ("variant", "seed", "step", "decisions", "episodes", "steps"), scalars)
        write_csv(os.path.join(cls.run_dir, "learner_options.csv"),
                  ("variant", "seed", "step", "event", "invocations", "steps_executed"), options)
        cls.result = run_compare(cls.run_dir)
        cls.report = read_json(os.path.join(cls.run_dir, "comparison.json"))

    @classmethod
    def tearDownClass(cls):
        cls.temporary.cleanup()

    def values(self, key, variant):
        return metric_of(self.report, "option-use", key)["variants"][variant]["values"]

    def test_shares_of_decisions_and_steps_come_from_the_last_report(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        numpy.testing.assert_allclose(self.values("light_on-chosen", "base"),
                                      [0.01, 0.02, 0.03, 0.04, 0.05], rtol=0, atol=1e-12)
        numpy.testing.assert_allclose(self.values("light_on-inside", "base"),
                                      [0.01, 0.02, 0.03, 0.04, 0.05], rtol=0, atol=1e-12)

    def test_an_option_not_formed_counts_zero_and_a_learner_without_options_has_no_value(self):
        self.assertEqual(self.values("light_on-chosen", "better"), [0.0] * len(SEEDS))
        self.assertEqual(self.values("bell-inside", "base"), [0.0] * len(SEEDS))
        self.assertNotIn("worse", metric_of(self.report, "option-use", "bell-chosen")["variants"])

    def test_the_group_has_no_direction_and_a_figure(self):
        group = group_of(self.report, "option-use")
        self.assertIsNone(group["better"])
        self.assertTrue(os.path.exists(os.path.join(self.run_dir, "figures",
                                                    "compare-option-use.svg")))


class errors_test(unittest.TestCase):
    def setUp(self):
        self.temporary = tempfile.TemporaryDirectory()
        self.run_dir = os.path.join(self.temporary.name, "run")
        make_run_dir(self.run_dir)

    def tearDown(self):
        self.temporary.cleanup()

    def assert_fails_with(self, fragments, *arguments, run_dir=None):
        result = run_compare(run_dir or self.run_dir, *arguments)
        self.assertEqual(result.returncode, 2)
        self.assertEqual(result.stdout, "")
        lines = result.stderr.splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertTrue(lines[0].startswith("imrl_compare: "), lines[0])
        for fragment in fragments:
            self.assertIn(fragment, lines[0])
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "comparison.md")))
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "figures")))

    def test_each_missing_input_file_is_named(self):
        for name in ("manifest.resolved.json", "summary.json", "evaluation.csv", "episodes.csv"):
            with self.subTest(name=name):
                path = os.path.join(self.run_dir, name)
                os.rename(path, path + ".away")
                self.assert_fails_with([f"missing {path}"])
                os.rename(path + ".away", path)

    def test_missing_run_directory_is_named(self):
        absent = os.path.join(self.temporary.name, "absent")
        self.assert_fails_with([f"missing run directory {absent}"], run_dir=absent)

    def test_occupancy_without_its_columns_is_named(self):
        path = os.path.join(self.run_dir, "occupancy.csv")
        write_csv(path, ("variant", "seed", "feature", "steps"), [("base", 0, "station", 3)])
        self.assert_fails_with([path, "missing column(s) value"])

    def test_a_baseline_that_did_not_run_is_refused(self):
        self.assert_fails_with(["--baseline names 'nope'", "variants: base, better, worse"],
                               "--baseline", "nope")
        self.assert_fails_with(["names 'broken'"], "--baseline", "broken")

    def test_a_file_in_the_figures_place_is_named(self):
        figures = os.path.join(self.run_dir, "figures")
        with open(figures, "w", encoding="utf-8"):
            pass
        result = run_compare(self.run_dir)
        self.assertEqual((result.returncode, result.stdout), (2, ""), result.stderr)
        self.assertEqual(result.stderr,
                         f"imrl_compare: cannot write into {figures}: it is not a folder\n")

    def test_a_figures_folder_that_takes_no_file_names_the_figure_and_the_reason(self):
        # The tests run as root, whom neither a mode nor a read-only folder stops; the immutable
        # attribute (chattr +i) does, where the file system has it.
        figures = os.path.join(self.run_dir, "figures")
        os.mkdir(figures)
        if subprocess.run(["chattr", "+i", figures], capture_output=True, check=False).returncode:
            self.skipTest(f"chattr +i is not available on {figures}")
        try:
            result = run_compare(self.run_dir)
        finally:
            subprocess.run(["chattr", "-i", figures], check=False)
        self.assertEqual((result.returncode, result.stdout), (2, ""), result.stderr)
        self.assertRegex(result.stderr, f"^imrl_compare: cannot write {re.escape(figures)}"
                         "/compare-[a-z-]+\\.png: Operation not permitted\n$")
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "comparison.md")))

    def test_acquisitions_that_do_not_match_the_seeds_are_refused(self):
        path = os.path.join(self.run_dir, "summary.json")
        summary = read_json(path)
        summary["variants"]["base"]["events"]["bell"]["acquisition_step"]["per_seed"] = [1, 2]
        write_json(path, summary)
        self.assert_fails_with([path, "variant base, event bell"])


class phases_test(unittest.TestCase):
    """A development in phases, run by the host: play, then a bell task, against a variant that
    meets the bell task from scratch."""

    @classmethod
    def setUpClass(cls):
        cls.temporary = tempfile.TemporaryDirectory()
        cls.run_dir = os.path.join(cls.temporary.name, "run")
        ran = subprocess.run([HOST, "run", os.path.join(DATA, "play-then-bell.json"), "--no-plot",
                              "--out", cls.run_dir], capture_output=True, text=True, check=False)
        assert ran.returncode == 0, ran.stdout + ran.stderr
        cls.summary = read_json(os.path.join(cls.run_dir, "summary.json"))

    @classmethod
    def tearDownClass(cls):
        cls.temporary.cleanup()

    def compare(self, *arguments):
        result = run_compare(self.run_dir, *arguments)
        self.assertEqual(result.returncode, 0, result.stderr)
        return read_json(os.path.join(self.run_dir, "comparison.json"))

    def test_each_phase_has_its_groups_in_the_manifests_order_over_the_variants_that_have_it(self):
        report = self.compare()
        ids = [group["id"] for group in report["groups"]]
        self.assertEqual([key for key in ids if key.startswith("phase-bell")],
                         ["phase-bell-acquisition-step", "phase-bell-first-reward", "phase-bell-late-reward"])
        self.assertLess(ids.index("phase-play-acquisition-step"), ids.index("phase-bell-acquisition-step"))
        self.assertEqual(group_of(report, "phase-play-acquisition-step")["baseline"], "base")
        bell = group_of(report, "phase-bell-first-reward")
        self.assertEqual(bell["baseline"], "base")
        self.assertEqual(sorted(bell["metrics"][0]["variants"]), ["base", "scratch"])
        self.assertEqual(sorted(metric_of(report, "phase-play-acquisition-step", "bell")["variants"]), ["base"])

    def test_the_phase_metrics_are_summary_jsons_per_seed_values(self):
        report = self.compare()
        for variant in ("base", "scratch"):
            extrinsic = self.summary["variants"][variant]["phases"]["bell"]["extrinsic"]
            first = metric_of(report, "phase-bell-first-reward", "first-reward")["variants"][variant]
            self.assertEqual(first["values"], [1000.0 if step is None else float(step)
                                               for step in extrinsic["first_reward_step"]["per_seed"]])
            self.assertEqual(first["censored"], extrinsic["first_reward_step"]["per_seed"].count(None))
            late = metric_of(report, "phase-bell-late-reward", "late-reward")["variants"][variant]
            self.assertEqual(late["values"], extrinsic["late_reward_per_1000_steps"]["per_seed"])
            acquired = metric_of(report, "phase-bell-acquisition-step", "bell")["variants"][variant]
            per_seed = self.summary["variants"][variant]["phases"]["bell"]["events"]["bell"]["acquisition_step"]["per_seed"]
            self.assertEqual(acquired["values"], [1000.0 if step is None else float(step) for step in per_seed])
        scratch = metric_of(report, "phase-bell-first-reward", "first-reward")["variants"]["scratch"]
        base = metric_of(report, "phase-bell-first-reward", "first-reward")["variants"]["base"]
        pairs = [(x, y) for x in scratch["values"] for y in base["values"]]
        self.assertAlmostEqual(scratch["p_beats_baseline"],
                               sum((x < y) + 0.5 * (x == y) for x, y in pairs) / len(pairs), places=12)

    def test_a_phase_the_baseline_lacks_is_measured_against_the_first_variant_that_has_it(self):
        report = self.compare("--baseline", "scratch")
        self.assertEqual(report["baseline"], "scratch")
        self.assertEqual(group_of(report, "phase-bell-late-reward")["baseline"], "scratch")
        self.assertEqual(group_of(report, "phase-play-acquisition-step")["baseline"], "base")
        with open(os.path.join(self.run_dir, "comparison.md"), encoding="utf-8") as stream:
            self.assertIn("## Phase play: acquisition step", stream.read())


class host_test(unittest.TestCase):
    def setUp(self):
        self.temporary = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.temporary.cleanup()

    def host(self, *arguments):
        return subprocess.run([HOST, *arguments], capture_output=True, text=True, check=False)

    def test_compare_writes_the_comparison_against_the_chosen_baseline(self):
        run_dir = os.path.join(self.temporary.name, "run")
        make_run_dir(run_dir)
        result = self.host("compare", run_dir, "--baseline", "better")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn(os.path.join(run_dir, "comparison.md"), result.stdout.splitlines())
        self.assertEqual(read_json(os.path.join(run_dir, "comparison.json"))["baseline"], "better")

    def test_compare_passes_on_the_scripts_one_line_message_and_status(self):
        run_dir = os.path.join(self.temporary.name, "run")
        make_run_dir(run_dir)
        result = self.host("compare", run_dir, "--baseline", "it's not there")
        self.assertEqual(result.returncode, 2)
        lines = result.stderr.splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertIn("imrl_compare: --baseline names 'it's not there'", lines[0])

    def test_compare_refuses_a_missing_directory(self):
        result = self.host("compare", os.path.join(self.temporary.name, "absent"))
        self.assertNotEqual(result.returncode, 0)
        self.assertFalse(os.path.exists(os.path.join(self.temporary.name, "absent")))

    def run_manifest(self, name, *arguments):
        out = os.path.join(self.temporary.name, name)
        result = self.host("run", os.path.join(DATA, "two-variants.json"), "--jobs", "2",
                           "--out", out, *arguments)
        self.assertEqual(result.returncode, 0, result.stderr)
        return out, result

    def test_run_compares_the_variants_after_the_figures(self):
        out, result = self.run_manifest("both")
        self.assertIn(os.path.join(out, "comparison.md"), result.stdout.splitlines())
        report = read_json(os.path.join(out, "comparison.json"))
        self.assertEqual(report["variants"], ["base", "extrinsic-only"])
        self.assertEqual(report["baseline"], "base")
        self.assertTrue(os.path.exists(os.path.join(out, "figures",
                                                    "compare-acquisition-step.svg")))
        self.assertTrue(os.path.exists(os.path.join(out, "figures",
                                                    "fig3-steps-to-event-base.svg")))

    def test_run_with_no_plot_neither_draws_nor_compares(self):
        out, _ = self.run_manifest("no-plot", "--no-plot")
        self.assertTrue(os.path.exists(os.path.join(out, "summary.json")))
        self.assertFalse(os.path.exists(os.path.join(out, "comparison.md")))
        self.assertFalse(os.path.exists(os.path.join(out, "figures")))

    def test_run_of_one_variant_draws_but_does_not_compare(self):
        out, _ = self.run_manifest("one", "--set", "/variants={}")
        self.assertTrue(os.path.exists(os.path.join(out, "figures", "fig3-steps-to-event.svg")))
        self.assertFalse(os.path.exists(os.path.join(out, "comparison.md")))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(f"usage: {sys.argv[0]} IMRL_COMPARE_PY IMRL_HOST [unittest arguments]")
    SCRIPT = os.path.abspath(sys.argv[1])
    HOST = os.path.abspath(sys.argv[2])
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
