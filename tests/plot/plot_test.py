"""Tests of imrl_plot.py on synthetic run directories.

Usage: plot_test.py IMRL_PLOT_PY [unittest arguments, e.g. a test class name]
"""

import contextlib
import csv
import gzip
import importlib.util
import io
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as element_tree

try:
    # imrl_plot.py needs both: say so here rather than in a traceback from a subprocess.
    importlib.import_module("matplotlib")
    import numpy
except ImportError as missing:
    sys.exit(f"the plot tests need matplotlib and numpy for {sys.executable}: {missing} "
             "(on Debian: apt-get install python3-matplotlib python3-numpy)")

SCRIPT = None  # the imrl_plot.py under test, from the command line
EVENTS = ("light_on", "light_off", "door_open", "door_close", "bell")
STEPS = 2000
EVERY = 250
FIGURE_STEMS = ("fig2-intrinsic-first5000", "fig2-intrinsic", "fig3-steps-to-event")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SVG_NAMESPACE = "{http://www.w3.org/2000/svg}"


def write_csv(path, header, rows):
    with open(path, "w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        writer.writerows(rows)


def make_run_dir(path, variants, seeds_entry, seed_indices, variant_patches=None):
    """A run directory as the host writes it: every variant and seed (rows in the order of
    `seed_indices`) has an evaluation every EVERY steps for each of EVENTS, and occurrences of
    each event whose intrinsic reward halves each time."""
    os.makedirs(path)
    patches = variant_patches or {}
    manifest = {
        "name": "synthetic-run", "steps": STEPS, "seeds": seeds_entry,
        "evaluation": {"enabled": True, "every": EVERY, "horizon": 150, "policy": "behavior",
                       "epsilon": 0.0},
        "environment": {"plugin": "imrl/playworld-v1", "params": {}},
        "variants": patches,
    }
    with open(os.path.join(path, "manifest.resolved.json"), "w", encoding="utf-8") as stream:
        json.dump(manifest, stream)
    evaluation, intrinsic = [], []
    for variant in variants:
        horizon = patches.get(variant, {}).get("evaluation", {}).get("horizon", 150)
        for seed in seed_indices:
            for step in range(EVERY, STEPS + 1, EVERY):
                for index, event in enumerate(EVENTS):
                    steps = horizon - step // 20 + 10 * index + seed
                    achieved = steps < horizon
                    evaluation.append((variant, seed, step, event, min(steps, horizon),
                                       int(achieved)))
            occurrences = []
            for index, event in enumerate(EVENTS):
                for count, step in enumerate(range(40 + 100 * index + 7 * seed, STEPS, 150)):
                    occurrences.append((step, event, 0.5 ** count))
            for step, event, reward in sorted(occurrences):
                intrinsic.append((variant, seed, step, event, reward, "salient_novelty"))
    write_csv(os.path.join(path, "evaluation.csv"),
              ("variant", "seed", "step", "event", "steps", "achieved"), evaluation)
    # The host may add columns after the documented ones; the script must ignore them.
    write_csv(os.path.join(path, "intrinsic.csv"),
              ("variant", "seed", "step", "event", "reward", "signal"), intrinsic)
    write_csv(os.path.join(path, "episodes.csv"),
              ("variant", "seed", "episode", "start_step", "steps", "return_ext", "return_int"), [])


def run_plot(*arguments):
    return subprocess.run([sys.executable, SCRIPT, *arguments], capture_output=True, text=True,
                          check=False)


def svg_texts(path):
    root = element_tree.parse(path).getroot()
    return " ".join("".join(node.itertext()) for node in root.iter(f"{SVG_NAMESPACE}text"))


def png_size(path):
    with open(path, "rb") as stream:
        head = stream.read(24)
    # The IHDR chunk comes first: width and height are big-endian at bytes 16 and 20.
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


class figures_test(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.temporary = tempfile.TemporaryDirectory()
        cls.single = os.path.join(cls.temporary.name, "single")
        # The rows come in another order than the manifest's list, whose first seed is drawn.
        make_run_dir(cls.single, ["base"], {"root": 11, "list": [9, 4]}, [4, 9])
        cls.single_result = run_plot(cls.single)
        cls.double = os.path.join(cls.temporary.name, "double")
        cls.double_out = os.path.join(cls.temporary.name, "double-figures")
        make_run_dir(cls.double, ["base", "short"], {"count": 2, "root": 11}, [0, 1],
                     {"short": {"evaluation": {"horizon": 100}}})
        cls.double_result = run_plot(cls.double, "--out", cls.double_out)

    @classmethod
    def tearDownClass(cls):
        cls.temporary.cleanup()

    def expected(self, folder, suffix=""):
        return sorted(os.path.join(folder, f"{stem}{suffix}.{extension}")
                      for stem in FIGURE_STEMS for extension in ("png", "svg"))

    def all_written(self):
        return (self.expected(os.path.join(self.single, "figures"))
                + self.expected(self.double_out, "-base")
                + self.expected(self.double_out, "-short"))

    def test_one_variant_writes_the_three_figures_into_figures(self):
        self.assertEqual(self.single_result.returncode, 0, self.single_result.stderr)
        folder = os.path.join(self.single, "figures")
        self.assertEqual(sorted(os.path.join(folder, name) for name in os.listdir(folder)),
                         self.expected(folder))
        self.assertEqual(sorted(self.single_result.stdout.splitlines()), self.expected(folder))

    def test_several_variants_write_one_set_each_named_by_variant(self):
        self.assertEqual(self.double_result.returncode, 0, self.double_result.stderr)
        expected = sorted(self.expected(self.double_out, "-base")
                          + self.expected(self.double_out, "-short"))
        self.assertEqual(sorted(os.path.join(self.double_out, name)
                                for name in os.listdir(self.double_out)), expected)
        self.assertEqual(sorted(self.double_result.stdout.splitlines()), expected)
        self.assertFalse(os.path.exists(os.path.join(self.double, "figures")))

    def test_pngs_are_150_dpi_images_with_content(self):
        for path in (name for name in self.all_written() if name.endswith(".png")):
            with self.subTest(path=path):
                with open(path, "rb") as stream:
                    self.assertEqual(stream.read(8), PNG_MAGIC)
                self.assertGreater(os.path.getsize(path), 20000)
                self.assertEqual(png_size(path), (1350, 720))  # 9 x 4.8 inches at 150 dpi

    def test_svgs_are_well_formed_svg(self):
        for path in (name for name in self.all_written() if name.endswith(".svg")):
            with self.subTest(path=path):
                with open(path, encoding="utf-8") as stream:
                    self.assertIn("<svg", stream.read())
                self.assertEqual(element_tree.parse(path).getroot().tag, f"{SVG_NAMESPACE}svg")

    def test_titles_name_the_run_variant_and_seeds(self):
        folder = os.path.join(self.single, "figures")
        steps_text = svg_texts(os.path.join(folder, "fig3-steps-to-event.svg"))
        self.assertIn("synthetic-run \u2014 base", steps_text)
        self.assertIn("n = 2 seeds", steps_text)
        self.assertIn("training steps", steps_text)
        self.assertIn("steps to event", steps_text)
        intrinsic_text = svg_texts(os.path.join(folder, "fig2-intrinsic.svg"))
        self.assertIn("seed 9 shown of n = 2 seeds", intrinsic_text)
        self.assertIn("median of 2 seeds", intrinsic_text)
        self.assertIn("intrinsic reward", intrinsic_text)

    def test_legends_list_every_event_in_catalogue_order(self):
        folder = os.path.join(self.single, "figures")
        for stem in FIGURE_STEMS:
            with self.subTest(stem=stem):
                text = svg_texts(os.path.join(folder, f"{stem}.svg"))
                positions = [text.find(event.replace("_", " ")) for event in EVENTS]
                self.assertNotIn(-1, positions)
                self.assertEqual(positions, sorted(positions))

    def test_each_variant_uses_its_own_horizon(self):
        self.assertIn("horizon 150 steps",
                      svg_texts(os.path.join(self.double_out, "fig3-steps-to-event-base.svg")))
        self.assertIn("horizon 100 steps",
                      svg_texts(os.path.join(self.double_out, "fig3-steps-to-event-short.svg")))

    def test_no_temporary_file_is_left(self):
        for folder in (os.path.join(self.single, "figures"), self.double_out):
            self.assertEqual([name for name in os.listdir(folder) if name.startswith(".")], [])

    def test_csvs_without_rows_give_figures_that_say_no_data(self):
        run_dir = os.path.join(self.temporary.name, "empty")
        make_run_dir(run_dir, [], {"count": 2, "root": 11}, [])
        # evaluation.csv keeps its header only; intrinsic.csv has not even that.
        open(os.path.join(run_dir, "intrinsic.csv"), "w", encoding="utf-8").close()
        result = run_plot(run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        folder = os.path.join(run_dir, "figures")
        self.assertEqual(sorted(result.stdout.splitlines()), self.expected(folder))
        for stem in FIGURE_STEMS:
            with self.subTest(stem=stem):
                self.assertIn("no data", svg_texts(os.path.join(folder, f"{stem}.svg")))
                with open(os.path.join(folder, f"{stem}.png"), "rb") as stream:
                    self.assertEqual(stream.read(8), PNG_MAGIC)


class one_run_case(unittest.TestCase):
    """A test with a fresh run directory of one variant and one seed, self.run_dir."""

    def setUp(self):
        self.temporary = tempfile.TemporaryDirectory()
        self.run_dir = os.path.join(self.temporary.name, "run")
        make_run_dir(self.run_dir, ["base"], {"count": 1, "root": 3}, [0])

    def tearDown(self):
        self.temporary.cleanup()


class errors_test(one_run_case):
    def assert_fails_with(self, fragments):
        result = run_plot(self.run_dir)
        self.assertEqual(result.returncode, 1)
        self.assertEqual(result.stdout, "")
        lines = result.stderr.splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertTrue(lines[0].startswith("imrl_plot: "), lines[0])
        for fragment in fragments:
            self.assertIn(fragment, lines[0])
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "figures")))

    def test_missing_evaluation_csv_is_named(self):
        path = os.path.join(self.run_dir, "evaluation.csv")
        os.remove(path)
        self.assert_fails_with([f"missing {path}"])

    def test_missing_intrinsic_csv_is_named(self):
        os.remove(os.path.join(self.run_dir, "intrinsic.csv"))
        self.assert_fails_with([f"missing {os.path.join(self.run_dir, 'intrinsic.csv.gz')}"])

    def test_missing_manifest_is_named(self):
        path = os.path.join(self.run_dir, "manifest.resolved.json")
        os.remove(path)
        self.assert_fails_with([f"missing {path}"])

    def test_missing_column_is_named(self):
        path = os.path.join(self.run_dir, "intrinsic.csv")
        write_csv(path, ("variant", "seed", "step", "event"), [("base", 0, 5, "bell")])
        self.assert_fails_with([path, "missing column(s) reward"])

    def test_value_that_is_not_a_number_names_file_and_line(self):
        path = os.path.join(self.run_dir, "evaluation.csv")
        write_csv(path, ("variant", "seed", "step", "event", "steps", "achieved"),
                  [("base", 0, 250, "bell", 12, 1), ("base", 0, 500, "bell", "twelve", 1)])
        self.assert_fails_with([f"{path}:3:", "steps is 'twelve'"])


class output_errors_test(one_run_case):
    """A figure that cannot be written is named, with the system's reason, and the script exits
    with the host's status for bad input (2), so that the host does not guess at a missing library."""

    def setUp(self):
        super().setUp()
        self.immutable = []

    def tearDown(self):
        # The temporary folder can be removed only once its folders take changes again.
        for folder in self.immutable:
            subprocess.run(["chattr", "-i", folder], check=False)
        super().tearDown()

    def make_immutable(self, folder):
        """Makes `folder` take no new file, for root too: the tests run as root, whom neither a
        mode nor a read-only folder stops, while the immutable attribute (chattr +i) does. Skips
        the test where the file system has no such attribute (tmpfs, overlayfs)."""
        os.makedirs(folder, exist_ok=True)
        if subprocess.run(["chattr", "+i", folder], capture_output=True, check=False).returncode:
            self.skipTest(f"chattr +i is not available on {folder}")
        self.immutable.append(folder)

    def assert_fails_with(self, pattern):
        result = run_plot(self.run_dir)
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertEqual(result.stdout, "")
        self.assertRegex(result.stderr, f"^imrl_plot: {pattern}\n$")

    def test_a_figures_folder_that_takes_no_file_names_the_figure_and_the_reason(self):
        figures = os.path.join(self.run_dir, "figures")
        self.make_immutable(figures)
        self.assert_fails_with(f"cannot write {re.escape(figures)}/fig[0-9]-[a-z0-9-]+\\.png: "
                               "Operation not permitted")
        self.assertEqual(os.listdir(figures), [])

    def test_a_file_in_the_figures_place_is_named(self):
        figures = os.path.join(self.run_dir, "figures")
        with open(figures, "w", encoding="utf-8"):
            pass
        self.assert_fails_with(f"cannot write into {re.escape(figures)}: it is not a folder")

    def test_a_run_directory_that_takes_no_folder_names_the_figures_folder(self):
        self.make_immutable(self.run_dir)
        figures = os.path.join(self.run_dir, "figures")
        self.assert_fails_with(f"cannot make the folder {re.escape(figures)}: Operation not permitted")


class start_on_stdin_test(one_run_case):
    """The form in which imrl run starts the script while the runs run."""

    def start(self, text):
        return subprocess.run([sys.executable, SCRIPT, self.run_dir, "--start-on-stdin"], input=text,
                              capture_output=True, text=True, check=False)

    def test_an_input_that_ends_unread_ends_it_quietly_without_figures(self):
        result = self.start("")
        self.assertEqual((result.returncode, result.stdout, result.stderr), (0, "", ""))
        self.assertFalse(os.path.exists(os.path.join(self.run_dir, "figures")))

    def test_a_line_lets_it_draw(self):
        result = self.start("begin\n")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(sorted(result.stdout.splitlines()),
                         sorted(os.path.join(self.run_dir, "figures", f"{stem}.{extension}")
                                for stem in FIGURE_STEMS for extension in ("png", "svg")))


class host_data_test(unittest.TestCase):
    """intrinsic_bins.json, as the host writes it, against intrinsic.csv.gz: the numbers Figure 2
    plots are the same from either. Needs IMRL_HOST, the imrl program."""

    @classmethod
    def setUpClass(cls):
        cls.plot = load_plot_module()
        cls.temporary = tempfile.TemporaryDirectory()
        cls.run_dir = os.path.join(cls.temporary.name, "run")
        manifest = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "two-variants.json")
        done = subprocess.run([os.environ["IMRL_HOST"], "run", manifest, "--out", cls.run_dir, "--no-plot"],
                              capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise AssertionError(f"imrl run failed:\n{done.stdout}{done.stderr}")
        cls.bins = cls.plot.intrinsic_bins.read(cls.run_dir)
        cls.rows = cls.plot.read_intrinsic(cls.run_dir)

    @classmethod
    def tearDownClass(cls):
        cls.temporary.cleanup()

    def test_variants_events_seeds_and_last_steps_are_the_rows(self):
        self.assertEqual(self.bins.variants, ["base", "slow-tau"])
        self.assertEqual(self.bins.variants, self.rows.variants)
        self.assertEqual(self.bins.events, self.rows.events)
        for variant in self.bins.variants:
            self.assertEqual(self.bins.seeds(variant), ["2", "0", "1"])
            self.assertEqual(self.bins.seeds(variant), self.rows.seeds(variant))
            self.assertEqual(self.bins.last_step(variant), self.rows.last_step(variant))

    def test_figure_2s_points_and_medians_are_those_of_the_rows(self):
        checked = 0
        for variant in self.bins.variants:
            seeds = self.bins.seeds(variant)
            # The close-up's bins are the file's own; the whole run's 60,100 steps take bins of 500,
            # two of the file's each, and a last bin of 100 steps.
            for last_step, bin_width in ((5000, 250), (60100, 500)):
                self.assertEqual(self.plot.figure2_bin(250.0, last_step), bin_width)
                self.assertTrue(self.bins.covers(variant, seeds[0], last_step, bin_width))
                self.assertEqual(self.bins.any_within(variant, last_step),
                                 self.rows.any_within(variant, last_step))
                for event in self.bins.events:
                    with self.subTest(variant=variant, last_step=last_step, event=event):
                        numpy.testing.assert_array_equal(
                            self.bins.shown(variant, seeds[0], event, last_step),
                            self.rows.shown(variant, seeds[0], event, last_step))
                        ours = self.bins.means(variant, event, seeds, last_step, bin_width)
                        theirs = self.rows.means(variant, event, seeds, last_step, bin_width)
                        self.assertEqual(ours is None, theirs is None)
                        if ours is None:
                            continue
                        self.assertEqual(ours.shape, theirs.shape)
                        if bin_width == 250:  # the same sums in the same order: the same bits
                            numpy.testing.assert_array_equal(ours, theirs)
                        else:  # sums of sums: the same to rounding
                            numpy.testing.assert_allclose(ours, theirs, rtol=1e-12)
                        checked += 1
        self.assertGreater(checked, 10)

    def test_the_figures_read_the_bins_and_not_the_rows(self):
        def unread(run_dir):
            raise AssertionError("intrinsic.csv.gz was read")
        read_intrinsic, self.plot.read_intrinsic = self.plot.read_intrinsic, unread
        try:
            with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(io.StringIO()):
                self.plot.plot_run(self.run_dir, out, 250.0)
                self.assertIn("fig2-intrinsic-base.svg", os.listdir(out))
        finally:
            self.plot.read_intrinsic = read_intrinsic

    def test_figure_2_drawn_from_the_bins_is_the_one_drawn_from_the_rows(self):
        # The close-ups' bins are the file's own: the same numbers, so the same SVG, byte for byte.
        bins = os.path.join(self.temporary.name, "from-bins")
        rows = os.path.join(self.temporary.name, "from-rows")
        read = self.plot.intrinsic_bins.read
        with contextlib.redirect_stdout(io.StringIO()):
            self.plot.plot_run(self.run_dir, bins, 250.0)
            self.plot.intrinsic_bins.read = staticmethod(lambda run_dir: None)
            try:
                self.plot.plot_run(self.run_dir, rows, 250.0)
            finally:
                self.plot.intrinsic_bins.read = read
        for variant in ("base", "slow-tau"):
            name = f"fig2-intrinsic-first5000-{variant}.svg"
            with open(os.path.join(bins, name), "rb") as ours, open(os.path.join(rows, name), "rb") as theirs:
                self.assertEqual(ours.read(), theirs.read(), name)

    def test_bins_that_are_not_whole_numbers_of_the_files_are_drawn_from_the_rows(self):
        self.assertFalse(self.bins.covers("base", "2", 5000, 100))
        read = []
        read_intrinsic = self.plot.read_intrinsic
        self.plot.read_intrinsic = lambda run_dir: read.append(run_dir) or read_intrinsic(run_dir)
        try:
            with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(io.StringIO()):
                self.plot.plot_run(self.run_dir, out, 100.0)
        finally:
            self.plot.read_intrinsic = read_intrinsic
        self.assertEqual(read, [self.run_dir])


def load_plot_module():
    # Its figure 4 comes from the module beside it.
    if os.path.dirname(SCRIPT) not in sys.path:
        sys.path.insert(0, os.path.dirname(SCRIPT))
    spec = importlib.util.spec_from_file_location("imrl_plot", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    # Under its own name, as imrl_option_use imports it and the drawing processes find it.
    sys.modules["imrl_plot"] = module
    spec.loader.exec_module(module)
    return module


class internals_test(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.plot = load_plot_module()
        cls.results = importlib.import_module("imrl_results")

    def test_binned_median_takes_each_seeds_bin_mean_then_the_median_over_seeds(self):
        # Bins of 250 up to step 1000: seed a has means 0.75 (steps 10, 20) and 0.2 (260); seed b
        # has 0.8 (30), 0.4 (270), 0.1 (600) and 0.3 (1000: the last step belongs to the last
        # bin). Medians: (0.75 + 0.8) / 2, (0.2 + 0.4) / 2, then b's 0.1 and 0.3 alone.
        seed_a = (numpy.array([10.0, 20.0, 260.0]), numpy.array([1.0, 0.5, 0.2]))
        seed_b = (numpy.array([30.0, 270.0, 600.0, 1000.0]), numpy.array([0.8, 0.4, 0.1, 0.3]))
        edges, medians = self.plot.binned_median([seed_a, seed_b], 250, 1000)
        numpy.testing.assert_allclose(edges, [0, 250, 500, 750, 1000])
        numpy.testing.assert_allclose(medians, [0.775, 0.3, 0.1, 0.3])

    def test_binned_median_leaves_bins_without_occurrences_empty_and_clips_the_last(self):
        # 1100 steps in bins of 500: 0-500, 500-1000, 1000-1100; only the first and last hold
        # occurrences.
        seed = (numpy.array([100.0, 1050.0]), numpy.array([0.9, 0.2]))
        edges, medians = self.plot.binned_median([seed], 500, 1100)
        numpy.testing.assert_allclose(edges, [0, 500, 1000, 1100])
        numpy.testing.assert_allclose(medians, [0.9, numpy.nan, 0.2])

    def test_series_break_where_occurrences_lie_further_apart_than_the_gap(self):
        points = numpy.array([[10.0, 1.0], [20.0, 0.5], [400.0, 0.4], [450.0, 0.3]])
        numpy.testing.assert_allclose(self.plot.broken_at_gaps(points, 250),
                                      [[10, 1.0], [20, 0.5], [numpy.nan, numpy.nan],
                                       [400, 0.4], [450, 0.3]])

    def test_quartiles_count_a_missed_event_as_the_horizon(self):
        # At step 250 the seeds took 10 and 30 steps: quartiles 15, 20, 25. At step 500 one took
        # 40 and the other missed (its steps column is ignored): 40 and 100 give 55, 70, 85.
        rows = [{"step": 250.0, "event": "bell", "steps": 10.0, "achieved": 1.0},
                {"step": 250.0, "event": "bell", "steps": 30.0, "achieved": 1.0},
                {"step": 500.0, "event": "bell", "steps": 40.0, "achieved": 1.0},
                {"step": 500.0, "event": "bell", "steps": 7.0, "achieved": 0.0}]
        steps, quartiles = self.plot.steps_to_event_quartiles(rows, 100)["bell"]
        self.assertEqual(steps, [250.0, 500.0])
        numpy.testing.assert_allclose(quartiles, [[15, 20, 25], [55, 70, 85]])

    def test_a_step_on_a_bins_end_belongs_to_that_bin(self):
        # Step 250 is the 250th transition: it ends the first bin of 250, and 251 begins the next.
        run = (numpy.array([250.0, 251.0, 500.0]), numpy.array([0.2, 0.4, 0.6]))
        numpy.testing.assert_allclose(self.plot.bin_means([run], 250, 500), [[0.2, 0.5]])

    def test_the_plotted_numbers_are_those_of_the_csv_files(self):
        # The figures read intrinsic.csv.gz with pandas and group it with numpy, and evaluation.csv
        # with the csv module; the same numbers come out of reading them row by row with
        # csv.DictReader, bit for bit.
        with tempfile.TemporaryDirectory() as temporary:
            run_dir = os.path.join(temporary, "run")
            make_run_dir(run_dir, ["base", "short"], {"count": 3, "root": 11}, [0, 1, 2])
            # Rewards written with 17 significant digits, as the host writes them.
            path = os.path.join(run_dir, "intrinsic.csv")
            with open(path, newline="", encoding="utf-8") as f:
                rows = list(csv.DictReader(f))
            for row in rows:
                row["reward"] = repr(float(row["reward"]) / 3 + 0.1)
            with open(path, "w", newline="", encoding="utf-8") as f:
                writer = csv.DictWriter(f, fieldnames=list(rows[0]))
                writer.writeheader()
                writer.writerows(rows)
            for variant in ("base", "short"):
                expected = {}
                for row in rows:
                    if row["variant"] == variant:
                        expected.setdefault((row["event"], row["seed"]), []).append(
                            (float(row["step"]), float(row["reward"])))
                frame = self.plot.read_frame(os.path.join(run_dir, "intrinsic.csv"),
                                             self.plot.INTRINSIC_COLUMNS, {"step", "reward"})
                grouped = self.plot.occurrences(frame[frame["variant"] == variant])
                self.assertEqual(sorted(grouped), sorted(expected))
                for key, points in grouped.items():
                    self.assertEqual([tuple(point) for point in points.tolist()], expected[key])
            with open(os.path.join(run_dir, "evaluation.csv"), newline="", encoding="utf-8") as f:
                evaluation = [{name: (row[name] if name in ("variant", "event", "seed")
                                      else float(row[name])) for name in row}
                              for row in csv.DictReader(f)]
            table = self.plot.read_table(os.path.join(run_dir, "evaluation.csv"),
                                         self.plot.EVALUATION_COLUMNS,
                                         {"step", "steps", "achieved"})
            self.assertEqual(table, evaluation)

    def test_draw_all_prints_and_returns_in_the_order_of_the_jobs(self):
        def job(index):
            print(f"job {index}")
            return index * index
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            returned = self.plot.draw_all([(job, (index,)) for index in range(7)])
        self.assertEqual(returned, [index * index for index in range(7)])
        self.assertEqual(printed.getvalue(), "".join(f"job {index}\n" for index in range(7)))

    def test_draw_all_stops_on_a_failed_job(self):
        def job(index):
            if index == 3:
                raise ValueError("no figure 3")
            return index
        # Whichever process took job 3 fails the whole; the drawing processes are stopped.
        with self.assertRaisesRegex((ValueError, RuntimeError), "no figure 3"):
            self.plot.draw_all([(job, (index,)) for index in range(6)])

    def test_a_gzip_table_reads_as_its_text(self):
        with tempfile.TemporaryDirectory() as temporary:
            plain, packed = os.path.join(temporary, "t.csv"), os.path.join(temporary, "t.csv.gz")
            write_csv(plain, ("variant", "seed", "step", "event", "reward"),
                      [("base", 0, 5, "bell", 0.1), ("a,b", 1, 7, "light_on", 1.0)])
            with open(plain, "rb") as source, gzip.open(packed, "wb") as target:
                target.write(source.read())
            self.assertEqual(self.plot.read_table(packed, self.plot.INTRINSIC_COLUMNS, {"step", "reward"}),
                             self.plot.read_table(plain, self.plot.INTRINSIC_COLUMNS, {"step", "reward"}))
            frame = self.plot.read_frame(packed, self.plot.INTRINSIC_COLUMNS, {"step", "reward"})
            self.assertEqual(frame["variant"].tolist(), ["base", "a,b"])
            self.assertEqual(frame["reward"].tolist(), [0.1, 1.0])

    def test_steps_axis_ends_on_the_horizon(self):
        numpy.testing.assert_allclose(self.plot.horizon_locator(150).tick_values(0, 150),
                                      [0, 25, 50, 75, 100, 125, 150])
        numpy.testing.assert_allclose(self.plot.horizon_locator(100).tick_values(0, 100),
                                      [0, 20, 40, 60, 80, 100])

    def test_merge_patch_follows_rfc_7386(self):
        # The example of RFC 7386, section 3.
        target = {"title": "Goodbye!", "author": {"givenName": "John", "familyName": "Doe"},
                  "tags": ["example", "sample"], "content": "This will be unchanged"}
        patch = {"title": "Hello!", "phoneNumber": "+01-123-456-7890",
                 "author": {"familyName": None}, "tags": ["example"]}
        self.assertEqual(self.results.merge_patch(target, patch),
                         {"title": "Hello!", "author": {"givenName": "John"},
                          "tags": ["example"], "content": "This will be unchanged",
                          "phoneNumber": "+01-123-456-7890"})
        self.assertEqual(target["author"], {"givenName": "John", "familyName": "Doe"})

    def test_a_failed_write_leaves_neither_target_nor_temporary_file(self):
        figure = self.plot.plt.figure()

        def save_half_then_fail(stream, **options):
            stream.write(b"half a figure")
            raise KeyboardInterrupt

        figure.savefig = save_half_then_fail
        with tempfile.TemporaryDirectory() as folder:
            with self.assertRaises(KeyboardInterrupt):
                self.plot.write_figure(figure, folder, "fig")
            self.assertEqual(os.listdir(folder), [])
        self.plot.plt.close(figure)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(f"usage: {sys.argv[0]} IMRL_PLOT_PY [unittest arguments]")
    SCRIPT = os.path.abspath(sys.argv[1])
    unittest.main(argv=[sys.argv[0]] + sys.argv[2:], verbosity=2)
