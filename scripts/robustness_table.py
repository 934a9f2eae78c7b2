#!/usr/bin/env python3
"""Robustness tables of a fault sweep: each metric as one controller x fault table.

Reads SWEEP_DIR/table.csv (one row per (point, controller), as `octane sweep` writes it; the swept
axis is the column named by --axis, "fault" by default) and prints, for every metric column (or
those given with --metrics), a Markdown table with the controllers as rows and the axis values as
columns, in the order they first appear. With --output FILE it also writes the tables there
(written aside, then renamed).

    /usr/bin/python3 scripts/robustness_table.py results/paper_robustness
"""
import argparse
import csv
import math
import os
import sys


def short(text):
    try:
        x = float(text)
    except ValueError:
        return text
    if math.isnan(x):
        return "-"
    if x == 0.0:
        return "0"
    if x == int(x) and abs(x) < 1e6:
        return str(int(x))
    return f"{x:.3g}"


def pivot(rows, axis, metric):
    controllers, values, cells = [], [], {}
    for row in rows:
        c, v = row["controller"], row[axis]
        if c not in controllers:
            controllers.append(c)
        if v not in values:
            values.append(v)
        cells[(c, v)] = row[metric]
    lines = ["| controller | " + " | ".join(values) + " |",
             "|---|" + "---:|" * len(values)]
    for c in controllers:
        lines.append("| " + c + " | " + " | ".join(short(cells.get((c, v), "nan")) for v in values) + " |")
    return "\n".join(lines)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir")
    parser.add_argument("--axis", default="fault")
    parser.add_argument("--metrics", nargs="*")
    parser.add_argument("--output")
    args = parser.parse_args(argv)
    path = os.path.join(args.sweep_dir, "table.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"robustness_table: cannot read {path}: {e.strerror}")
    if not rows:
        sys.exit(f"robustness_table: {path}: no rows (is the sweep complete?)")
    for key in (args.axis, "controller"):
        if key not in rows[0]:
            sys.exit(f"robustness_table: {path}: no column '{key}' (columns: {', '.join(rows[0])})")
    fixed = {"point", args.axis, "controller"}
    metrics = args.metrics or [k for k in rows[0] if k not in fixed]
    unknown = [m for m in metrics if m not in rows[0]]
    if unknown:
        sys.exit(f"robustness_table: {path}: unknown metric(s) {', '.join(unknown)}")
    text = "\n\n".join(f"**{m}**\n\n" + pivot(rows, args.axis, m) for m in metrics) + "\n"
    sys.stdout.write(text)
    if args.output:
        partial = args.output + ".partial"
        with open(partial, "w") as f:
            f.write(text)
        os.replace(partial, args.output)


if __name__ == "__main__":
    main(sys.argv[1:])
