#!/usr/bin/python3
"""Runs a small real experiment with the octane CLI and checks scripts/plot_experiment.py on it:
every figure in PNG and PDF, the runs taken from experiment.json (a stale run folder is left
out), actuator limits read, legends in numeric order, a family in distinct colours and line
styles, a note when two runs' curves coincide, and a clear message for a bad folder.
Exit code 77 (CTest: skipped) when this Python has no matplotlib.

Usage: plot_experiment_test.py OCTANE_BINARY SCRIPTS_DIR
"""

import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile

CONFIG = """
[experiment]
name = "limited"
duration = 2.0
dt = 0.05
x0 = [1.0, 0.0]

[model]
type = "double_integrator"
input_lower = [-0.5]
input_upper = [inf]

[plant]
saturate_inputs = true

[[controllers]]
type = "lqr"
name = "LQR"
clip_to_limits = false
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]

[[controllers]]
type = "qlpv_nmpc"
name = "NMPC N20"
horizon = 20
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]

[[controllers]]
type = "qlpv_nmpc"
name = "NMPC N5"
horizon = 5
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]

[[controllers]]
type = "qlpv_nmpc"
name = "NMPC N5 again"
horizon = 5
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]
"""


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def main():
    if importlib.util.find_spec("matplotlib") is None or importlib.util.find_spec("numpy") is None:
        print("matplotlib or numpy not available for", sys.executable, "- skipped")
        return 77
    octane, scripts = sys.argv[1], sys.argv[2]
    sys.path.insert(0, scripts)
    import octane_plots as op
    import plot_experiment

    work = tempfile.mkdtemp(prefix="octane_plot_experiment_")
    try:
        config = os.path.join(work, "limited.toml")
        with open(config, "w") as f:
            f.write(CONFIG)
        subprocess.run([octane, "run", config, "--output", work], check=True,
                       stdout=subprocess.DEVNULL)
        results = os.path.join(work, "limited")
        # A folder an earlier run of the experiment left behind: not listed, never drawn.
        shutil.copytree(os.path.join(results, "LQR"), os.path.join(results, "old_controller"))

        exp = op.Experiment(results, "test")
        names = sorted(r.name for r in exp.runs)
        check(names == ["LQR", "NMPC N20", "NMPC N5", "NMPC N5 again"], f"runs: {names}")
        check(exp.input_limits(["force"]) == {"force": (-0.5, None)},
              f"limits: {exp.input_limits(['force'])}")
        check(plot_experiment.split_columns(exp.runs[0]) ==
              (["position", "velocity"], ["force"]), "columns")

        ordered = sorted(["NMPC N5", "NMPC N20", "NMPC N10", "LQR"], key=op.natural_key)
        check(ordered == ["LQR", "NMPC N5", "NMPC N10", "NMPC N20"], f"order: {ordered}")

        runs = sorted(exp.runs, key=lambda r: op.natural_key(r.name))
        st = op.styles(runs)
        # NMPC N5 and NMPC N20 are one family (names equal but for numbers): one hue in two
        # shades and two line styles; "NMPC N5 again" is another family, another colour.
        family = [s for s in st if s["label"] in ("NMPC N5", "NMPC N20")]
        colours = {s["color"] for s in family}
        dashes = {s["linestyle"] for s in family}
        check(len(colours) == 2 and len(dashes) == 2, f"family styles: {family}")
        check(len({s["color"] for s in st}) == len(st), f"colours: {st}")

        per_run = [[r.column("position")] for r in runs]
        note = op.coincidence_note([r.name for r in runs], per_run)
        check(note is not None and "NMPC N5 = NMPC N5 again" in note, f"note: {note}")
        check("NMPC N20" not in note and "LQR" not in note, f"note: {note}")

        out = os.path.join(work, "figures")
        check(plot_experiment.main([results, out]) == 0, "plot_experiment failed")
        for stem in ("states", "inputs", "errors"):
            for fmt in ("png", "pdf"):
                path = os.path.join(out, f"{stem}.{fmt}")
                check(os.path.isfile(path) and os.path.getsize(path) > 5000, f"missing {path}")

        # The LQR commands beyond the limit; the plant applies the clipped input.
        lqr = next(r for r in exp.runs if r.name == "LQR")
        check(lqr.column("force")[0] < -1.0 and lqr.column("force_applied")[0] == -0.5,
              "applied input")

        for bad, expected in ((os.path.join(work, "nowhere"), "does not exist"),
                              (work, "no <run>/trajectory.csv")):
            try:
                plot_experiment.main([bad, out])
                raise AssertionError(f"expected an error for {bad}")
            except SystemExit as e:
                check(expected in str(e), f"message for {bad}: {e}")
        try:
            plot_experiment.main([results, out, "--states", "angle"])
            raise AssertionError("expected an error for an unknown state")
        except SystemExit as e:
            check("no state called angle" in str(e) and "position" in str(e), f"message: {e}")
        try:
            plot_experiment.main([results, out, "--formats", "gif"])
            raise AssertionError("expected an error for an unknown format")
        except SystemExit as e:
            check("--formats" in str(e), f"message: {e}")
        print("plot_experiment: all checks passed")
        return 0
    except AssertionError as e:
        print("FAILED:", e)
        return 1
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
