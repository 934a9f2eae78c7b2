#!/usr/bin/python3
"""Plots the paper's figures from an octane experiment folder (docs/experiments.md, "Rover analysis").

Usage: /usr/bin/python3 scripts/plot_paper.py RESULTS/EXPERIMENT OUTPUT_DIR
           [--joint-limits 300 300 300 300 100 100 100] [--wheel-limit 10]
           [--formats png,pdf] [--no-generic]

The rover's extension of scripts/plot_experiment.py: RESULTS/EXPERIMENT is the folder `octane run`
writes, each run with trajectory.csv (the harness) and signals.csv (the rover analysis); the runs
drawn are the ones its experiment.json lists. Controllers share axes, one colour per controller
family (LS black, OCA blue, OCA-box green, NMPC yellow as in the paper, DMS red), runs of one
family in distinct shades and line styles, legends in numeric order within a family. Writes into
OUTPUT_DIR, each as PNG (dpi 150) and PDF (--formats), the generic figures of plot_experiment.py
(states, inputs, errors; --no-generic leaves them out) and:
  fig4_joint_torques.png  joints 3-5 of both arms (Figure 4a-f)
  fig4_contact.png        contact force and moment norms per arm and the squeeze part (4g-i)
  fig4_rover.png          rover F_x, F_y, M_z per rover (4j-m)
  fig4_wheel_torques.png  minimum-norm wheel torques
  fig6_joints.png         joint angles of both arms (Figure 6)
  fig7_rover.png          rover x, y, psi (Figure 7)
  fig8_wheels.png         wheel angles (Figure 8)
  tracking.png            load position and orientation error
Torques and forces drawn are the commanded ones (the controllers' outputs; the generic inputs
figure shows the applied ones). Actuator limits are dashed lines. Needs Debian's
python3-matplotlib (and numpy).
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import octane_plots as op  # noqa: E402
import plot_experiment  # noqa: E402
from octane_plots import np, plt  # noqa: E402

WHAT = "plot_paper"
SIDES = ("L", "R")
DEFAULT_JOINT_LIMITS = [300.0, 300.0, 300.0, 300.0, 100.0, 100.0, 100.0]
DEFAULT_WHEEL_LIMIT = 10.0

# Colours by controller family (the paper draws NMPC in yellow); families are matched on the
# lower-cased name, the most specific first.
FAMILY_COLOURS = [
    ("nmpc", "#F2B701"),
    ("dms", "#D62728"),
    ("oca-box", "#2CA02C"),
    ("oca_box", "#2CA02C"),
    ("ocabox", "#2CA02C"),
    ("oca", "#1F77B4"),
]
LS_COLOUR = "#333333"
OTHER_COLOURS = ["#9467BD", "#8C564B", "#E377C2", "#17BECF", "#BCBD22", "#7F7F7F"]


def family_colour(name, others):
    lower = name.lower()
    for key, colour in FAMILY_COLOURS:
        if key in lower:
            return colour
    words = lower.replace("-", " ").replace("_", " ").split()
    if lower.startswith("ls") or "ls" in words or "least" in lower or "non-optimal" in lower:
        return LS_COLOUR
    if name not in others:
        others[name] = OTHER_COLOURS[len(others) % len(OTHER_COLOURS)]
    return others[name]


def family_rank(name):
    """Plot and legend order: LS, OCA, OCA-box, NMPC, DMS, then anything else."""
    order = [LS_COLOUR, "#1F77B4", "#2CA02C", "#F2B701", "#D62728"]
    colour = family_colour(name, {})
    return order.index(colour) if colour in order else len(order)


def paper_family(name):
    """The family of a run: its colour class, so NMPC N5 and NMPC N10 plain are one family."""
    colour = family_colour(name, {})
    return colour if colour in (LS_COLOUR, "#1F77B4", "#2CA02C", "#F2B701", "#D62728") else \
        op.family_of(name)


def styles(runs):
    return op.styles(runs, colour_of=lambda n: family_colour(n, {}), family=paper_family)


def column(table, name, what):
    if name not in table:
        raise op.PlotError(f"plot_paper: column '{name}' missing from {what}")
    return table[name]


def input_series(run, name):
    """An input held over [t_k, t_k+1): the last sample repeats u_{N-1} for a step plot."""
    t = run.trajectory["t"]
    u = column(run.trajectory, name, f"{run.folder}/trajectory.csv").copy()
    if len(u) > 1 and math.isnan(u[-1]):
        u[-1] = u[-2]
    return t, u


def limit_lines(ax, limit, data_peak):
    """Dashed lines at +-limit, in view only when the data comes within half of the limit (the
    panel title states the limit either way, so the curves keep their scale)."""
    if limit is not None and data_peak >= 0.5 * limit:
        for sign in (1.0, -1.0):
            ax.axhline(sign * limit, color="#B22222", linestyle="--", linewidth=1.0)


FORMATS = op.DEFAULT_FORMATS


def finish(fig, axes, runs_styles, title, stem, note=None):
    """Legend in the runs' order (families as in the paper, numbers in numeric order)."""
    extra = [{"color": op.LIMIT_COLOUR, "linestyle": "--", "label": note}] if note else []
    return op.finish(fig, axes, runs_styles, title, stem, FORMATS, extra=extra,
                     sort_legend=False)


def fig_joint_torques(runs, st, limits, out):
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    for r, side in enumerate(SIDES):
        for c, joint in enumerate((3, 4, 5)):
            ax = axes[r, c]
            peak = 0.0
            for run, s in zip(runs, st):
                t, u = input_series(run, f"arm {side} joint {joint} torque")
                ax.plot(t, u, drawstyle="steps-post", **s)
                peak = max(peak, np.nanmax(np.abs(u)))
            limit_lines(ax, limits[joint - 1], peak)
            ax.set_title(f"arm {side} joint {joint} torque (limit ±{limits[joint - 1]:g} N m)",
                         fontsize=11)
            ax.set_ylabel("torque (N m)")
            if r == 1:
                ax.set_xlabel("t (s)")
    return finish(fig, axes, st, "Joint torques (Figure 4a-f)",
                  os.path.join(out, "fig4_joint_torques"), "actuator limit")


def with_signals(runs, st):
    pairs = [(run, s) for run, s in zip(runs, st) if run.signals is not None]
    for run in runs:
        if run.signals is None:
            print(f"plot_paper: {run.folder} has no signals.csv; left out of the signal figures",
                  file=sys.stderr)
    return pairs


def signal(run, name):
    return column(run.signals, name, f"{run.folder}/signals.csv")


def fig_contact(runs, st, out):
    pairs = with_signals(runs, st)
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    for r in range(2):  # arm L and arm R on one scale
        axes[r, 1].sharey(axes[r, 0])
    for run, s in pairs:
        t = run.signals["t"]
        for c, side in enumerate(SIDES):
            axes[0, c].plot(t, signal(run, f"F_norm.{side}"), **s)
            axes[1, c].plot(t, signal(run, f"N_norm.{side}"), **s)
        # In the null space of the grasp map F_int,R = -F_int,L, so one force curve suffices.
        axes[0, 2].plot(t, signal(run, "squeeze_F_norm.L"), **s)
        axes[1, 2].plot(t, signal(run, "squeeze_N_norm.L"), **s)
        dotted = dict(s, linestyle=":", label=None)
        axes[1, 2].plot(t, signal(run, "squeeze_N_norm.R"), **dotted)
    for c, side in enumerate(SIDES):
        axes[0, c].set_title(f"contact force |F_{side}| (arm {side})")
        axes[0, c].set_ylabel("force (N)")
        axes[1, c].set_title(f"contact moment |N_{side}| (arm {side})")
        axes[1, c].set_ylabel("moment (N m)")
    axes[0, 2].set_title("squeeze force |F_int| (arm L = arm R)")
    axes[0, 2].set_ylabel("force (N)")
    axes[1, 2].set_title("squeeze moment |N_int| (L solid, R dotted)")
    axes[1, 2].set_ylabel("moment (N m)")
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    return finish(fig, axes, [s for _, s in pairs],
                  "Contact wrenches on the load and their internal part (Figure 4g-i)",
                  os.path.join(out, "fig4_contact"))


def fig_rover(runs, st, out):
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    parts = (("force x", "F_x", "force (N)"), ("force y", "F_y", "force (N)"),
             ("moment z", "M_z", "moment (N m)"))
    for r, side in enumerate(SIDES):
        for c, (name, symbol, unit) in enumerate(parts):
            ax = axes[r, c]
            for run, s in zip(runs, st):
                t, u = input_series(run, f"rover {side} {name}")
                ax.plot(t, u, drawstyle="steps-post", **s)
            ax.set_title(f"rover {side} {symbol} (rover frame)")
            ax.set_ylabel(unit)
            if r == 1:
                ax.set_xlabel("t (s)")
    return finish(fig, axes, st, "Rover control forces and moments (Figure 4j-m)",
                  os.path.join(out, "fig4_rover"))


def fig_wheel_torques(runs, st, wheel_limit, out):
    pairs = with_signals(runs, st)
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.5), sharex=True, sharey=True)
    peak = 0.0
    for run, s in pairs:
        t = run.signals["t"]
        n = len(t) - 1  # the last sample repeats the last input
        for r, side in enumerate(SIDES):
            for w in range(4):
                tau = signal(run, f"wheel_torque.{side}{w + 1}")
                axes[r, w].plot(t, tau, drawstyle="steps-post", **s)
                peak = max(peak, np.nanmax(np.abs(tau[:max(n, 1)])))
    for r, side in enumerate(SIDES):
        for w in range(4):
            ax = axes[r, w]
            limit_lines(ax, wheel_limit, peak)
            ax.set_title(f"rover {side} wheel {w + 1} (limit ±{wheel_limit:g} N m)", fontsize=11)
            if w == 0:
                ax.set_ylabel("torque (N m)")
            if r == 1:
                ax.set_xlabel("t (s)")
    return finish(fig, axes, [s for _, s in pairs], "Minimum-norm wheel torques",
                  os.path.join(out, "fig4_wheel_torques"), "actuator limit")


def reference_style():
    return {"color": "#000000", "linestyle": ":", "linewidth": 1.0, "label": "reference"}


def plot_state(ax, runs, st, name, scale=1.0):
    for run, s in zip(runs, st):
        ax.plot(run.trajectory["t"], scale * column(run.trajectory, name, run.folder), **s)
    ref = runs[0].trajectory.get(name + "_ref")
    if ref is not None and not np.all(np.isnan(ref)):
        ax.plot(runs[0].trajectory["t"], scale * ref, **reference_style())


def has_reference(runs, names):
    return any(runs[0].trajectory.get(n + "_ref") is not None for n in names)


def fig_joints(runs, st, out):
    fig, axes = plt.subplots(7, 2, figsize=(11, 15), sharex=True)
    deg = 180.0 / math.pi
    names = []
    for c, side in enumerate(SIDES):
        for j in range(7):
            name = f"arm {side} joint {j + 1}"
            names.append(name)
            ax = axes[j, c]
            plot_state(ax, runs, st, name, deg)
            ax.set_title(f"arm {side} joint {j + 1}", fontsize=10)
            ax.set_ylabel("angle (deg)")
        axes[6, c].set_xlabel("t (s)")
    legend = st + ([reference_style()] if has_reference(runs, names) else [])
    return finish(fig, axes, legend, "Joint angles of both arms (Figure 6)",
                  os.path.join(out, "fig6_joints"))


def fig_rover_pose(runs, st, out):
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    deg = 180.0 / math.pi
    names = []
    for r, side in enumerate(SIDES):
        for c, (part, unit, scale) in enumerate((("x", "m", 1.0), ("y", "m", 1.0),
                                                 ("psi", "deg", deg))):
            name = f"rover {side} {part}"
            names.append(name)
            ax = axes[r, c]
            plot_state(ax, runs, st, name, scale)
            ax.set_title(f"rover {side} {part}")
            ax.set_ylabel(f"{part} ({unit})")
            if r == 1:
                ax.set_xlabel("t (s)")
    legend = st + ([reference_style()] if has_reference(runs, names) else [])
    return finish(fig, axes, legend, "Rover positions and orientations (Figure 7)",
                  os.path.join(out, "fig7_rover"))


def fig_wheels(runs, st, out):
    pairs = with_signals(runs, st)
    fig, axes = plt.subplots(2, 4, figsize=(15, 6.5), sharex=True)
    for run, s in pairs:
        t = run.signals["t"]
        for r, side in enumerate(SIDES):
            for w in range(4):
                axes[r, w].plot(t, signal(run, f"wheel_angle.{side}{w + 1}"), **s)
    for r, side in enumerate(SIDES):
        for w in range(4):
            axes[r, w].set_title(f"rover {side} wheel {w + 1}")
            if w == 0:
                axes[r, w].set_ylabel("wheel angle (rad)")
            if r == 1:
                axes[r, w].set_xlabel("t (s)")
    return finish(fig, axes, [s for _, s in pairs], "Wheel angles of both rovers (Figure 8)",
                  os.path.join(out, "fig8_wheels"))


def fig_tracking(runs, st, out):
    pairs = with_signals(runs, st)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), sharex=True)
    names = ("load_error_position", "load_error_angle")
    series = [[signal(run, n) for n in names] for run, _ in pairs]
    # Errors of good controllers differ by orders of magnitude: a log axis keeps all readable.
    # Exact zeros (the first sample) are left out of it, and the axis spans at most 6 decades
    # below the largest error so that round-off at the start does not set the scale.
    for a, ax in enumerate(axes):
        values = np.concatenate([v[a] for v in series]) if series else np.array([])
        positive = values[values > 0]
        log = positive.size > 0 and positive.max() > 0
        for (run, s), v in zip(pairs, series):
            y = np.where(v[a] > 0, v[a], np.nan) if log else v[a]
            ax.plot(run.signals["t"], y, **s)
        if log:
            ax.set_yscale("log")
            ax.set_ylim(bottom=max(positive.min(), 1e-6 * positive.max()) / 2)
    axes[0].set_title("load position error |p - p_d|")
    axes[0].set_ylabel("error (m)")
    axes[1].set_title("load orientation error |log(R_d R^T)|")
    axes[1].set_ylabel("error (rad)")
    for ax in axes:
        ax.set_xlabel("t (s)")
    return finish(fig, axes, [s for _, s in pairs], "Load pose tracking error",
                  os.path.join(out, "tracking"))


def main(argv=None):
    global FORMATS
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="experiment results folder (holding experiment.json)")
    parser.add_argument("output", help="folder for the figures (created)")
    parser.add_argument("--joint-limits", type=float, nargs=7, default=DEFAULT_JOINT_LIMITS,
                        metavar="N_M", help="joint torque limits 1..7 (default: docs/system.md)")
    parser.add_argument("--wheel-limit", type=float, default=DEFAULT_WHEEL_LIMIT, metavar="N_M",
                        help="wheel torque limit (default: 10)")
    parser.add_argument("--formats", default="png,pdf", help="comma-separated: png, pdf, svg")
    parser.add_argument("--no-generic", action="store_true",
                        help="leave out the generic states/inputs/errors figures")
    args = parser.parse_args(argv)
    FORMATS = op.parse_formats(args.formats)

    experiment = op.Experiment(args.results, WHAT)
    runs = sorted(experiment.runs, key=lambda r: (family_rank(r.name), op.natural_key(r.name)))
    os.makedirs(args.output, exist_ok=True)
    st = styles(runs)
    written = []
    if not args.no_generic:
        written += plot_experiment.make_figures(experiment, args.output, FORMATS, runs, st)
    for paths in (
        fig_joint_torques(runs, st, args.joint_limits, args.output),
        fig_contact(runs, st, args.output),
        fig_rover(runs, st, args.output),
        fig_wheel_torques(runs, st, args.wheel_limit, args.output),
        fig_joints(runs, st, args.output),
        fig_rover_pose(runs, st, args.output),
        fig_wheels(runs, st, args.output),
        fig_tracking(runs, st, args.output),
    ):
        written += paths
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
