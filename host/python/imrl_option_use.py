"""Option use, from the options learner's reports in a run directory (learner.csv and
learner_options.csv, which the host writes from learner::report() after every evaluation and at
the end of training). imrl_plot.py draws its figure and imrl_compare.py adds its metric group;
both import this module from the folder they are in.

  figure fig4-option-use[-<variant>]: per event, between consecutive reports, the share of the
      behaviour's decisions that chose the event's option (its invocations over the decisions) and
      the share of training steps taken inside it (its steps executed, as the option or through
      the options it called, over the steps): median and interquartile band over seeds.
  metric group option-use: per event, the same two shares over the whole run (the last report).

A run directory without learner_options.csv (a learner without options) has neither.
"""

import os

import numpy as np

import imrl_results as run_files

SCALAR_COLUMNS = ("variant", "seed", "step", "steps", "decisions")
OPTION_COLUMNS = ("variant", "seed", "step", "event", "invocations", "steps_executed")


def read_reports(run_dir):
    """(learner rows, option rows) from the run directory, or None without options."""
    options_path = os.path.join(run_dir, "learner_options.csv")
    scalars_path = os.path.join(run_dir, "learner.csv")
    if not os.path.exists(options_path) or not os.path.exists(scalars_path):
        return None
    # The runs of other learners (another variant's) leave these columns empty: they have no
    # options.
    scalars = []
    for row in run_files.read_table(scalars_path, SCALAR_COLUMNS, {"step"}):
        try:
            row["steps"], row["decisions"] = float(row["steps"]), float(row["decisions"])
        except ValueError:
            continue
        scalars.append(row)
    options = run_files.read_table(options_path, OPTION_COLUMNS, {"step", "invocations", "steps_executed"})
    return scalars, options


def shares_over_time(scalars, options, variant):
    """Per event: the report steps and, per seed, the shares of decisions and of steps between
    each report and the one before (NaN where the interval had no decision)."""
    totals = {}
    for row in scalars:
        if row["variant"] == variant:
            totals.setdefault(row["seed"], {})[row["step"]] = (row["decisions"], row["steps"])
    counts = {}
    for row in options:
        if row["variant"] == variant:
            counts.setdefault(row["event"], {}).setdefault(row["seed"], {})[row["step"]] = \
                (row["invocations"], row["steps_executed"])
    result = {}
    for event, by_seed in counts.items():
        steps = sorted({step for seed_totals in totals.values() for step in seed_totals})
        chosen = np.full((len(totals), len(steps)), np.nan)
        inside = np.full((len(totals), len(steps)), np.nan)
        for i, (seed, seed_totals) in enumerate(sorted(totals.items())):
            before = (0.0, 0.0, 0.0, 0.0)
            for j, step in enumerate(steps):
                if step not in seed_totals:
                    continue
                decisions, taken = seed_totals[step]
                # An option that did not exist yet has been used 0 times.
                invocations, executed = by_seed.get(seed, {}).get(step, (0.0, 0.0))
                if decisions > before[0]:
                    chosen[i, j] = (invocations - before[2]) / (decisions - before[0])
                if taken > before[1]:
                    inside[i, j] = (executed - before[3]) / (taken - before[1])
                before = (decisions, taken, invocations, executed)
        result[event] = (steps, chosen, inside)
    return result


def draw_figure(context, variant, stem):
    """Figure 4 for one variant, when the run directory has option reports (context's
    "option_reports", which gives read_reports' result); returns whether it was drawn."""
    import imrl_plot as plot
    plt = plot.plt
    reports = context["option_reports"]()
    if reports is None:
        return False
    scalars, options = reports
    by_event = shares_over_time(scalars, options, variant)
    seeds = run_files.ordered_unique(row["seed"] for row in scalars if row["variant"] == variant)
    fig, axes = plt.subplots(1, 2, figsize=(13.0, 4.8), layout="constrained", sharex=True)
    titles = ("share of behaviour decisions that chose the option",
              "share of training steps taken inside the option")
    events = run_files.ordered_unique(context["events"] + list(by_event))
    for panel, (ax, title) in enumerate(zip(axes, titles)):
        plot.style_axes(ax)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("training steps")
        ax.set_ylim(0, 1.0)
        if not by_event:
            plot.note_no_data(ax, "no options")
        for index, event in enumerate(events):
            if event not in by_event:
                continue
            steps, chosen, inside = by_event[event]
            values = (chosen, inside)[panel]
            if np.all(np.isnan(values)):
                continue
            quartiles = np.nanpercentile(values, (25, 50, 75), axis=0)
            colour = plot.EVENT_COLOURS[index % len(plot.EVENT_COLOURS)]
            ax.fill_between(steps, quartiles[0], quartiles[2], color=colour, alpha=0.18,
                            linewidth=0)
            ax.plot(steps, quartiles[1], color=colour, linewidth=1.5,
                    label=run_files.event_label(event))
        top = max([1e-3] + [np.nanmax(np.nanpercentile((c, s)[panel], 75, axis=0))
                            for _, c, s in by_event.values()
                            if not np.all(np.isnan((c, s)[panel]))])
        ax.set_ylim(0, min(1.0, top * 1.1))
    axes[0].set_ylabel("share between consecutive reports")
    plot.place_legend(axes[1], [plot.Patch(color="0.5", alpha=0.25, label="interquartile range")])
    fig.suptitle(f"{context['name']} \u2014 {variant}\noption use: median and interquartile range "
                 f"over {plot.seed_count(seeds)}", fontsize=10.5)
    plot.write_figure(fig, context["out"], stem)
    return True


def compare_group(run_dir, seeds, metric, metric_group):
    """The option-use metric group (imrl_compare's metric and metric_group classes), or None
    without option reports."""
    reports = read_reports(run_dir)
    if reports is None:
        return None
    scalars, options = reports
    last = {}
    for row in scalars:
        key = (row["variant"], row["seed"])
        if key not in last or row["step"] > last[key]["step"]:
            last[key] = row
    final = {}
    for row in options:
        key = (row["variant"], row["seed"])
        if key in last and row["step"] == last[key]["step"]:
            final[(row["variant"], row["seed"], row["event"])] = row
    events = run_files.ordered_unique(row["event"] for row in options)
    metrics = []
    for event in events:
        for kind, label, column, total in (
                ("chosen", "chosen by the behaviour", "invocations", "decisions"),
                ("inside", "steps inside", "steps_executed", "steps")):
            values = {}
            for variant, variant_seeds in seeds.items():
                per_seed = []
                for seed in map(str, variant_seeds):
                    run = last.get((variant, seed))
                    if run is None or run[total] <= 0:
                        continue
                    row = final.get((variant, seed, event))
                    per_seed.append((seed, (row[column] if row else 0.0) / run[total]))
                if per_seed:
                    values[variant] = per_seed
            if values:
                metrics.append(metric(f"{event}-{kind}", f"{run_files.event_label(event)}: {label}",
                                      values))
    return metric_group(
        "option-use", "Option use", "share", None,
        "Over the whole run (the learner's last report, learner.csv and learner_options.csv): "
        "\"chosen by the behaviour\" is the share of the behaviour's decisions (steps on which no "
        "option was running) that started the event's option; \"steps inside\" is the share of "
        "training steps taken while the option ran, itself or through an option it called. An "
        "option never formed counts 0. No value is better: only the share is reported.",
        3, None, metrics)
