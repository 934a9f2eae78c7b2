#!/usr/bin/env python3
"""Writes experiments/configs/data/cartpole_tracking.csv, the reference of
experiments/configs/cartpole_tracking.toml: the cart moves out and back twice,

    p(t) = A (1 - cos(2 pi t / T)) / 2,   dp/dt = A pi / T sin(2 pi t / T),

with A = 0.5 m and T = 4 s, sampled every 0.1 s over 8 s, while the pole stays upright (angle and
rate 0). The motion starts and ends at rest, so its first point is an equilibrium (an LQR can be
linearised there) and holding its last point is consistent. No input column: the feed-forward is
zero, the controllers' feedback does the work.

Usage: /usr/bin/python3 scripts/make_cartpole_tracking_csv.py [OUTPUT]
"""
import math
import sys

AMPLITUDE = 0.5  # m
PERIOD = 4.0  # s
DURATION = 8.0  # s
STEP = 0.1  # s


def main() -> None:
    out = sys.argv[1] if len(sys.argv) > 1 else "experiments/configs/data/cartpole_tracking.csv"
    rows = ["t,cart position,pole angle,cart velocity,pole angular velocity"]
    n = round(DURATION / STEP)
    for k in range(n + 1):
        t = k * STEP
        w = 2.0 * math.pi / PERIOD
        p = AMPLITUDE * (1.0 - math.cos(w * t)) / 2.0
        v = AMPLITUDE * w / 2.0 * math.sin(w * t)
        rows.append(f"{t:.1f},{p:.9f},0,{v:.9f},0")
    with open(out, "w", encoding="utf-8") as f:
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
