#!/usr/bin/python3
"""Redraws the paper's Figures 2 and 3 from an imrl run directory.

Usage: imrl_plot.py RUN_DIR [--out FIGDIR] [--bin STEPS]

Reads RUN_DIR/manifest.resolved.json, RUN_DIR/evaluation.csv and Figure 2's data, from
RUN_DIR/intrinsic_bins.json (what the host writes for it) or else RUN_DIR/intrinsic.csv.gz
(intrinsic.csv in run directories of earlier versions), and writes, for each variant, as PNG
(150 dpi) and SVG:
  fig2-intrinsic-first5000  intrinsic reward of each salient event over the first 5,000 steps
  fig2-intrinsic            the same over the whole run
  fig3-steps-to-event       steps to each event at every evaluation: median and interquartile range
  fig4-option-use           with the options learner's reports (learner_options.csv): per event, the
                            share of behaviour decisions that chose its option and of steps taken
                            inside it, median and interquartile range (imrl_option_use.py)
With one variant the files are named as above; with several, each name ends in "-<variant>".
Figure 2 draws one run, the variant's first seed in the manifest's order, and the median over
seeds; Figure 3 counts an evaluation that missed an event as the whole horizon.
Every file is written atomically and its path printed on a line of its own. A missing input file
ends the program with status 1 and a one-line message naming it, a figure that cannot be written
with status 2 and one naming the figure and the system's reason; a CSV without rows still gives
figures, which say "no data". With --start-on-stdin the script loads its libraries, then waits for
a line on standard input before it reads anything ("imrl run" starts it so while the runs run, and
ends it quietly by closing its input when they fail).
"""

import argparse
import contextlib
import functools
import gc
import io
import json
import math
import multiprocessing
import os
import signal
import sys

import matplotlib

matplotlib.use("Agg")

# The backend must be chosen before pyplot loads.
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import FixedLocator, MaxNLocator, StrMethodFormatter  # noqa: E402

# The readers, beside this script.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from imrl_results import (EVALUATION_COLUMNS, INTRINSIC_BINS_FILE,  # noqa: E402
                          INTRINSIC_COLUMNS, INTRINSIC_FILES, event_label, file_safe,
                          OUTPUT_ERROR_STATUS, input_error, make_output_folder,
                          manifest_seeds, manifest_variants, ordered_unique,
                          output_error, positive_number, read_frame, read_manifest,
                          read_table, variant_settings, write_atomically)

PROGRAM = "imrl_plot"
DEFAULT_HORIZON = 150  # the paper's evaluation episodes (Stout et al. 2005, Figure 3)
FIRST_STEPS = 5000  # Figure 2's close-up, where the rewards of the first events fall
PNG_DPI = 150
# Figure 2's median over seeds has at most this many bins: the bin width grows for long runs, so
# the median stays a readable line.
MAX_MEDIAN_BINS = 200
# Series denser than this are drawn as pixels inside the SVG: an SVG with one path node per
# occurrence of a frequent event over millions of steps would be too large to open.
SVG_RASTER_POINTS = 4000

# Fixed per-event colours (colour-blind-safe, Wong 2011), so one event keeps its colour in every
# figure and variant of a run.
EVENT_COLOURS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#F0E442",
                 "#000000")
EVENT_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def seed_count(seeds):
    return f"n = {len(seeds)} seed{'' if len(seeds) == 1 else 's'}"


def write_figure(fig, folder, stem):
    """Saves `fig` as stem.png and stem.svg in `folder`, each through a temporary file in the same
    folder renamed over the target, and prints each path written."""
    # The SVG's dpi sets the resolution of its rasterized series.
    for extension, options in (("png", {"dpi": PNG_DPI}),
                               ("svg", {"dpi": PNG_DPI, "metadata": {"Date": None}})):
        target = os.path.join(folder, f"{stem}.{extension}")
        write_atomically(target, lambda stream: fig.savefig(stream, format=extension, **options),
                         binary=True)
        print(target)
        # The layout the PNG's drawing found serves the SVG too: laying a figure out is about a
        # quarter of drawing it.
        fig.set_layout_engine("none")
    plt.close(fig)


def note_no_data(ax, text="no data"):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=14,
            color="0.45")


def set_title(ax, manifest_name, variant, *details):
    ax.set_title("\n".join((f"{manifest_name} \u2014 {variant}",) + details), fontsize=10.5)


def style_axes(ax):
    ax.xaxis.set_major_formatter(StrMethodFormatter("{x:,.0f}"))
    ax.spines["top"].set_visible(False)
    ax.spines["right"].set_visible(False)
    ax.grid(True, color="0.9", linewidth=0.6)
    ax.set_axisbelow(True)


def place_legend(ax, extra_handles):
    """The legend outside the axes on the right, where it hides no data."""
    handles = ax.get_legend_handles_labels()[0] + extra_handles
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False,
              fontsize=9)


def bin_of(steps, bin_width, bins):
    """The bin of each of `steps` (an array): bin b holds steps b * bin_width + 1 up to
    (b + 1) * bin_width, for a step is the transition that ends there; the last of `bins` bins
    holds the steps beyond, step 0 the first."""
    return np.clip(np.ceil(steps / bin_width).astype(int) - 1, 0, bins - 1)


def bin_means(runs, bin_width, last_step):
    """Per run of `runs` ((steps, rewards) arrays), its mean reward in each bin of `bin_width`
    steps from 0 to `last_step` (bin_of), NaN in a bin without occurrences: a row per run."""
    bins = max(1, math.ceil(last_step / bin_width))
    means = np.full((len(runs), bins), np.nan)
    for index, (steps, rewards) in enumerate(runs):
        which = bin_of(steps, bin_width, bins)
        counts = np.bincount(which, minlength=bins)
        sums = np.bincount(which, weights=rewards, minlength=bins)
        occupied = counts > 0
        means[index, occupied] = sums[occupied] / counts[occupied]
    return means


def median_over_runs(means, bin_width, last_step):
    """The bin edges (the last bin may be shorter) and per bin the median over the rows of
    `means` (bin_means) that have a value there, NaN where none has one."""
    bins = means.shape[1]
    medians = np.full(bins, np.nan)
    has_data = np.any(~np.isnan(means), axis=0)
    if has_data.any():
        medians[has_data] = np.nanmedian(means[:, has_data], axis=0)
    edges = np.minimum(np.arange(bins + 1) * bin_width, last_step)
    return edges, medians


def binned_median(runs, bin_width, last_step):
    """Bins of `bin_width` steps from 0 to `last_step`, and per bin the median over runs of each
    run's mean reward in it, over the runs with an occurrence there, NaN when none has one. `runs`
    holds (steps, rewards) arrays. Returns the bin edges and the medians."""
    return median_over_runs(bin_means(runs, bin_width, last_step), bin_width, last_step)


def broken_at_gaps(points, gap):
    """`points` (rows of step, reward) with a NaN row wherever consecutive steps lie more than
    `gap` apart, so that a line drawn through them does not bridge a silence."""
    breaks = np.flatnonzero(np.diff(points[:, 0]) > gap) + 1
    return np.insert(points, breaks, np.nan, axis=0)


def occurrences(rows):
    """Per (event, seed) of the intrinsic `rows` (a frame), the (step, reward) rows of its
    occurrences in the order of the file."""
    if not len(rows):
        return {}
    events, seeds = rows["event"].cat, rows["seed"].cat
    keys = events.codes.to_numpy().astype(np.int64) * len(seeds.categories) + seeds.codes.to_numpy()
    points = rows[["step", "reward"]].to_numpy(dtype=float)
    # A stable sort keeps each run's occurrences in the order of the file.
    order = np.argsort(keys, kind="stable")
    bounds = np.flatnonzero(np.diff(keys[order])) + 1
    result = {}
    for group in np.split(order, bounds):
        event, seed = divmod(int(keys[group[0]]), len(seeds.categories))
        result[(str(events.categories[event]), str(seeds.categories[seed]))] = points[group]
    return result


class intrinsic_rows:
    """Figure 2's data from the rows of intrinsic.csv.gz (a frame of INTRINSIC_COLUMNS): what
    intrinsic_bins gives from the host's summary of them, for any bins."""

    def __init__(self, frame):
        self.variants = [str(value) for value in frame["variant"].unique()]
        self.events = [str(value) for value in frame["event"].unique()]
        self.by_variant = {variant: frame[frame["variant"] == variant] for variant in self.variants}
        self.runs = {}

    def seeds(self, variant):
        rows = self.by_variant.get(variant)
        return [] if rows is None else [str(value) for value in rows["seed"].unique()]

    def last_step(self, variant):
        rows = self.by_variant.get(variant)
        return None if rows is None or not len(rows) else float(rows["step"].max())

    def _runs(self, variant, last_step):
        if (variant, last_step) not in self.runs:
            rows = self.by_variant.get(variant)
            self.runs[(variant, last_step)] = {} if rows is None else \
                occurrences(rows[rows["step"].to_numpy() <= last_step])
        return self.runs[(variant, last_step)]

    def covers(self, variant, seed, last_step, bin_width):
        return True

    def shown(self, variant, seed, event, last_step):
        """The (step, reward) rows of `event`'s occurrences up to `last_step` in run `seed`, in the
        order of the file."""
        return self._runs(variant, last_step).get((event, seed), np.empty((0, 2)))

    def means(self, variant, event, seeds, last_step, bin_width):
        """bin_means of the runs among `seeds` with an occurrence of `event` up to `last_step`;
        None when none has one."""
        runs = self._runs(variant, last_step)
        present = [runs[(event, seed)] for seed in seeds if (event, seed) in runs]
        return bin_means([(run[:, 0], run[:, 1]) for run in present], bin_width, last_step) \
            if present else None

    def any_within(self, variant, last_step):
        return bool(self._runs(variant, last_step))


class intrinsic_bins:
    """Figure 2's data from intrinsic_bins.json, which the host writes beside intrinsic.csv.gz: per
    variant, each run's occurrences and reward sums per event in bins of "bin_steps" steps (bin_of),
    and every occurrence of its first run. It gives the numbers intrinsic_rows gives from the
    rows for Figure 2's bins that are whole numbers of its own (sums of its sums), and for the
    first run alone; covers() says when."""

    def __init__(self, document):
        self.bin_steps = document["bin_steps"]
        self.events = [str(event) for event in document["events"]]
        self.by_variant = {str(entry["name"]): entry for entry in document["variants"]}
        self.variants = list(self.by_variant)

    @staticmethod
    def read(run_dir):
        """The run directory's intrinsic_bins.json, or None when it has none (run directories of
        earlier versions) or it is not one this script reads."""
        path = os.path.join(run_dir, INTRINSIC_BINS_FILE)
        try:
            with open(path, encoding="utf-8") as stream:
                return intrinsic_bins(json.load(stream))
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def seeds(self, variant):
        entry = self.by_variant.get(variant)
        return [] if entry is None else [str(seed) for seed in entry["seeds"]]

    def last_step(self, variant):
        entry = self.by_variant.get(variant)
        return None if entry is None or entry["last_step"] is None else float(entry["last_step"])

    def covers(self, variant, seed, last_step, bin_width):
        """Whether this file holds Figure 2's data for `variant` up to `last_step` in bins of
        `bin_width`, with run `seed` shown."""
        entry = self.by_variant.get(variant)
        if entry is None:
            return True  # no occurrences at all
        whole_bins = bin_width % self.bin_steps == 0 and \
            (last_step % self.bin_steps == 0 or last_step >= entry["steps"])
        shown = entry["first_run"]
        return whole_bins and shown is not None and str(shown["seed"]) == seed

    def shown(self, variant, seed, event, last_step):
        entry = self.by_variant.get(variant)
        points = None if entry is None else entry["first_run"]["events"].get(event)
        if points is None:
            return np.empty((0, 2))
        points = np.column_stack((np.asarray(points["step"], dtype=float),
                                  np.asarray(points["reward"], dtype=float)))
        return points[points[:, 0] <= last_step]

    def _included(self, last_step):
        return math.ceil(last_step / self.bin_steps)

    def means(self, variant, event, seeds, last_step, bin_width):
        entry = self.by_variant.get(variant)
        binned = None if entry is None else entry["events"].get(event)
        if binned is None:
            return None
        # The file's bins end with the variant's steps; a figure that runs longer (a manifest's
        # steps that its phases outlast) has no occurrences beyond them.
        included = min(self._included(last_step), math.ceil(entry["steps"] / self.bin_steps))
        bins = max(1, math.ceil(last_step / bin_width))
        # Each of this file's bins lies inside one of the figure's.
        target = np.arange(included) // int(bin_width // self.bin_steps)
        runs = dict(zip(map(str, binned["seeds"]), zip(binned["occurrences"], binned["reward_sum"])))
        rows = []
        for seed in seeds:
            if seed not in runs:
                continue
            counts, sums = (np.asarray(values[:included], dtype=float) for values in runs[seed])
            if not counts.any():
                continue
            counts = np.bincount(target, weights=counts, minlength=bins)
            sums = np.bincount(target, weights=sums, minlength=bins)
            row = np.full(bins, np.nan)
            occupied = counts > 0
            row[occupied] = sums[occupied] / counts[occupied]
            rows.append(row)
        return np.array(rows) if rows else None

    def any_within(self, variant, last_step):
        entry = self.by_variant.get(variant)
        included = self._included(last_step)
        return entry is not None and any(
            any(counts[:included]) for binned in entry["events"].values()
            for counts in binned["occurrences"])


def read_intrinsic(run_dir):
    """intrinsic_rows of the run directory's intrinsic.csv.gz (or, in a directory of an earlier
    version, intrinsic.csv)."""
    paths = [os.path.join(run_dir, name) for name in INTRINSIC_FILES]
    path = next((path for path in paths if os.path.isfile(path)), paths[0])
    return intrinsic_rows(read_frame(path, INTRINSIC_COLUMNS, {"step", "reward"}))


def draw_intrinsic(context, variant, seeds, last_step, stem, title_detail):
    """Figure 2: the intrinsic reward of every occurrence of each event up to `last_step` in the
    first of `seeds` (the variant's seeds with data), and the binned median over seeds when there
    are several."""
    bin_width = figure2_bin(context["bin"], last_step)
    source = context["intrinsic"]
    fig, ax = plt.subplots(figsize=(9.0, 4.8), layout="constrained")
    style_axes(ax)
    ax.set_xlim(0, last_step)
    ax.set_xlabel("training steps")
    ax.set_ylabel("intrinsic reward")
    if not seeds:
        ax.set_ylim(0, 1)
        note_no_data(ax)
        details = (title_detail, seed_count(seeds))
    else:
        shown = seeds[0]
        drew_median = False
        for index, event in enumerate(context["events"]):
            colour = EVENT_COLOURS[index % len(EVENT_COLOURS)]
            marker = EVENT_MARKERS[index % len(EVENT_MARKERS)]
            points = source.shown(variant, shown, event, last_step)
            points = points[np.lexsort((points[:, 1], points[:, 0]))]
            label = event_label(event) if len(points) else \
                f"{event_label(event)} (none in seed {shown})"
            # Smaller markers where occurrences crowd, so that later ones do not bury earlier ones.
            size = 3.5 if len(points) <= 500 else 2.0
            drawn = broken_at_gaps(points, bin_width)
            line, = ax.plot(drawn[:, 0], drawn[:, 1], color=colour, marker=marker,
                            markersize=size, linewidth=0.6, alpha=0.85, label=label)
            line.set_rasterized(len(points) > SVG_RASTER_POINTS)
            means = source.means(variant, event, seeds, last_step, bin_width)
            if len(seeds) > 1 and means is not None:
                edges, medians = median_over_runs(means, bin_width, last_step)
                # Steps over the bins, broken where no seed had the event.
                ax.stairs(medians, edges, baseline=None, color=colour, linewidth=2.0, alpha=0.4)
                drew_median = True
        ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
        place_legend(ax, [Line2D([], [], color="0.4", linewidth=2.0, alpha=0.5,
                                 label=f"median of {len(seeds)} seeds")] if drew_median else [])
        if not source.any_within(variant, last_step):
            note_no_data(ax)
        details = (title_detail, f"seed {shown} shown of {seed_count(seeds)}"
                   + (f"; pale steps: median over seeds in {bin_width:,g}-step bins"
                      if drew_median else ""))
    set_title(ax, context["name"], variant, *details)
    write_figure(fig, context["out"], stem)


def figure2_bin(bin_width, last_step):
    """The width of Figure 2's bins up to `last_step`: `bin_width`, or the multiple of it that
    gives at most MAX_MEDIAN_BINS bins."""
    return bin_width * max(1, math.ceil(last_step / (MAX_MEDIAN_BINS * bin_width)))


def horizon_locator(horizon):
    """Ticks from 0 that end on the horizon itself (0, 25, ..., 150 for the paper's) when a round
    spacing divides it, else matplotlib's round ticks."""
    for spacing in (multiple * 10 ** power for power in range(7) for multiple in (1, 2, 2.5, 5)):
        if horizon / spacing <= 8 and float(horizon / spacing).is_integer():
            return FixedLocator(np.arange(0, horizon + spacing / 2, spacing))
    return MaxNLocator(nbins=8, integer=True)


def steps_to_event_quartiles(rows, horizon):
    """Per event of the evaluation `rows` (dicts): the evaluation steps in order, and for each the
    25th, 50th and 75th percentiles over seeds of the steps to the event (numpy's linear
    interpolation), a missed event counting as the whole horizon, as in the paper."""
    by_event = {}
    for row in rows:
        steps = row["steps"] if row["achieved"] else horizon
        by_event.setdefault(str(row["event"]), {}).setdefault(row["step"], []).append(steps)
    result = {}
    for event, by_step in by_event.items():
        steps = sorted(by_step)
        result[event] = (steps, np.array([np.percentile(by_step[step], (25, 50, 75))
                                          for step in steps]).reshape(-1, 3))
    return result


def draw_steps_to_event(context, variant, settings, stem, phase=None):
    """Figure 3: at each evaluation, the median over seeds of the steps to each event (the horizon
    when it did not occur), with the interquartile range shaded. With `phase` (a phase of the
    resolved manifest, with its "first_step"), that phase's evaluations alone, in steps from its
    first step."""
    if phase is not None:
        settings = phase
    evaluation = settings.get("evaluation") if isinstance(settings.get("evaluation"), dict) else {}
    horizon = positive_number(evaluation.get("horizon"), DEFAULT_HORIZON)
    total_steps = positive_number(settings.get("steps"), None)
    rows = context["evaluation_of"](variant)
    if phase is not None:
        rows = [{**row, "step": row["step"] - phase["first_step"]} for row in rows
                if row["phase"] == phase["name"]]
    seeds = ordered_unique(row["seed"] for row in rows)
    fig, ax = plt.subplots(figsize=(9.0, 4.8), layout="constrained")
    style_axes(ax)
    ax.set_ylim(0, horizon * 1.03)  # a little room so a line at the horizon is not cut in half
    ax.yaxis.set_major_locator(horizon_locator(horizon))
    ax.axhline(horizon, color="0.6", linewidth=0.8, linestyle=(0, (4, 3)))
    ax.set_xlabel("training steps" if phase is None else
                  f"training steps in phase {phase['name']} (from step {phase['first_step']:,} of the run)")
    ax.set_ylabel("steps to event")
    epsilon = evaluation.get("epsilon", 0)
    epsilon = f"{epsilon:g}" if isinstance(epsilon, (int, float)) else str(epsilon)
    details = (f"steps to each salient event at evaluation: median and interquartile range over "
               f"{seed_count(seeds)}",
               f"{evaluation.get('policy', 'behavior')} policy, \u03b5 = {epsilon}, "
               f"horizon {horizon:g} steps")
    if not len(rows):
        ax.set_xlim(0, total_steps or 1)
        disabled = evaluation.get("enabled") is False
        note_no_data(ax, "no data (evaluation disabled)" if disabled else "no data")
    else:
        last = max(row["step"] for row in rows)
        ax.set_xlim(0, max(total_steps or 0, last))
        quartiles_by_event = steps_to_event_quartiles(rows, horizon)
        for index, event in enumerate(context["events"]):
            if event not in quartiles_by_event:
                continue
            colour = EVENT_COLOURS[index % len(EVENT_COLOURS)]
            steps, quartiles = quartiles_by_event[event]
            ax.fill_between(steps, quartiles[:, 0], quartiles[:, 2], color=colour, alpha=0.18,
                            linewidth=0)
            ax.plot(steps, quartiles[:, 1], color=colour, linewidth=1.5, label=event_label(event))
        place_legend(ax, [Patch(color="0.5", alpha=0.25, label="interquartile range"),
                          Line2D([], [], color="0.6", linewidth=0.8, linestyle=(0, (4, 3)),
                                 label="horizon (not achieved)")])
    if phase is not None:
        details = (f"phase {phase['name']}: {details[0]}", *details[1:])
    set_title(ax, context["name"], variant, *details)
    write_figure(fig, context["out"], stem)


# Figures are drawn by this many processes at most, this one included: drawing is most of the
# scripts' time, and each figure is drawn on its own.
DRAWING_PROCESSES = 2


def run_figure_job(job):
    """Runs figure job `job` (a function and its arguments); returns what it printed and what it
    returned."""
    function, arguments = job
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        returned = function(*arguments)
    return printed.getvalue(), returned


def draw_all(jobs, costs=None):
    """Runs each figure job (a function and its arguments) and prints what each printed, in the
    order of `jobs`: in this process and up to DRAWING_PROCESSES - 1 others when the machine has
    the cores, each taking the next job not yet taken, the costliest first (by `costs`, one
    number per job, when given), so that the figures take the time of the longest rather than of
    all. The other is the partner forked ahead (wait_for_start) or else one
    forked now. Returns what each job returned, in that order. This process draws too: a forked one
    loads its fonts anew (matplotlib does not share them across a fork), about a fifth of a second,
    which one process fewer saves."""
    global _partner
    partner, _partner = _partner, None
    if partner is not None:
        return partner.share(jobs, costs)
    workers = min(len(jobs), DRAWING_PROCESSES, len(os.sched_getaffinity(0)))
    if workers <= 1:
        return [function(*arguments) for function, arguments in jobs]
    # The forked process shares the rows read so far with this one until it writes to them; a
    # garbage collection there would visit, and so copy, every one of them.
    gc.freeze()
    try:
        return drawing_partner.fork(ahead=False).share(jobs, costs)
    finally:
        gc.unfreeze()


class drawing_partner:
    """A second process that draws figures beside this one: both take the next job of the same
    list (the same files give the same list) from a shared counter; the partner sends back what
    each of its jobs printed and returned, and ends with the list."""

    def __init__(self, counter, connection, pid, role, go=None):
        self.counter, self.connection, self.pid, self.role = counter, connection, pid, role
        self.go = go  # a partner forked ahead: the pipe through which release() lets it begin

    @staticmethod
    def fork(ahead):
        """Forks the partner; in the partner, returns its own side. Forked `ahead` (of the run
        directory's files), the partner draws the warm-up figure, for its fonts, then waits for
        release() and returns only if it is to begin."""
        processes = multiprocessing.get_context("fork")
        counter = processes.Value("i", 0)
        receiving, sending = processes.Pipe(duplex=False)
        wait, go = os.pipe() if ahead else (None, None)
        pid = os.fork()
        if pid == 0:
            receiving.close()
            # The partner says nothing: what its figures print goes back to this process, and
            # this process reports any failure.
            silent = os.open(os.devnull, os.O_WRONLY)
            os.dup2(silent, 1)
            os.dup2(silent, 2)
            if ahead:
                os.close(go)
                warm_up()
                started = os.read(wait, 1) == b"1"
                os.close(wait)
                if not started:
                    os._exit(0)
            return drawing_partner(counter, sending, 0, "partner")
        sending.close()
        if ahead:
            os.close(wait)
        return drawing_partner(counter, receiving, pid, "leader", go)

    def take(self):
        with self.counter.get_lock():
            index = self.counter.value
            self.counter.value += 1
        return index

    def share(self, jobs, costs=None):
        # Both processes compute the same order from the same list.
        order = sorted(range(len(jobs)), key=lambda index: -costs[index]) if costs else \
            list(range(len(jobs)))
        if self.role == "partner":
            while (taken := self.take()) < len(jobs):
                index = order[taken]
                try:
                    self.connection.send((index, run_figure_job(jobs[index]), None))
                except BaseException as error:  # said by the leader, which stops
                    # A file that cannot be written goes back as itself, for the leader to name
                    # it as its own failures are named.
                    self.connection.send((index, None, error if isinstance(error, output_error)
                                          else f"{type(error).__name__}: {error}"))
                    break
            self.connection.close()
            os._exit(0)  # the rest (printing, reports) is the leader's
        done = {}
        try:
            while (taken := self.take()) < len(jobs):
                done[order[taken]] = run_figure_job(jobs[order[taken]])
            while len(done) < len(jobs):
                try:
                    index, outcome, failure = self.connection.recv()
                except EOFError:
                    raise RuntimeError("the second drawing process ended before its figures") from None
                if isinstance(failure, output_error):
                    raise failure
                if failure is not None:
                    raise RuntimeError(f"a drawing process failed: {failure}")
                done[index] = outcome
        finally:
            if len(done) < len(jobs):
                os.kill(self.pid, signal.SIGTERM)
            os.waitpid(self.pid, 0)
            self.connection.close()
        returned = []
        for index in range(len(jobs)):
            printed, result = done[index]
            sys.stdout.write(printed)
            returned.append(result)
        return returned

    def end(self):
        """Stops a partner forked ahead that draw_all did not take (this process failed before),
        so that nothing of this script outlives it."""
        os.kill(self.pid, signal.SIGTERM)
        os.waitpid(self.pid, 0)

    def release(self, started):
        """Lets a partner forked ahead begin (it reads the run directory itself) or, when the
        input ended unread, end."""
        os.write(self.go, b"1" if started else b"0")
        os.close(self.go)
        if not started:
            os.waitpid(self.pid, 0)


# The partner forked ahead by wait_for_start, which the next draw_all takes.
_partner = None


def plot_run(run_dir, out_dir, bin_width):
    # Imported here, as it imports this module for its readers and figure writer.
    import imrl_option_use as option_use
    manifest = read_manifest(run_dir)
    # The phase column is read only for a development in phases: a run directory written before
    # phases existed has none, and without phases every row is phase "main".
    patches = manifest.get("variants") if isinstance(manifest.get("variants"), dict) else {}
    phased = any(isinstance(document, dict) and isinstance(document.get("phases"), list)
                 for document in [manifest, *patches.values()])
    evaluation = read_table(os.path.join(run_dir, "evaluation.csv"),
                            EVALUATION_COLUMNS + (("phase",) if phased else ()),
                            {"step", "steps", "achieved"})
    evaluation_by_variant = {}
    for row in evaluation:
        evaluation_by_variant.setdefault(row["variant"], []).append(row)
    # intrinsic.csv.gz is read only where the bins do not serve: imrl run starts the figures
    # before it has written it.
    bins = intrinsic_bins.read(run_dir)
    intrinsic = bins or read_intrinsic(run_dir)
    variants = ordered_unique(manifest_variants(manifest) + list(evaluation_by_variant)
                              + intrinsic.variants)
    context = {
        "name": str(manifest.get("name", os.path.basename(os.path.abspath(run_dir)))),
        "evaluation_of": lambda variant: evaluation_by_variant.get(variant, []),
        # The host writes evaluation rows in catalogue order; events seen only in training follow.
        "events": ordered_unique([row["event"] for row in evaluation] + intrinsic.events),
        "bin": bin_width,
        "out": out_dir,
        # Read by the process that draws Figure 4, once, when it does.
        "option_reports": functools.cache(lambda: option_use.read_reports(run_dir)),
    }
    seed_order = manifest_seeds(manifest)
    figures = []  # (variant, suffix, settings, seeds, last_step)
    for variant in variants:
        settings = variant_settings(manifest, variant)
        evaluated = context["evaluation_of"](variant)
        appearing = ordered_unique(intrinsic.seeds(variant) + [row["seed"] for row in evaluated])
        present = set(appearing)
        seeds = [seed for seed in ordered_unique(seed_order + appearing) if seed in present]
        steps_seen = [step for step in (intrinsic.last_step(variant),
                                        max((row["step"] for row in evaluated), default=None))
                      if step is not None]
        last_step = positive_number(settings.get("steps"), None) or \
            max(steps_seen, default=FIRST_STEPS)
        figures.append((variant, f"-{file_safe(variant)}" if len(variants) > 1 else "", settings,
                        seeds, last_step))
    # The host's bins serve when they hold every figure's; otherwise (bins that are not whole
    # numbers of theirs, or another run shown) the figures come from the rows.
    if bins is not None and not all(
            not seeds or bins.covers(variant, seeds[0], until, figure2_bin(bin_width, until))
            for variant, _, _, seeds, last_step in figures
            for until in (min(FIRST_STEPS, last_step), last_step)):
        intrinsic = read_intrinsic(run_dir)
    context["intrinsic"] = intrinsic

    make_output_folder(out_dir)
    plt.rcParams["svg.hashsalt"] = "imrl"  # stable element ids, so reruns give identical SVGs
    plt.rcParams["svg.fonttype"] = "none"  # text stays text: searchable and editable
    jobs = []
    for variant, suffix, settings, seeds, last_step in figures:
        first_steps = min(FIRST_STEPS, last_step)
        jobs.append((draw_intrinsic, (context, variant, seeds, first_steps,
                                      f"fig2-intrinsic-first5000{suffix}",
                                      f"intrinsic reward of each salient event, first "
                                      f"{first_steps:,.0f} steps")))
        jobs.append((draw_intrinsic, (context, variant, seeds, last_step, f"fig2-intrinsic{suffix}",
                                      f"intrinsic reward of each salient event, whole run "
                                      f"({last_step:,.0f} steps)")))
        jobs.append((draw_steps_to_event, (context, variant, settings,
                                           f"fig3-steps-to-event{suffix}")))
        first_step = 0
        phases = settings.get("phases") or []
        for phase in phases if len(phases) > 1 else []:  # one phase is the whole run's figure
            jobs.append((draw_steps_to_event,
                         (context, variant, settings,
                          f"fig3-steps-to-event{suffix}-phase-{file_safe(phase['name'])}",
                          {**phase, "first_step": first_step})))
            first_step += phase["steps"]
        jobs.append((option_use.draw_figure, (context, variant, f"fig4-option-use{suffix}")))
    # What each figure takes to draw, relative to the others (Figure 4's two panels the most,
    # Figure 3 the least): draw_all starts the costliest, so that the two processes end together.
    costs = {option_use.draw_figure: 3, draw_intrinsic: 2, draw_steps_to_event: 1}
    draw_all(jobs, [costs[function] for function, _ in jobs])


def warm_up():
    """Draws a small figure with text, markers and a legend into memory as PNG and SVG: the first
    drawing loads fonts and fills caches (about a tenth of a second), which the figures drawn next,
    in this process or in processes forked from it, then find ready."""
    fig, ax = plt.subplots(figsize=(2.0, 1.5), layout="constrained")
    style_axes(ax)
    ax.plot([0, 1], [0, 1], marker="o", label="warm-up")
    ax.set_title("warm-up\nwarm-up", fontsize=10.5)
    place_legend(ax, [])
    for extension in ("png", "svg"):
        fig.savefig(io.BytesIO(), format=extension, dpi=PNG_DPI)
    plt.close(fig)


def wait_for_start():
    """Prepares to draw, then blocks until a line arrives on standard input; False when the input
    ends first. Preparing is the warm-up figure and, with a second core, forking the drawing
    partner and its warm-up: done while the runs run, it is not done after them. The partner
    waits too, and returns from here in its own process when this one does, to read the run
    directory and draw its share (draw_all). Ctrl-C meanwhile is the host's (it stops the runs,
    then closes the input), not this process's."""
    global _partner
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_up()
    if DRAWING_PROCESSES > 1 and len(os.sched_getaffinity(0)) > 1:
        gc.freeze()  # for the partner, which would otherwise copy what it collects
        partner = drawing_partner.fork(ahead=True)
        gc.unfreeze()
        _partner = partner
        if partner.role == "partner":  # released to begin
            signal.signal(signal.SIGINT, signal.default_int_handler)
            return True
    started = sys.stdin.readline() != ""
    if _partner is not None:
        _partner.release(started)
        if not started:
            _partner = None
    signal.signal(signal.SIGINT, signal.default_int_handler)
    return started


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog=PROGRAM, description="Redraw the paper's Figures 2 and 3 from a run directory.")
    parser.add_argument("run_dir", metavar="RUN_DIR", help="the run directory the host wrote")
    parser.add_argument("--out", metavar="FIGDIR", help="where to write the figures "
                        "(default: RUN_DIR/figures)")
    parser.add_argument("--bin", metavar="STEPS", type=float, default=250.0,
                        help="width of the bins of Figure 2's median over seeds (default: 250; "
                        f"a multiple of it for runs longer than {MAX_MEDIAN_BINS} bins)")
    parser.add_argument("--start-on-stdin", action="store_true",
                        help="load the libraries, then wait for a line on standard input before "
                        "reading the run directory; end quietly if the input ends first")
    args = parser.parse_args(argv)
    if args.bin <= 0:
        parser.error("--bin must be positive")
    if args.start_on_stdin and not wait_for_start():
        return 0
    try:
        if not os.path.isdir(args.run_dir):
            raise input_error(f"missing run directory {args.run_dir}")
        plot_run(args.run_dir, args.out or os.path.join(args.run_dir, "figures"), args.bin)
    except input_error as error:
        print(f"{PROGRAM}: {error}", file=sys.stderr)
        return 1
    except output_error as error:
        print(f"{PROGRAM}: {error}", file=sys.stderr)
        return OUTPUT_ERROR_STATUS
    finally:
        end_partner()
    return 0


def end_partner():
    """Ends the partner forked ahead when draw_all has not taken it; in the partner, ends it."""
    global _partner
    partner, _partner = _partner, None
    if partner is None:
        return
    if partner.role == "partner":
        os._exit(1)
    partner.end()


if __name__ == "__main__":
    status = main()
    # Every file is written and closed: the interpreter's teardown of matplotlib's objects (about
    # a tenth of a second) is skipped.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
