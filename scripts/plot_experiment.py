#!/usr/bin/python3
"""Plots any octane experiment: states against references, inputs against limits, errors.

Usage: /usr/bin/python3 scripts/plot_experiment.py RESULTS/EXPERIMENT OUTPUT_DIR
           [--formats png,pdf] [--states NAME ...] [--inputs NAME ...]

RESULTS/EXPERIMENT is the folder `octane run` writes (docs/experiments.md, "Output"): the runs
drawn are the ones its experiment.json lists, so run folders left from an earlier run of the
same experiment never appear. Writes into OUTPUT_DIR, each as PNG and PDF (--formats):
  states     every state of every run against its reference (dotted black)
  inputs     the inputs the plant *applied* (after saturation: the `_applied` columns), as held
             over each sample; where a run's commanded input differs, the commanded one is drawn
             thin and dotted in the same colour; actuator limits from experiment.json dashed red
  errors     |x - x_ref| per state and the error norm, on log axes (exact zeros left out)
Runs of one family (same name but for its numbers: NMPC N5, NMPC N10) share a hue in distinct
shades and line styles; legends are in numeric order; a note under the legend names runs whose
curves coincide. --states/--inputs pick a subset by name (default: all).
Needs Debian's python3-matplotlib (and numpy).
"""

import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import octane_plots as op  # noqa: E402
from octane_plots import plt  # noqa: E402

WHAT = "plot_experiment"


def split_columns(run):
    """(states, inputs) of a trajectory.csv by its column order: t, the states, their "_ref"s,
    the inputs, their "_ref"s, the "_applied" inputs, status, iterations, residual."""
    cols = [c for c in run.trajectory if not c.endswith(":text")][1:]
    states, inputs, k = [], [], 0
    while k < len(cols) and not (cols[k].endswith("_ref") and cols[k][:-4] in states):
        states.append(cols[k])
        k += 1
    k += len(states)
    while k < len(cols) and cols[k] not in ("status", "iterations", "residual") and \
            not (cols[k].endswith("_ref") and cols[k][:-4] in inputs):
        inputs.append(cols[k])
        k += 1
    return states, inputs


def state_names(run):
    return split_columns(run)[0]


def input_names(run):
    return split_columns(run)[1]


def held(series):
    """An input held over [t_k, t_k+1): the last sample repeats u_{N-1} for a step plot."""
    u = np.array(series, dtype=float)
    if len(u) > 1 and math.isnan(u[-1]):
        u[-1] = u[-2]
    return u


def grid(n, columns=3, width=4.6, height=2.6):
    cols = max(1, min(columns, n))
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(max(width * cols, 9.0), height * rows + 1.4),
                             sharex=True, squeeze=False)
    for k in range(n, rows * cols):
        axes.flat[k].set_visible(False)
    return fig, axes


def with_unit(name, unit):
    return f"{name} ({unit})" if unit else name


def fig_states(exp, runs, st, names, out, formats, sort_legend=True):
    fig, axes = grid(len(names))
    units = exp.units("state")
    per_run = [[] for _ in runs]
    for k, name in enumerate(names):
        ax = axes.flat[k]
        for i, (run, s) in enumerate(zip(runs, st)):
            y = run.column(name)
            per_run[i].append(y)
            ax.plot(run.trajectory["t"], y, **s)
        ref = runs[0].trajectory.get(name + "_ref")
        if ref is not None and np.any(np.isfinite(ref)):
            ax.plot(runs[0].trajectory["t"], ref, **reference_style())
        ax.set_title(name, fontsize=10)
        ax.set_ylabel(units.get(name, ""))
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    note = op.coincidence_note([r.name for r in runs], per_run)
    return op.finish(fig, axes, st, "States against their references",
                     os.path.join(out, "states"), formats, extra=[reference_style()], note=note,
                     sort_legend=sort_legend)


def reference_style():
    return {"color": "#000000", "linestyle": ":", "linewidth": 1.0, "label": "reference"}


def fig_inputs(exp, runs, st, names, out, formats, sort_legend=True):
    fig, axes = grid(len(names))
    units = exp.units("input")
    limits = exp.input_limits(names)
    per_run = [[] for _ in runs]
    any_applied = all(name + "_applied" in r.trajectory for r in runs for name in names)
    any_clipped = False
    for k, name in enumerate(names):
        ax = axes.flat[k]
        for i, (run, s) in enumerate(zip(runs, st)):
            t = run.trajectory["t"]
            commanded = held(run.column(name))
            applied = held(run.trajectory[name + "_applied"]) if any_applied else commanded
            per_run[i].append(applied)
            ax.plot(t, applied, drawstyle="steps-post", **s)
            if any_applied and np.nanmax(np.abs(applied - commanded), initial=0.0) > 0.0:
                any_clipped = True
                thin = dict(s, linestyle=":", linewidth=0.9, label=None)
                ax.plot(t, commanded, drawstyle="steps-post", **thin)
        lo, hi = limits.get(name, (None, None))
        title = name
        for bound in (lo, hi):
            if bound is not None:
                ax.axhline(bound, color=op.LIMIT_COLOUR, linestyle="--", linewidth=1.0)
        if lo is not None or hi is not None:
            title += f"  [{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(units.get(name, ""))
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    extra = []
    if any(v != (None, None) for v in limits.values()):
        extra.append({"color": op.LIMIT_COLOUR, "linestyle": "--", "label": "actuator limit"})
    if any_clipped:
        extra.append({"color": "#555555", "linestyle": ":", "linewidth": 0.9,
                      "label": "commanded (where it differs)"})
    what = "Applied inputs (after saturation)" if any_applied else "Commanded inputs"
    note = op.coincidence_note([r.name for r in runs], per_run)
    return op.finish(fig, axes, st, what, os.path.join(out, "inputs"), formats, extra=extra,
                     note=note, sort_legend=sort_legend)


def fig_errors(exp, runs, st, names, out, formats, sort_legend=True):
    fig, axes = grid(len(names) + 1)
    units = exp.units("state")
    per_run = [[] for _ in runs]
    panels = [(name, with_unit(f"|{name} - ref|", units.get(name, ""))) for name in names]
    panels.append((None, "|x - x_ref| (Euclidean norm over all states)"))
    for k, (name, title) in enumerate(panels):
        ax = axes.flat[k]
        values = []
        for i, (run, s) in enumerate(zip(runs, st)):
            if name is None:
                e = np.sqrt(sum((run.column(n) - run.trajectory[n + "_ref"]) ** 2 for n in names))
            else:
                e = np.abs(run.column(name) - run.trajectory[name + "_ref"])
            per_run[i].append(e)
            values.append(e)
            ax.plot(run.trajectory["t"], np.where(e > 0, e, np.nan), **s)
        positive = np.concatenate(values)
        positive = positive[np.isfinite(positive) & (positive > 0)]
        if positive.size:
            ax.set_yscale("log")
            # At most 8 decades below the largest error, so round-off does not set the scale.
            ax.set_ylim(bottom=max(positive.min(), 1e-8 * positive.max()) / 2)
        ax.set_title(title, fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    note = op.coincidence_note([r.name for r in runs], per_run)
    return op.finish(fig, axes, st, "Tracking errors (log axes; t = 0 included where nonzero)",
                     os.path.join(out, "errors"), formats, note=note,
                     sort_legend=sort_legend)


def pick(available, wanted, kind):
    if not wanted:
        return available
    missing = [w for w in wanted if w not in available]
    if missing:
        raise op.PlotError(f"{WHAT}: --{kind}: no {kind[:-1]} called {', '.join(missing)} "
                           f"(available: {', '.join(available)})")
    return wanted


def make_figures(exp, out, formats, runs=None, styles=None, states=None, inputs=None):
    """The generic figures of an experiment; returns the files written. Model-specific scripts
    (plot_paper.py) call this with their own run order and styles and add their figures."""
    sort_legend = runs is None  # numeric order; a caller's own run order is kept
    runs = runs or sorted(exp.runs, key=lambda r: op.natural_key(r.name))
    st = styles or op.styles(runs)
    os.makedirs(out, exist_ok=True)
    s_names = pick(state_names(runs[0]), states, "states")
    u_names = pick(input_names(runs[0]), inputs, "inputs")
    written = []
    if s_names:
        written += fig_states(exp, runs, st, s_names, out, formats, sort_legend)
        written += fig_errors(exp, runs, st, s_names, out, formats, sort_legend)
    if u_names:
        written += fig_inputs(exp, runs, st, u_names, out, formats, sort_legend)
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="experiment results folder (holding experiment.json)")
    parser.add_argument("output", help="folder for the figures (created)")
    parser.add_argument("--formats", default="png,pdf", help="comma-separated: png, pdf, svg")
    parser.add_argument("--states", nargs="+", metavar="NAME", help="states to draw (default all)")
    parser.add_argument("--inputs", nargs="+", metavar="NAME", help="inputs to draw (default all)")
    args = parser.parse_args(argv)
    exp = op.Experiment(args.results, WHAT)
    for path in make_figures(exp, args.output, op.parse_formats(args.formats),
                             states=args.states, inputs=args.inputs):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
