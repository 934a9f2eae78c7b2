#!/usr/bin/python3
"""Runs scripts/plot_paper.py on a small generated experiment folder and checks every figure is
written. Exit code 77 (CTest: skipped) when this Python has no matplotlib.

Usage: plot_paper_test.py PLOT_SCRIPT [WORK_DIR [STEPS]]   (WORK_DIR kept when given)
"""

import csv
import importlib.util
import math
import os
import shutil
import sys
import tempfile

SIDES = ("L", "R")
CONTROLLERS = ("LS", "OCA", "OCA-box", "qLPV-NMPC", "DMS-Ipopt")
FIGURES = ("fig4_joint_torques.png", "fig4_contact.png", "fig4_rover.png",
           "fig4_wheel_torques.png", "fig6_joints.png", "fig7_rover.png", "fig8_wheels.png",
           "tracking.png")


def state_names():
    q = []
    for s in SIDES:
        q += [f"rover {s} x", f"rover {s} y", f"rover {s} psi"]
        q += [f"arm {s} joint {j}" for j in range(1, 8)]
    return q + [n + " rate" for n in q]


def input_names():
    u = []
    for s in SIDES:
        u += [f"rover {s} force x", f"rover {s} force y", f"rover {s} moment z"]
        u += [f"arm {s} joint {j} torque" for j in range(1, 8)]
    return u


def signal_names():
    """The header of writeRoverSignalsCsv (rover_analysis.hpp)."""
    wrench = ["N_x", "N_y", "N_z", "F_x", "F_y", "F_z"]
    h = ["t"]
    h += [f"Q_{s}.{p}" for s in SIDES for p in wrench]
    h += [f"F_norm.{s}" for s in SIDES] + [f"N_norm.{s}" for s in SIDES]
    h += [f"squeeze_{s}.{p}" for s in SIDES for p in wrench]
    h += [f"squeeze_F_norm.{s}" for s in SIDES] + [f"squeeze_N_norm.{s}" for s in SIDES]
    h += [f"wheel_torque.{s}{w}" for s in SIDES for w in range(1, 5)]
    h += [f"wheel_angle.{s}{w}" for s in SIDES for w in range(1, 5)]
    for name in ("rover_force", "rover_moment", "tau_norm"):
        h += [f"{name}.{s}" for s in SIDES]
    pose = ["load_x", "load_y", "load_z", "load_rx", "load_ry", "load_rz"]
    h += pose + [p + "_ref" for p in pose]
    return h + ["load_error_position", "load_error_angle", "closure_residual"]


def smooth(t, duration=8.0):
    tau = min(max(t / duration, 0.0), 1.0)
    return tau ** 3 * (10 - 15 * tau + 6 * tau * tau)


def fake_value(name, t, c, k):
    """A plausible, controller-dependent signal: scale 1 for LS down to 0.6 for DMS."""
    scale = 1.0 - 0.1 * c
    wobble = math.sin(1.3 * t + 0.7 * k) * scale
    if "torque" in name and "wheel" not in name:
        limit = 300.0 if any(f"joint {j} " in name + " " for j in (1, 2, 3, 4)) else 100.0
        return 0.6 * limit * wobble + (30.0 * math.sin(7 * t) if c == 0 else 0.0)
    if "force" in name:
        return 80.0 * wobble
    if "moment" in name:
        return 20.0 * wobble
    if name.endswith("psi"):
        return (math.pi / 2 if " L " in name else -math.pi / 2) + 0.35 * smooth(t)
    if name.endswith(" x") or name.endswith(" y"):
        return (1.0 if name.endswith("x") else 0.5) * smooth(t) + (-2.2 if " L " in name else 2.2)
    if "rate" in name:
        return 0.1 * math.cos(t + k) * scale
    return 1.4 + 0.3 * math.sin(0.4 * t + k) * smooth(t) * (1.0 + 0.02 * c)


def write_run(folder, c, steps, dt):
    os.makedirs(folder, exist_ok=True)
    xs, us = state_names(), input_names()
    with open(os.path.join(folder, "trajectory.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t"] + xs + [x + "_ref" for x in xs] + us + [u + "_ref" for u in us] +
                   ["status", "iterations", "residual"])
        for k in range(steps + 1):
            t = k * dt
            row = [t] + [fake_value(n, t, c, i) for i, n in enumerate(xs)]
            row += [fake_value(n, t, 0, i) * 1.0 for i, n in enumerate(xs)]
            if k < steps:
                row += [fake_value(n, t, c, i) for i, n in enumerate(us)] + [0.0] * len(us)
                row += ["success", 1, 0.0]
            else:  # the harness leaves the inputs of the last sample empty
                row += [""] * (2 * len(us) + 3)
            w.writerow(row)
    names = signal_names()
    with open(os.path.join(folder, "signals.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for k in range(steps + 1):
            t = k * dt
            row = []
            for i, n in enumerate(names):
                if n == "t":
                    v = t
                elif n.startswith("wheel_angle"):
                    v = (3.0 + i % 4) * smooth(t) * (1 if "L" in n else -1)
                elif n.startswith("wheel_torque"):
                    v = 12.0 * math.sin(t + i) * (1.0 - 0.1 * c)
                elif n.startswith("load_error"):
                    v = (1e-2 if "position" in n else 5e-3) * 10 ** (-c * 0.5) * (
                        0.2 + smooth(t) * (1 - smooth(t)) * 4) if k > 0 else 0.0
                elif "norm" in n:
                    base = 60.0 if "F_norm" in n else 15.0
                    v = base * (1.0 - 0.15 * c) * (1.2 + math.sin(0.8 * t + i))
                    if n.startswith("squeeze"):
                        v *= 0.3 if c != 0 else 0.01
                else:
                    v = math.sin(t + i)
                row.append(v)
            w.writerow(row)


def make_fake_results(folder, steps=40, dt=0.25):
    for c, name in enumerate(CONTROLLERS):
        write_run(os.path.join(folder, name.replace(" ", "_")), c, steps, dt)


def main():
    if importlib.util.find_spec("matplotlib") is None or importlib.util.find_spec("numpy") is None:
        print("matplotlib or numpy not available for", sys.executable, "- skipped")
        return 77
    script = sys.argv[1]
    keep = len(sys.argv) > 2
    work = sys.argv[2] if keep else tempfile.mkdtemp(prefix="octane_plot_paper_")
    steps = int(sys.argv[3]) if len(sys.argv) > 3 else 12
    results, out = os.path.join(work, "results"), os.path.join(work, "figures")
    try:
        make_fake_results(results, steps=steps, dt=10.0 / steps)
        spec = importlib.util.spec_from_file_location("plot_paper", script)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        # The paper's own figures; the generic ones have their own test (tests/scripts).
        if module.main([results, out, "--formats", "png", "--no-generic"]) != 0:
            print("plot_paper returned non-zero")
            return 1
        missing = [f for f in FIGURES if not os.path.isfile(os.path.join(out, f)) or
                   os.path.getsize(os.path.join(out, f)) < 10000]
        if missing:
            print("figures missing or empty:", missing)
            return 1
        # A folder without runs is an error with a message, not a traceback.
        empty = os.path.join(work, "empty")
        os.makedirs(empty, exist_ok=True)
        try:
            module.main([empty, out])
            print("expected an error for a folder without runs")
            return 1
        except SystemExit as e:
            if "no <run>/trajectory.csv" not in str(e):
                print("unexpected message:", e)
                return 1
        print("all", len(FIGURES), "figures written to", out)
        return 0
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
