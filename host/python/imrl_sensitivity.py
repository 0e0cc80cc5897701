"""Sensitivity of a comparison's metrics to the parameters of a manifest's sweep, for
imrl_compare.py.

The host records, in summary.json, for each variant that is a point of the sweep the variant it
is combined with ("over": "base" or a named variant) and the point's values ("point": pointer ->
value). For each such variant of the base or of a named variant, and each metric of the
comparison, this module gives:
  - the IQM with its 95% interval (imrl_compare's, over the variant's seeds) of every point,
    against each swept parameter's values, one line per value of the other parameters: one figure
    per metric group, figures/sensitivity-<group>[-<variant>].png and .svg, beside the compare-*
    ones;
  - for metrics where a value is better, the best point (highest or lowest IQM; the first in the
    sweep's order among equal ones) and the points statistically indistinguishable from it: those
    for which the 95% percentile bootstrap interval of IQM(point) - IQM(best), over the seeds both
    have resampled together (the points share each seed's random streams, so the comparison is
    paired), holds 0.
"""

import json
import os

import numpy as np

import imrl_compare as compare
import imrl_results as run_files

FIGURE_PREFIX = "sensitivity-"


def sweeps(summary, seeds):
    """Per variant swept over ("base" or a named variant), in the host's order: the swept
    pointers, sorted as the host sorts them, and the points [(variant, {pointer: value})] of the
    variants in `seeds` (those with a successful run), in the host's order."""
    found = {}
    for variant in seeds:
        entry = summary["variants"].get(variant, {})
        point = entry.get("point")
        if isinstance(point, dict) and point and isinstance(entry.get("over"), str):
            found.setdefault(entry["over"], []).append((variant, point))
    return {over: {"pointers": sorted(points[0][1]), "points": points} for over, points in found.items()}


def parameter_label(pointer, pointers):
    """The pointer's last key when no other swept pointer ends in it, else the whole pointer."""
    last = pointer.rsplit("/", 1)[-1]
    return last if sum(other.rsplit("/", 1)[-1] == last for other in pointers) == 1 else pointer


def value_text(value):
    return json.dumps(value) if not isinstance(value, str) else value


def distinct_values(points, pointer):
    """The values the sweep gives `pointer`: in increasing order when all are numbers, else in the
    order of the points."""
    values = []
    for _, point in points:
        if point[pointer] not in values:
            values.append(point[pointer])
    numbers = all(isinstance(value, (int, float)) and not isinstance(value, bool)
                  for value in values)
    return sorted(values) if numbers else values


def paired_difference_interval(values, reference, rng, resamples):
    """The percentile bootstrap interval of IQM(values) - IQM(reference), both lists of
    (seed, value), over the seeds both hold, resampled together; None without a common seed."""
    by_seed = dict(reference)
    common = [(value, by_seed[seed]) for seed, value in values if seed in by_seed]
    if not common:
        return None
    x, y = (np.asarray(column, dtype=float) for column in zip(*common))
    samples = rng.integers(0, len(common), size=(resamples, len(common)))
    return compare.percentile_interval(compare.interquartile_mean(x[samples])
                                       - compare.interquartile_mean(y[samples]))


def best_point(group, item, points, estimates, bootstrap_seed, resamples):
    """The best point of one metric and the points indistinguishable from it, or None when no
    value is better or no point has data."""
    ranked = [variant for variant, _ in points if variant in estimates]
    if group.better is None or not ranked:
        return None
    sign = 1.0 if group.better == "higher" else -1.0
    best = max(ranked, key=lambda variant: sign * estimates[variant]["iqm"])
    alike = []
    for variant in ranked:
        if variant == best:
            continue
        interval = paired_difference_interval(
            item.values[variant], item.values[best],
            compare.random_stream(bootstrap_seed, "sensitivity", group.key, item.key, variant, best),
            resamples)
        if interval is not None and interval[0] <= 0.0 <= interval[1]:
            alike.append(variant)
    return {"variant": best, "iqm": estimates[best]["iqm"], "ci": estimates[best]["ci"],
            "indistinguishable": alike, "compared": len(ranked) - 1}


def analyse(context, groups, results, summary):
    """The sensitivity of every metric, per variant swept over; [] without a sweep."""
    analyses = []
    for over, sweep in sweeps(summary, context["seeds"]).items():
        entry = {"over": over, "parameters": sweep["pointers"],
                 "points": [{"variant": variant, "values": point}
                            for variant, point in sweep["points"]],
                 "groups": []}
        for group in groups:
            metrics = []
            for item in group.metrics:
                estimates = results[group.key][item.key]
                metrics.append({
                    "id": item.key, "label": item.label,
                    "best": best_point(group, item, sweep["points"], estimates,
                                       context["bootstrap_seed"], context["resamples"])})
            entry["groups"].append({"id": group.key, "metrics": metrics})
        analyses.append(entry)
    return analyses


def figure_stem(analysis, group, analyses):
    alone = len(analyses) == 1 and analysis["over"] == "base"
    return FIGURE_PREFIX + group.key + ("" if alone else f"-{run_files.file_safe(analysis['over'])}")


def cell(estimate, decimals):
    if estimate is None:
        return "no data"
    low, high = estimate["ci"]
    return (f"{compare.number(estimate['iqm'], decimals)} "
            f"[{compare.number(low, decimals)}, {compare.number(high, decimals)}]")


def point_table(analysis, group, item, estimates, best):
    """A grid for two parameters (rows the first's values, columns the second's), else one row per
    point; the best point in bold."""
    pointers = analysis["parameters"]
    points = [(point["variant"], point["values"]) for point in analysis["points"]]
    labels = [parameter_label(pointer, pointers) for pointer in pointers]

    def shown(variant):
        text = cell(estimates.get(variant), group.decimals)
        return f"**{text}**" if best is not None and variant == best["variant"] else text

    if len(pointers) == 2:
        rows, columns = (distinct_values(points, pointer) for pointer in pointers)
        at = {(value_text(point[pointers[0]]), value_text(point[pointers[1]])): variant
              for variant, point in points}
        lines = ["| " + f"{labels[0]} \\ {labels[1]} | "
                 + " | ".join(value_text(value) for value in columns) + " |",
                 "| --- |" + " ---: |" * len(columns)]
        for row in rows:
            cells = [shown(at[(value_text(row), value_text(column))])
                     if (value_text(row), value_text(column)) in at else ""
                     for column in columns]
            lines.append(f"| {value_text(row)} | " + " | ".join(cells) + " |")
        return lines
    lines = ["| " + " | ".join(labels) + " | IQM [95% CI] |",
             "| " + "--- | " * len(labels) + "---: |"]
    for variant, point in points:
        lines.append("| " + " | ".join(value_text(point[pointer]) for pointer in pointers)
                     + f" | {shown(variant)} |")
    return lines


def markdown(context, groups, results, analyses):
    """The report's sensitivity section: '' without a sweep."""
    if not analyses:
        return ""
    lines = ["## Sensitivity", "",
             "Each metric's IQM [95% CI] at every point of the sweep (the tables above, arranged by "
             "the swept parameters). Where a value is better, the best point is in bold, and "
             "\"indistinguishable\" counts the other points whose difference from it is not "
             "significant: the 95% percentile bootstrap interval of IQM(point) - IQM(best), the "
             "seeds the two share resampled together (they share each seed's random streams), "
             "holds 0.", ""]
    by_group = {group.key: group for group in groups}
    for analysis in analyses:
        pointers = analysis["parameters"]
        swept = ", ".join(f"`{pointer}`" for pointer in pointers)
        title = "the base" if analysis["over"] == "base" else f"variant {analysis['over']}"
        lines += [f"### Sweep over {title}", "",
                  f"{len(analysis['points'])} points over {swept}.", ""]
        for entry in analysis["groups"]:
            group = by_group[entry["id"]]
            stem = figure_stem(analysis, group, analyses)
            lines += [f"#### {group.title} ({group.unit})", "",
                      f"![{group.title} against the swept parameters](figures/{stem}.png)", ""]
            if group.better is not None:
                lines += ["| metric | best point | IQM [95% CI] | indistinguishable |",
                          "| --- | --- | ---: | ---: |"]
                for metric in entry["metrics"]:
                    best = metric["best"]
                    if best is None:
                        continue
                    lines.append(f"| {metric['label']} | {best['variant']} | "
                                 f"{cell(best, group.decimals)} | "
                                 f"{len(best['indistinguishable'])} of {best['compared']} |")
                lines.append("")
            for item, metric in zip(group.metrics, entry["metrics"]):
                lines += [f"{group.title}: {item.label}", ""]
                lines += point_table(analysis, group, item, results[group.key][item.key],
                                     metric["best"])
                lines.append("")
    return "\n".join(lines)


def draw(context, groups, results, analyses, folder):
    """One figure per metric group and variant swept over: a row of panels per metric, a column
    per swept parameter; each panel the IQM and its interval against the parameter's values, one
    line per value of the other parameters. Returns the stems written."""
    import imrl_plot as plot
    plt = plot.plt
    drawn = set()
    for analysis in analyses:
        pointers = analysis["parameters"]
        points = [(point["variant"], point["values"]) for point in analysis["points"]]
        for group in groups:
            stem = figure_stem(analysis, group, analyses)
            rows, columns = len(group.metrics), len(pointers)
            fig, axes = plt.subplots(rows, columns, figsize=(4.6 * columns + 1.5, 2.6 * rows + 1.0),
                                     squeeze=False, layout="constrained")
            for row, item in enumerate(group.metrics):
                estimates = results[group.key][item.key]
                for column, pointer in enumerate(pointers):
                    draw_panel(axes[row][column], pointer, pointers, points, estimates)
                    axes[row][column].set_title(item.label, fontsize=9)
                    if column == 0:
                        axes[row][column].set_ylabel(group.unit, fontsize=8.5)
            better = {"lower": "; lower is better", "higher": "; higher is better"}.get(
                group.better, "")
            over = "" if analysis["over"] == "base" else f" (variant {analysis['over']})"
            fig.suptitle(f"{context['name']}{over} \u2014 {group.title} against the swept "
                         f"parameters\nIQM over seeds and 95% bootstrap confidence interval"
                         f"{better}", fontsize=10.5)
            plot.write_figure(fig, folder, stem)
            drawn.add(stem)
    return drawn


def draw_panel(ax, pointer, pointers, points, estimates):
    import imrl_plot as plot
    others = [other for other in pointers if other != pointer]
    values = distinct_values(points, pointer)
    lines = {}
    for variant, point in points:
        key = tuple(value_text(point[other]) for other in others)
        lines.setdefault(key, []).append((values.index(point[pointer]), variant))
    spread = min(0.6 / max(len(lines), 1), 0.12)
    ax.spines["top"].set_visible(False)
    ax.spines["right"].set_visible(False)
    ax.grid(True, axis="y", color="0.9", linewidth=0.6)
    ax.set_axisbelow(True)
    for index, (key, members) in enumerate(lines.items()):
        shift = (index - (len(lines) - 1) / 2) * spread
        present = [(position + shift, estimates[variant]) for position, variant in sorted(members)
                   if variant in estimates]
        if not present:
            continue
        colour = plot.EVENT_COLOURS[index % len(plot.EVENT_COLOURS)]
        x = [position for position, _ in present]
        lows, highs = zip(*(estimate["ci"] for _, estimate in present))
        ax.vlines(x, lows, highs, color=colour, linewidth=1.2)
        label = ", ".join(f"{parameter_label(other, pointers)}={text}"
                          for other, text in zip(others, key)) or None
        ax.plot(x, [estimate["iqm"] for _, estimate in present], marker="o", markersize=4,
                linewidth=1.0, color=colour, label=label)
    ax.set_xticks(range(len(values)), [value_text(value) for value in values])
    ax.set_xlim(-0.5, len(values) - 0.5)
    ax.set_xlabel(parameter_label(pointer, pointers), fontsize=8.5)
    if others:
        ax.legend(fontsize=7, frameon=False)


def report(context, groups, results, summary, folder):
    """The sensitivity of a comparison: draws its figures into `folder`, removes
    sensitivity figures of an earlier comparison that are gone, and returns the report's section
    (markdown) and comparison.json's "sensitivity" entry."""
    analyses = analyse(context, groups, results, summary)
    drawn = draw(context, groups, results, analyses, folder)
    for name in sorted(os.listdir(folder)):
        stem, extension = os.path.splitext(name)
        if stem.startswith(FIGURE_PREFIX) and extension in (".png", ".svg") and stem not in drawn:
            os.remove(os.path.join(folder, name))
    return markdown(context, groups, results, analyses), analyses
