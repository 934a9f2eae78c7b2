#!/usr/bin/python3
"""Checks scripts/plot_sweep.py: on a sweep folder written by `octane sweep` when the CLI is given
(and it has the sweep command), otherwise on a folder of the documented layout written here:
figures per swept numeric key and a Pareto plot in PNG and PDF, repetitions aggregated to their
median, the Pareto front, and clear messages for bad input.
Exit code 77 (CTest: skipped) when this Python has no matplotlib.

Usage: plot_sweep_test.py SCRIPTS_DIR [OCTANE_BINARY]
"""

import csv
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

HORIZONS = (5, 10, 20, 40)
WEIGHTINGS = ("plain", "contact")
REPEATS = 3


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def write_sweep(folder):
    """A sweep of the documented layout: two swept keys and a repetition key."""
    os.makedirs(folder, exist_ok=True)
    params = ["controllers.NMPC.horizon", "controllers.NMPC.weighting", "repeat"]
    points, rows = [], []
    for h in HORIZONS:
        for w in WEIGHTINGS:
            for r in range(REPEATS):
                pid = f"p{h}{w}{r}"
                points.append({"id": pid, "parameters": {params[0]: h, params[1]: w,
                                                         params[2]: r},
                               "status": "done", "folder": f"points/{pid}"})
                for controller in ("NMPC", "LS"):
                    error = (1e-2 / h if w == "plain" else 3e-3 / h) * (
                        1.0 if controller == "NMPC" else 50.0)
                    time = 20.0 * h * (1.0 + 0.1 * r) if controller == "NMPC" else 5.0
                    rows.append([pid, h, w, r, controller, error, time, 0])
    with open(os.path.join(folder, "sweep.json"), "w") as f:
        json.dump({"parameters": params, "repetition": "repeat", "points": points}, f)
    with open(os.path.join(folder, "table.csv"), "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["point"] + params + ["controller", "e_norm_rms", "compute_median",
                                           "failures"])
        out.writerows(rows)


REAL_SWEEP = """
[experiment]
name = "di_sweep"
duration = 1.0
dt = 0.05
x0 = [1.0, 0.0]

[model]
type = "double_integrator"
input_lower = [-2.0]
input_upper = [2.0]

[[controllers]]
type = "qlpv_nmpc"
name = "NMPC"
horizon = 5
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]

[sweep]
repetitions = 2
[[sweep.grid]]
key = "controllers[NMPC].horizon"
values = [5, 10, 20]
[[sweep.grid]]
key = "controllers[NMPC].weights.r"
values = [[0.01], [1.0]]
"""


def real_sweep(plot_sweep, octane, work):
    """A sweep the CLI ran: its layout is the one the script reads."""
    config = os.path.join(work, "di_sweep.toml")
    with open(config, "w") as f:
        f.write(REAL_SWEEP)
    out = os.path.join(work, "real")
    subprocess.run([octane, "sweep", config, "--jobs", "2", "--output", out, "-q"], check=True,
                   stdout=subprocess.DEVNULL)
    sweep = plot_sweep.Sweep(out)
    check(sweep.parameters == ["controllers[NMPC].horizon", "controllers[NMPC].weights.r"],
          f"real parameters: {sweep.parameters}")
    check(sweep.repetition is not None and sweep.rows == 12, f"real rows: {sweep.rows}")
    check(sweep.units.get("compute_median") == "us", f"units: {sweep.units}")
    figures = os.path.join(work, "real_figures")
    check(plot_sweep.main([out, figures]) == 0, "plot_sweep failed on a real sweep")
    for stem in ("metrics_vs_controllers.NMPC.horizon", "pareto"):
        path = os.path.join(figures, f"{stem}.png")
        check(os.path.isfile(path) and os.path.getsize(path) > 5000, f"missing {path}")


def main():
    if importlib.util.find_spec("matplotlib") is None or importlib.util.find_spec("numpy") is None:
        print("matplotlib or numpy not available for", sys.executable, "- skipped")
        return 77
    sys.path.insert(0, sys.argv[1])
    import plot_sweep

    work = tempfile.mkdtemp(prefix="octane_plot_sweep_")
    try:
        sweep_dir = os.path.join(work, "sweep")
        write_sweep(sweep_dir)
        sweep = plot_sweep.Sweep(sweep_dir)
        check(sweep.parameters == ["controllers.NMPC.horizon", "controllers.NMPC.weighting"],
              f"parameters: {sweep.parameters}")
        # "failures" does not vary: left out of the default metrics.
        check(plot_sweep.pick_metrics(sweep, None) == ["e_norm_rms", "compute_median"],
              f"metrics: {plot_sweep.pick_metrics(sweep, None)}")
        groups = plot_sweep.grouped(sweep, "controllers.NMPC.horizon", "compute_median")
        x, med, lo, hi = groups["NMPC, weighting=plain"]
        check(list(x) == [5, 10, 20, 40], f"x: {x}")
        check(abs(med[0] - 110.0) < 1e-9 and abs(lo[0] - 100.0) < 1e-9 and
              abs(hi[0] - 120.0) < 1e-9, f"repetitions: {med[0]}, {lo[0]}, {hi[0]}")
        check(list(groups) == ["LS, weighting=contact", "LS, weighting=plain",
                               "NMPC, weighting=contact", "NMPC, weighting=plain"],
              f"order: {list(groups)}")

        xs = plot_sweep.np.array([1.0, 2.0, 3.0, 0.5, 4.0])
        ys = plot_sweep.np.array([5.0, 1.0, 2.0, 9.0, 0.5])
        check(plot_sweep.pareto_front(xs, ys) == [3, 0, 1, 4], "pareto front")

        out = os.path.join(work, "figures")
        check(plot_sweep.main([sweep_dir, out]) == 0, "plot_sweep failed")
        for stem in ("metrics_vs_controllers.NMPC.horizon", "pareto"):
            for fmt in ("png", "pdf"):
                path = os.path.join(out, f"{stem}.{fmt}")
                check(os.path.isfile(path) and os.path.getsize(path) > 5000, f"missing {path}")

        for args, expected in (([os.path.join(work, "none"), out], "does not exist"),
                               ([work, out], "sweep.json"),
                               ([sweep_dir, out, "--metrics", "speed"], "no column speed"),
                               ([sweep_dir, out, "--error", "e_max"], "--error: no column")):
            try:
                plot_sweep.main(args)
                raise AssertionError(f"expected an error for {args}")
            except SystemExit as e:
                check(expected in str(e), f"message for {args}: {e}")
        if len(sys.argv) > 2:
            real_sweep(plot_sweep, sys.argv[2], work)
        print("plot_sweep: all checks passed")
        return 0
    except AssertionError as e:
        print("FAILED:", e)
        return 1
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
