#!/usr/bin/python3
"""Compares the variants of an imrl run directory over seeds, with the methods of rliable
(Agarwal et al. 2021, "Deep reinforcement learning at the edge of the statistical precipice").

Usage: imrl_compare.py RUN_DIR [--baseline VARIANT] [--resamples N] [--bootstrap-seed S]

Reads RUN_DIR/manifest.resolved.json, summary.json, evaluation.csv, episodes.csv and, when it is
there, occupancy.csv (variant, seed, feature, value, steps). For each metric below and each
variant it computes, over the variant's seeds:
  - the interquartile mean (IQM): the mean of the values left once the floor(n/4) lowest and the
    floor(n/4) highest are dropped, which is scipy.stats.trim_mean(values, 0.25), rliable's IQM;
  - its 95% percentile bootstrap confidence interval: the 2.5th and 97.5th percentiles of the IQM
    of N samples of the n seeds drawn with replacement;
  - the probability that the variant beats the baseline, P(X > Y): the mean over all pairs of a
    seed x of the variant and a seed y of the baseline of [x better than y] + 0.5 [x = y]
    (rliable's probability of improvement), with the bootstrap interval of the two sets of seeds
    resampled independently. For metrics where no value is better, only the IQM is given.
Metrics (T is the variant's number of training steps):
  acquisition step of each event     summary.json; a seed that never acquires it counts as T
                                     (lower is better)
  final achievement rate of each event  the fraction of a seed's last 20 evaluations in which the
                                     event occurred (evaluation.csv; higher is better)
  late extrinsic return              1,000 x the extrinsic return of the episodes that start at or
                                     after step T - floor(T/10), divided by their steps
                                     (episodes.csv; higher is better; shown when some episode of
                                     the run directory has a non-zero extrinsic return)
  steps between extrinsic rewards    the steps of those late episodes divided by the number of
                                     them whose extrinsic return is positive; a seed with none
                                     counts as their steps, a lower bound (lower is better; shown
                                     when some variant was rewarded late)
  share of late steps at each value  occupancy.csv: a seed's steps at the value over its steps at
  of each recorded feature           all values of the feature (no value is better)
  option use of each event           learner.csv and learner_options.csv (the options learner's
                                     reports): the shares of behaviour decisions that chose the
                                     event's option and of steps taken inside it, over the whole
                                     run (imrl_option_use.py; no value is better)
The acquisition steps and achievement rates are shown when evaluation.csv has rows. The baseline
is --baseline, else the manifest's top-level "baseline", else "base" when it ran,
else the first variant. Variants of the manifest without a successful run are left out.

Writes RUN_DIR/comparison.md (the tables, with these definitions), RUN_DIR/comparison.json (the
same numbers and every seed's value) and RUN_DIR/figures/compare-<metric group>.png and .svg
(the IQM of each variant with its interval), each atomically, and prints each path written; a
compare-* figure of an earlier comparison whose metric group is gone is removed. The
bootstrap draws from streams seeded by --bootstrap-seed and the metric's and variants' names, so
the same run directory gives the same files, byte for byte. A missing or malformed input ends the
program with status 2 and a one-line message naming the file.
"""

import argparse
import dataclasses
import json
import multiprocessing
import os
import sys
import zlib

import numpy as np

# The readers (imrl_results.py) and the figure writer (imrl_plot.py) are installed beside this
# script. imrl_plot, which loads matplotlib, is imported where the figures are drawn.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import imrl_results as run_files  # noqa: E402
import imrl_option_use as option_use  # noqa: E402
import imrl_sensitivity as sensitivity  # noqa: E402

PROGRAM = "imrl_compare"
INPUT_ERROR_STATUS = 2  # the host's status for bad input: the message says what is wrong
RESAMPLES = 2000
BOOTSTRAP_SEED = 2021
INTERVAL_PERCENTILES = (2.5, 97.5)  # a 95% interval
TRIM = 0.25  # of the seeds on each side: the interquartile mean
FINAL_EVALUATIONS = 20  # as summary.json's final achievement rate
LATE_DIVISOR = 10  # "late" is the last tenth of the run
RETURN_PER_STEPS = 1000
OCCUPANCY_COLUMNS = ("variant", "seed", "feature", "value", "steps")
EPISODE_COLUMNS = ("variant", "seed", "start_step", "steps", "return_ext")


@dataclasses.dataclass
class metric:
    """One quantity measured on every seed of every variant."""

    key: str  # unique within its group
    label: str
    values: dict  # variant -> list of (seed, value)
    # variant -> how many of its seeds have a censored value: a lower bound of the true one
    censored: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class metric_group:
    """Metrics of one kind, in one unit: one section of the report and one figure."""

    key: str
    title: str
    unit: str
    better: object  # "lower", "higher" or None
    definition: str
    decimals: int
    censored_label: object  # the report's column counting the censored seeds, or None
    metrics: list
    # (value, label) of a line across the figure, such as the value given to censored seeds
    reference_line: object = None
    # The variants it measures, when not all of them (those that have a phase), and the one its
    # P(beats ...) is against, when not the comparison's baseline.
    variants: object = None
    baseline: object = None


def baseline_of(context, group):
    return group.baseline or context["baseline"]


def variants_of(context, group):
    return group.variants or list(context["seeds"])


def read_json_object(path):
    if not os.path.isfile(path):
        raise run_files.input_error(f"missing {path}")
    try:
        with open(path, encoding="utf-8") as stream:
            document = json.load(stream)
    except (OSError, ValueError) as error:
        raise run_files.input_error(f"{path}: cannot read: {error}") from error
    if not isinstance(document, dict):
        raise run_files.input_error(f"{path}: expected a JSON object")
    return document


def interquartile_mean(values):
    """The IQM along the last axis: scipy.stats.trim_mean(values, 0.25, axis=-1), which drops the
    int(0.25 n) lowest and highest of the n values and averages the rest."""
    ordered = np.sort(np.asarray(values, dtype=float), axis=-1)
    count = ordered.shape[-1]
    cut = int(TRIM * count)
    return ordered[..., cut:count - cut].mean(axis=-1)


def probability_of_improvement(x, y, better):
    """P(X > Y) along the last axes of `x` and `y` ("lower": P(X < Y)): the share of pairs of an
    element of `x` and one of `y` where the first is better, ties counting one half."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if better == "lower":
        x, y = -x, -y
    pairs_x, pairs_y = x[..., :, None], y[..., None, :]
    return (pairs_x > pairs_y).mean(axis=(-2, -1)) + 0.5 * (pairs_x == pairs_y).mean(axis=(-2, -1))


def random_stream(seed, *names):
    """A generator for one estimate, seeded by `seed` and `names`, so that an estimate depends
    neither on the order of the computations nor on which other variants or metrics exist."""
    return np.random.default_rng([seed] + [zlib.crc32(name.encode("utf-8")) for name in names])


def percentile_interval(estimates):
    low, high = np.percentile(estimates, INTERVAL_PERCENTILES)
    return [float(low), float(high)]


def iqm_interval(values, rng, resamples):
    """The percentile bootstrap interval of the IQM of `values`, resampled with replacement."""
    values = np.asarray(values, dtype=float)
    samples = rng.integers(0, len(values), size=(resamples, len(values)))
    return percentile_interval(interquartile_mean(values[samples]))


def improvement_interval(x, y, better, rng, resamples):
    """The percentile bootstrap interval of P(X > Y), `x` and `y` resampled independently."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    samples_x = rng.integers(0, len(x), size=(resamples, len(x)))
    samples_y = rng.integers(0, len(y), size=(resamples, len(y)))
    return percentile_interval(probability_of_improvement(x[samples_x], y[samples_y], better))


def positive_int(value):
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else None


def numeric_order(values):
    """`values` (strings) in numeric order when every one is a number, else in text order."""
    try:
        return sorted(values, key=float)
    except ValueError:
        return sorted(values)


def group_rows(rows, *columns):
    grouped = {}
    for row in rows:
        grouped.setdefault(tuple(row[name] for name in columns), []).append(row)
    return grouped


def ran_variants(manifest, summary, summary_path):
    """The variants with at least one successful run, in the host's order, each with the seeds of
    its successful runs as summary.json lists them."""
    entries = summary.get("variants")
    if not isinstance(entries, dict):
        raise run_files.input_error(f"{summary_path}: expected an object \"variants\"")
    seeds = {}
    for name in run_files.ordered_unique(run_files.manifest_variants(manifest) + sorted(entries)):
        entry = entries.get(name)
        if not isinstance(entry, dict) or not isinstance(entry.get("seeds"), list):
            continue
        if entry["seeds"]:
            seeds[name] = entry["seeds"]
    return seeds


def object_at(document, key):
    """document[key] when it is a JSON object, else an empty one."""
    value = document.get(key)
    return value if isinstance(value, dict) else {}


def choose_baseline(requested, manifest, variants, manifest_path):
    named = requested if requested is not None else manifest.get("baseline")
    # A resolved manifest may carry the key without a value.
    if named not in (None, ""):
        if named not in variants:
            where = "--baseline" if requested is not None else f"{manifest_path}: \"baseline\""
            raise run_files.input_error(f"{where} names '{named}', which is not a variant with a "
                                   f"successful run (variants: {', '.join(variants) or 'none'})")
        return named
    return "base" if "base" in variants else next(iter(variants))


def acquisition_group(summary, summary_path, seeds, steps, events, phase=None):
    """The acquisition step of each event per seed, from summary.json: over the whole run, or with
    `phase` over that phase's evaluations alone, counted from its first step. `steps` gives each
    variant's length (of the run, or of the phase), the value of a seed that never acquires."""
    window = object_at(summary, "acquisition").get("window", "?")
    needed = object_at(summary, "acquisition").get("needed", "?")

    def events_of(variant):
        entry = summary["variants"][variant]
        return object_at(entry, "events") if phase is None else object_at(object_at(object_at(entry, "phases"), phase),
                                                                           "events")
    metrics = []
    for event in events:
        values, censored = {}, {}
        for variant, variant_seeds in seeds.items():
            entry = object_at(events_of(variant), event)
            if not entry:
                continue
            per_seed = object_at(entry, "acquisition_step").get("per_seed")
            if not isinstance(per_seed, list) or len(per_seed) != len(variant_seeds):
                raise run_files.input_error(f"{summary_path}: variant {variant}, event {event}: "
                                       "per_seed does not match the variant's seeds")
            values[variant] = [(str(seed), float(steps[variant]) if step is None else float(step))
                               for seed, step in zip(variant_seeds, per_seed)]
            censored[variant] = sum(step is None for step in per_seed)
        if values:
            metrics.append(metric(event, run_files.event_label(event), values, censored))
    span = "run" if phase is None else "phase"
    lengths = sorted(set(steps.values()))
    length = f"{lengths[0]:,} steps" if len(lengths) == 1 else f"its variant's number of steps in the {span}"
    line = (lengths[0], f"{span} length (never acquired)") if len(lengths) == 1 else None
    scope = "" if phase is None else (f"Over the evaluations of phase {phase} alone, counted from the "
                                      f"phase's first step. ")
    return metric_group(
        "acquisition-step" if phase is None else f"phase-{run_files.file_safe(phase)}-acquisition-step",
        "Acquisition step" if phase is None else f"Phase {phase}: acquisition step", "training steps", "lower",
        f"{scope}The acquisition step of an event is the first evaluation from which the event is "
        f"achieved in at least {needed} of {window} evaluations (summary.json). A seed that never "
        f"acquires it counts as the {span} length ({length}); the column \"never\" counts those "
        f"seeds, whose true value is larger. Lower is better.",
        0, "never", metrics, line)


def achievement_group(evaluation, seeds, events):
    by_run = group_rows(evaluation, "variant", "seed", "event")
    metrics = []
    for event in events:
        values = {}
        for variant, variant_seeds in seeds.items():
            per_seed = []
            for seed in map(str, variant_seeds):
                rows = by_run.get((variant, seed, event))
                if rows:
                    final = sorted(rows, key=lambda row: row["step"])[-FINAL_EVALUATIONS:]
                    per_seed.append((seed, sum(row["achieved"] for row in final) / len(final)))
            if per_seed:
                values[variant] = per_seed
        if values:
            metrics.append(metric(event, run_files.event_label(event), values))
    return metric_group(
        "achievement-rate", "Final achievement rate", "share of evaluations", "higher",
        f"The final achievement rate of an event is the share of a seed's last "
        f"{FINAL_EVALUATIONS} evaluations (evaluation.csv) in which the event occurred within "
        f"the horizon. Higher is better.",
        3, None, metrics)


def late_episodes(episodes, seeds, steps):
    """Per variant, (seed, episodes) for each seed whose episodes that start at or after
    T - floor(T / 10) hold a step or more."""
    by_run = group_rows(episodes, "variant", "seed")
    late = {}
    for variant, variant_seeds in seeds.items():
        start = steps[variant] - steps[variant] // LATE_DIVISOR
        for seed in map(str, variant_seeds):
            rows = [row for row in by_run.get((variant, seed), []) if row["start_step"] >= start]
            if sum(row["steps"] for row in rows) > 0:
                late.setdefault(variant, []).append((seed, rows))
    return late


def late_return_group(late):
    values = {variant: [(seed, RETURN_PER_STEPS * sum(row["return_ext"] for row in rows)
                         / sum(row["steps"] for row in rows)) for seed, rows in runs]
              for variant, runs in late.items()}
    metrics = [metric("late-return", "last tenth of the run", values)] if values else []
    return metric_group(
        "extrinsic-return", "Late extrinsic return", f"return per {RETURN_PER_STEPS:,} steps",
        "higher",
        f"The late extrinsic return of a seed is {RETURN_PER_STEPS:,} x the sum of return_ext over "
        f"the episodes that start in the last tenth of the run (at or after step "
        f"T - floor(T/{LATE_DIVISOR}), T its number of steps; episodes.csv), divided by the sum "
        f"of their steps: the extrinsic reward per {RETURN_PER_STEPS:,} steps late in the run. "
        f"Higher is better.",
        2, None, metrics)


def reward_interval_group(late):
    values, censored = {}, {}
    for variant, runs in late.items():
        values[variant], censored[variant] = [], 0
        for seed, rows in runs:
            rewarded = sum(row["return_ext"] > 0 for row in rows)
            late_steps = sum(row["steps"] for row in rows)
            values[variant].append((seed, late_steps / max(rewarded, 1)))
            censored[variant] += rewarded == 0
    rewarded_anywhere = any(censored[variant] < len(runs) for variant, runs in late.items())
    metrics = [metric("steps-between-rewards", "last tenth of the run", values, censored)] \
        if rewarded_anywhere else []
    return metric_group(
        "steps-between-rewards", "Steps between extrinsic rewards", "steps per reward", "lower",
        "The steps between extrinsic rewards of a seed are the steps of the episodes that start "
        "in the last tenth of the run divided by the number of those episodes whose extrinsic "
        "return is positive, each counting as one reward (exact when the reward ends the "
        "episode, as the playroom's monkey does by default). A seed without such an episode "
        "counts as the steps of its late episodes; the column \"unrewarded\" counts those seeds, "
        "whose true value is at least that. Lower is better.",
        1, "unrewarded", metrics)


def occupancy_groups(occupancy, seeds):
    """One group per feature of occupancy.csv, one metric per value the feature takes."""
    by_run = group_rows(occupancy, "variant", "seed", "feature")
    groups = []
    for feature in run_files.ordered_unique(row["feature"] for row in occupancy):
        levels = numeric_order(run_files.ordered_unique(row["value"] for row in occupancy
                                                   if row["feature"] == feature))
        shares = {}
        for variant, variant_seeds in seeds.items():
            for seed in map(str, variant_seeds):
                steps_at = {}
                for row in by_run.get((variant, seed, feature), []):
                    steps_at[row["value"]] = steps_at.get(row["value"], 0.0) + row["steps"]
                total = sum(steps_at.values())
                if total > 0:
                    shares.setdefault(variant, []).append(
                        (seed, {level: steps_at.get(level, 0.0) / total for level in levels}))
        metrics = [metric(level, f"{feature} = {level}",
                          {variant: [(seed, share[level]) for seed, share in runs]
                           for variant, runs in shares.items()})
                   for level in levels]
        groups.append(metric_group(
            f"occupancy-{run_files.file_safe(feature)}", f"Share of late steps by {feature}",
            "share of late steps", None,
            f"The share of a seed's late steps (the late part of the run as occupancy.csv "
            f"records it) spent with {feature} at each value: its steps at the value divided by "
            f"its steps at all values. No value is better: only the share is reported.",
            3, None, metrics))
    return groups


def phase_groups(summary, summary_path, seeds, baseline, manifest):
    """For each phase of a development (summary.json's "phases"), over the variants that have a
    phase of that name: the acquisition step of each event counted from the phase's first step,
    the steps to the phase's first extrinsic reward, and its extrinsic reward per 1,000 steps over
    its last tenth. Against the comparison's baseline when it has the phase, else the first
    variant that has it."""
    phases_of = {variant: object_at(summary["variants"][variant], "phases") for variant in seeds}
    # In the order the manifest lists them (summary.json's objects are sorted by name).
    listed = [phase.get("name") for variant in seeds
              for phase in run_files.variant_settings(manifest, variant).get("phases") or []
              if isinstance(phase, dict)]
    names = [name for name in run_files.ordered_unique(listed + [name for variant in seeds for name in phases_of[variant]])
             if any(name in phases_of[variant] for variant in seeds)]
    groups = []
    for name in names:
        having = {variant: variant_seeds for variant, variant_seeds in seeds.items()
                  if isinstance(phases_of[variant].get(name), dict)}
        phase = {variant: phases_of[variant][name] for variant in having}
        steps = {variant: positive_int(phase[variant].get("steps")) for variant in having}
        if None in steps.values():
            raise run_files.input_error(f"{summary_path}: phase {name} has no positive \"steps\"")
        common = {"variants": list(having), "baseline": baseline if baseline in having else next(iter(having))}
        events = {variant: object_at(phase[variant], "events") for variant in having}
        if any(object_at(entry, "final").get("evaluations_per_seed")
               for entries in events.values() for entry in entries.values() if isinstance(entry, dict)):
            # (A phase without evaluations has nothing to acquire.)
            acquisition = acquisition_group(summary, summary_path, having, steps,
                                            run_files.ordered_unique([e for entries in events.values() for e in entries]),
                                            phase=name)
            groups.append(dataclasses.replace(acquisition, **common))
        first, first_censored, late = {}, {}, {}
        for variant, variant_seeds in having.items():
            extrinsic = object_at(phase[variant], "extrinsic")
            per_seed = object_at(extrinsic, "first_reward_step").get("per_seed")
            rates = object_at(extrinsic, "late_reward_per_1000_steps").get("per_seed")
            if not isinstance(per_seed, list) or not isinstance(rates, list) \
                    or len(per_seed) != len(variant_seeds) or len(rates) != len(variant_seeds):
                raise run_files.input_error(f"{summary_path}: variant {variant}, phase {name}: the extrinsic "
                                       "reward's per_seed does not match the variant's seeds")
            first[variant] = [(str(seed), float(steps[variant]) if step is None else float(step))
                              for seed, step in zip(variant_seeds, per_seed)]
            first_censored[variant] = sum(step is None for step in per_seed)
            late[variant] = [(str(seed), float(rate)) for seed, rate in zip(variant_seeds, rates)]
        if any(first_censored[variant] < len(having[variant]) for variant in having):
            groups.append(metric_group(
                f"phase-{run_files.file_safe(name)}-first-reward", f"Phase {name}: first extrinsic reward",
                "training steps", "lower",
                f"The steps into phase {name} up to the first step whose extrinsic reward (the "
                "world's, or the phase's task's) is positive (summary.json). A seed that never earns "
                "one counts as the phase's length; the column \"never\" counts those seeds. Lower "
                "is better.",
                0, "never", [metric("first-reward", "first reward", first, first_censored)], **common))
        if not any(value != 0 for runs in late.values() for _, value in runs):
            continue  # a phase without extrinsic reward, such as play in the dark
        groups.append(metric_group(
            f"phase-{run_files.file_safe(name)}-late-reward", f"Phase {name}: late extrinsic reward",
            f"reward per {RETURN_PER_STEPS:,} steps", "higher",
            f"The extrinsic reward of the last tenth of phase {name}, per {RETURN_PER_STEPS:,} steps "
            "(summary.json). Higher is better.",
            2, None, [metric("late-reward", "last tenth of the phase", late)], **common))
    return groups


def estimate(group, item, baseline, seed, resamples):
    """Per variant: the seeds and their values, the IQM with its interval and, when the group has
    a better direction and the variant is not the baseline, P(beats baseline) with its interval."""
    result = {}
    reference = [value for _, value in item.values.get(baseline, [])]
    for variant, per_seed in item.values.items():
        values = [value for _, value in per_seed]
        entry = {"n": len(values), "seeds": [seed_id for seed_id, _ in per_seed],
                 "values": values, "iqm": float(interquartile_mean(values)),
                 "ci": iqm_interval(values, random_stream(seed, "iqm", group.key, item.key,
                                                          variant), resamples)}
        if group.censored_label is not None:
            entry["censored"] = int(item.censored.get(variant, 0))
        if group.better is not None:
            if variant == baseline or not reference:
                entry["p_beats_baseline"], entry["p_ci"] = None, None
            else:
                entry["p_beats_baseline"] = float(probability_of_improvement(values, reference,
                                                                             group.better))
                entry["p_ci"] = improvement_interval(
                    values, reference, group.better,
                    random_stream(seed, "improvement", group.key, item.key, variant, baseline),
                    resamples)
        result[variant] = entry
    return result


def number(value, decimals):
    # Without thousands separators, so the commas inside an interval stay unambiguous; a value
    # that rounds to zero shows no sign.
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def markdown_report(context, groups, results):
    baseline = context["baseline"]
    seeds = context["seeds"]
    counts = sorted({len(variant_seeds) for variant_seeds in seeds.values()})
    lines = [
        f"# Comparison of the variants of {context['name']}",
        "",
        f"Variants: {', '.join(seeds)}; baseline: **{baseline}**. Seeds per variant: "
        + (f"{counts[0]}." if len(counts) == 1 else
           ", ".join(f"{variant} {len(variant_seeds)}" for variant, variant_seeds in seeds.items())
           + "."),
        "",
        "Every number is computed over seeds with the methods of rliable (Agarwal et al. 2021, "
        "\"Deep reinforcement learning at the edge of the statistical precipice\"):",
        "",
        "- **IQM**, the interquartile mean: the mean of a variant's values once the floor(n/4) "
        "lowest and the floor(n/4) highest of its n seeds are dropped "
        "(`scipy.stats.trim_mean(values, 0.25)`).",
        f"- **[95% CI]**: the 2.5th and 97.5th percentiles of the IQM over "
        f"{context['resamples']:,} bootstrap samples of the seeds, drawn with replacement "
        f"(bootstrap seed {context['bootstrap_seed']}).",
        f"- **P(beats {baseline})**: over every pair of a seed of the variant and a seed of "
        f"{baseline}, the share of pairs where the variant's value is the better one, a tie "
        "counting one half; its interval resamples both sets of seeds independently. 0.5 means "
        "neither is better.",
        "- **seeds**: the variant's seeds with a value for the metric.",
        "",
        "Every seed's value is in comparison.json.",
        "",
    ]
    for group in groups:
        baseline = baseline_of(context, group)
        lines += [f"## {group.title}", "", group.definition, ""]
        if group.baseline is not None:
            lines += [f"Variants: {', '.join(variants_of(context, group))}; baseline: **{baseline}**.", ""]
        lines += [f"![{group.title}](figures/compare-{group.key}.png)", ""]
        header = ["variant", "IQM [95% CI]"]
        if group.better is not None:
            header.append(f"P(beats {baseline}) [95% CI]")
        header.append("seeds")
        if group.censored_label is not None:
            header.append(group.censored_label)
        for item in group.metrics:
            lines += [f"### {group.title}: {item.label}", "",
                      "| " + " | ".join(header) + " |",
                      "| --- |" + " ---: |" * (len(header) - 1)]
            estimates = results[group.key][item.key]
            for variant in variants_of(context, group):
                entry = estimates.get(variant)
                if entry is None:
                    cells = [variant, "no data"] + ([""] if group.better is not None else []) \
                        + ["0"] + ([""] if group.censored_label is not None else [])
                    lines.append("| " + " | ".join(cells) + " |")
                    continue
                low, high = entry["ci"]
                cells = [f"**{variant}**" if variant == baseline else variant,
                         f"{number(entry['iqm'], group.decimals)} "
                         f"[{number(low, group.decimals)}, {number(high, group.decimals)}]"]
                if group.better is not None:
                    if variant == baseline:
                        cells.append("baseline")
                    elif entry["p_beats_baseline"] is None:
                        cells.append(f"no data for {baseline}")
                    else:
                        p_low, p_high = entry["p_ci"]
                        cells.append(f"{entry['p_beats_baseline']:.2f} "
                                     f"[{p_low:.2f}, {p_high:.2f}]")
                cells.append(str(entry["n"]))
                if group.censored_label is not None:
                    cells.append(str(entry["censored"]))
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def json_report(context, groups, results):
    return {
        "name": context["name"],
        "baseline": context["baseline"],
        "variants": list(context["seeds"]),
        "method": {
            "iqm": "scipy.stats.trim_mean(values, 0.25) over seeds",
            "interval": "percentile bootstrap over seeds",
            "percentiles": list(INTERVAL_PERCENTILES),
            "resamples": context["resamples"],
            "bootstrap_seed": context["bootstrap_seed"],
            "p_beats_baseline": "mean over pairs of seeds of [better] + 0.5 [equal]",
        },
        "groups": [{
            "id": group.key, "title": group.title, "unit": group.unit, "better": group.better,
            "definition": group.definition, "baseline": baseline_of(context, group),
            "metrics": [{"id": item.key, "label": item.label,
                         "variants": results[group.key][item.key]} for item in group.metrics],
        } for group in groups],
    }


def write_text(path, text):
    """Writes `text` to `path` atomically (run_files.write_atomically), and prints the path."""
    run_files.write_atomically(path, lambda stream: stream.write(text), binary=False)
    print(path)


def draw_group(context, group, results, folder):
    """The IQM of every variant with its interval, one cluster of variants per metric."""
    import imrl_plot as plot
    plt = plot.plt
    variants = variants_of(context, group)
    clusters = len(group.metrics)
    width = min(18.0, max(6.5, 4.5 + 0.6 * clusters + 0.22 * clusters * len(variants)))
    fig, ax = plt.subplots(figsize=(width, 4.8), layout="constrained")
    ax.spines["top"].set_visible(False)
    ax.spines["right"].set_visible(False)
    ax.grid(True, axis="y", color="0.9", linewidth=0.6)
    ax.set_axisbelow(True)
    extra_handles = []
    if group.reference_line is not None:
        value, label = group.reference_line
        ax.axhline(value, color="0.6", linewidth=0.8, linestyle=(0, (4, 3)))
        extra_handles.append(plot.Line2D([], [], color="0.6", linewidth=0.8,
                                         linestyle=(0, (4, 3)), label=label))
    spread = min(0.8 / len(variants), 0.16)
    offsets = (np.arange(len(variants)) - (len(variants) - 1) / 2) * spread
    for index, variant in enumerate(variants):
        points = [(position + offsets[index], results[group.key][item.key][variant])
                  for position, item in enumerate(group.metrics)
                  if variant in results[group.key][item.key]]
        if not points:
            continue
        colour = plot.EVENT_COLOURS[index % len(plot.EVENT_COLOURS)]
        marker = plot.EVENT_MARKERS[index % len(plot.EVENT_MARKERS)]
        x = [position for position, _ in points]
        # Lines from bound to bound rather than error bars: a percentile interval need not hold
        # the IQM, and error bars cannot show that.
        lows, highs = zip(*(entry["ci"] for _, entry in points))
        ax.vlines(x, lows, highs, color=colour, linewidth=1.6)
        label = f"{variant} (baseline)" if variant == baseline_of(context, group) else variant
        ax.plot(x, [entry["iqm"] for _, entry in points], linestyle="none", marker=marker,
                markersize=6, color=colour, label=label)
    crowded = clusters > 6
    ax.set_xticks(range(clusters), [item.label for item in group.metrics],
                  rotation=30 if crowded else 0, ha="right" if crowded else "center")
    ax.set_xlim(-0.6, clusters - 0.4)
    ax.set_ylabel(group.unit)
    better = {"lower": "; lower is better", "higher": "; higher is better"}.get(group.better, "")
    ax.set_title(f"{context['name']} \u2014 {group.title}\n"
                 f"IQM over seeds and 95% bootstrap confidence interval{better}", fontsize=10.5)
    plot.place_legend(ax, extra_handles)
    plot.write_figure(fig, folder, f"compare-{group.key}")


def estimate_and_draw(context, group, folder):
    """The estimates of every metric of `group` (by metric key), its figure drawn."""
    results = {item.key: estimate(group, item, baseline_of(context, group),
                                  context["bootstrap_seed"], context["resamples"])
               for item in group.metrics}
    draw_group(context, group, {group.key: results}, folder)
    return results


def prepare(run_dir, baseline, resamples, bootstrap_seed):
    """The comparison's context, metric groups and summary.json, from the run directory's files."""
    manifest_path = os.path.join(run_dir, "manifest.resolved.json")
    summary_path = os.path.join(run_dir, "summary.json")
    manifest = run_files.read_manifest(run_dir)
    summary = read_json_object(summary_path)
    evaluation = run_files.read_table(os.path.join(run_dir, "evaluation.csv"),
                                 run_files.EVALUATION_COLUMNS, {"step", "steps", "achieved"})
    episodes = run_files.read_table(os.path.join(run_dir, "episodes.csv"), EPISODE_COLUMNS,
                               {"start_step", "steps", "return_ext"})
    occupancy_path = os.path.join(run_dir, "occupancy.csv")
    occupancy = run_files.read_table(occupancy_path, OCCUPANCY_COLUMNS, {"steps"}) \
        if os.path.exists(occupancy_path) else []

    seeds = ran_variants(manifest, summary, summary_path)
    if not seeds:
        raise run_files.input_error(f"{summary_path}: no variant has a successful run")
    steps = {}
    for variant in seeds:
        steps[variant] = positive_int(summary["variants"][variant].get("steps")) \
            or positive_int(run_files.variant_settings(manifest, variant).get("steps")) \
            or positive_int(summary.get("steps"))
        if steps[variant] is None:
            raise run_files.input_error(f"{manifest_path}: variant {variant} has no positive "
                                   "\"steps\"")
    summary_events = [event for variant in seeds
                      for event in object_at(summary["variants"][variant], "events")]
    # The host writes evaluation rows in catalogue order; summary.json sorts the events by name.
    events = run_files.ordered_unique([row["event"] for row in evaluation] + summary_events)
    late = late_episodes(episodes, seeds, steps)
    # Without evaluations (evaluation disabled) there is nothing to acquire or achieve, and in a
    # world without extrinsic reward every return is zero: such groups would only say so at length.
    groups = [acquisition_group(summary, summary_path, seeds, steps, events),
              achievement_group(evaluation, seeds, events)] if evaluation else []
    if any(row["return_ext"] != 0 for row in episodes):
        groups += [late_return_group(late), reward_interval_group(late)]
    groups.append(option_use.compare_group(run_dir, seeds, metric, metric_group))
    run_baseline = choose_baseline(baseline, manifest, seeds, manifest_path)
    groups = [group for group in groups if group is not None and group.metrics] \
        + occupancy_groups(occupancy, seeds) \
        + [group for group in phase_groups(summary, summary_path, seeds, run_baseline, manifest)
           if group.metrics]
    context = {
        "name": str(manifest.get("name", os.path.basename(os.path.abspath(run_dir)))),
        "baseline": run_baseline,
        "seeds": seeds,
        "resamples": resamples,
        "bootstrap_seed": bootstrap_seed,
    }
    return context, groups, summary


def compare_run(run_dir, baseline, resamples, bootstrap_seed):
    arguments = (run_dir, baseline, resamples, bootstrap_seed)
    if "imrl_plot" in sys.modules:  # loaded already (--start-on-stdin)
        context, groups, summary = prepare(*arguments)
    else:
        # Reading the files and loading matplotlib take about half a second each: the files are
        # read in a forked process meanwhile.
        with multiprocessing.get_context("fork").Pool(1) as pool:
            pending = pool.apply_async(prepare, arguments)
            import imrl_plot  # noqa: F401
            context, groups, summary = pending.get()
    import imrl_plot as plot
    plt = plot.plt
    figures = os.path.join(run_dir, "figures")
    run_files.make_output_folder(figures)
    plt.rcParams["svg.hashsalt"] = "imrl"  # stable element ids, so reruns give identical SVGs
    plt.rcParams["svg.fonttype"] = "none"  # text stays text: searchable and editable
    # Each group is estimated where its figure is drawn: the bootstrap is a third of the script's
    # time, and every estimate has random streams of its own, so that where it is computed does
    # not change it. Both grow with the group's metrics, the costliest first.
    results = dict(zip((group.key for group in groups),
                       plot.draw_all([(estimate_and_draw, (context, group, figures))
                                      for group in groups],
                                     [len(group.metrics) for group in groups])))
    drawn = {f"compare-{group.key}" for group in groups}
    sensitivity_section, sensitivity_json = sensitivity.report(context, groups, results, summary,
                                                               figures)
    # A figure of an earlier comparison whose metric group is gone now would contradict the report.
    for name in sorted(os.listdir(figures)):
        stem, extension = os.path.splitext(name)
        if stem.startswith("compare-") and extension in (".png", ".svg") and stem not in drawn:
            os.remove(os.path.join(figures, name))
    report = json_report(context, groups, results)
    if sensitivity_json:
        report["sensitivity"] = sensitivity_json
    write_text(os.path.join(run_dir, "comparison.json"),
               json.dumps(report, indent=2, allow_nan=False) + "\n")
    write_text(os.path.join(run_dir, "comparison.md"),
               markdown_report(context, groups, results)
               + (f"\n{sensitivity_section}" if sensitivity_section else ""))


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog=PROGRAM, description="Compare the variants of a run directory over seeds.")
    parser.add_argument("run_dir", metavar="RUN_DIR", help="the run directory the host wrote")
    parser.add_argument("--baseline", metavar="VARIANT",
                        help="the variant the others are compared with (default: the manifest's "
                        "\"baseline\", else base, else the first variant)")
    parser.add_argument("--resamples", metavar="N", type=int, default=RESAMPLES,
                        help=f"bootstrap samples per interval (default: {RESAMPLES})")
    parser.add_argument("--bootstrap-seed", metavar="S", type=int, default=BOOTSTRAP_SEED,
                        help=f"seed of the bootstrap's random streams (default: {BOOTSTRAP_SEED})")
    parser.add_argument("--start-on-stdin", action="store_true",
                        help="load the libraries, then wait for a line on standard input before "
                        "reading the run directory; end quietly if the input ends first")
    args = parser.parse_args(argv)
    if args.resamples < 1:
        parser.error("--resamples must be positive")
    if args.bootstrap_seed < 0:
        parser.error("--bootstrap-seed must not be negative")
    if args.start_on_stdin:
        import imrl_plot as plot
        if not plot.wait_for_start():
            return 0
    try:
        if not os.path.isdir(args.run_dir):
            raise run_files.input_error(f"missing run directory {args.run_dir}")
        compare_run(args.run_dir, args.baseline, args.resamples, args.bootstrap_seed)
    except run_files.input_error as error:
        print(f"{PROGRAM}: {error}", file=sys.stderr)
        return INPUT_ERROR_STATUS
    except run_files.output_error as error:
        print(f"{PROGRAM}: {error}", file=sys.stderr)
        return run_files.OUTPUT_ERROR_STATUS
    finally:
        if args.start_on_stdin:
            import imrl_plot as plot
            plot.end_partner()
    return 0


if __name__ == "__main__":
    status = main()
    # Every file is written and closed: the interpreter's teardown of matplotlib's objects (about
    # a tenth of a second) is skipped.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
