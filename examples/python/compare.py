#!/usr/bin/env python3
"""Runs count-novelty.json (the C++ and the Python count novelty beside the paper's signal) and
plots, from the run's DataFrames, the median steps to each event over training, one line per
variant. Usage, from the repository's top folder:

    PYTHONPATH=build/python /usr/bin/python3 examples/python/compare.py [--out runs/python-count-novelty]
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import imrl

HERE = pathlib.Path(__file__).resolve().parent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/python-count-novelty")
    parser.add_argument("--seeds", type=int, default=None)
    args = parser.parse_args()

    # --isolate: each run its own process and interpreter, so the Python runs go in parallel.
    run = imrl.run(HERE / "count-novelty.json", out=args.out, seeds=args.seeds, isolate=True, force=True, plot=False)
    if not run.ok:
        print(run.runs[run.runs.status != "ok"].to_string())
        raise SystemExit(1)

    steps = run.evaluation.groupby(["variant", "event", "step"], observed=True)["steps"].median().reset_index()
    events = list(run.evaluation["event"].cat.categories)
    figure, axes = plt.subplots(1, len(events), figsize=(4 * len(events), 3.2), sharey=True, squeeze=False)
    for axis, event in zip(axes[0], events):
        for variant, rows in steps[steps.event == event].groupby("variant", observed=True):
            axis.plot(rows["step"], rows["steps"], label=variant, linewidth=1)
        axis.set_title(event)
        axis.set_xlabel("training steps")
    axes[0][0].set_ylabel("median steps to the event")
    axes[0][-1].legend(fontsize="small")
    figure.tight_layout()
    path = pathlib.Path(args.out) / "figures" / "python-compare.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120)

    final = run.evaluation[run.evaluation.step >= run.evaluation.step.max() - 20 * 250]
    print(final.groupby(["variant", "event"], observed=True)["achieved"].mean().unstack().round(2).to_string())
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
