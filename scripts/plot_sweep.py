#!/usr/bin/python3
"""Plots a sweep: each metric against each swept parameter, and compute time against error.

Usage: /usr/bin/python3 scripts/plot_sweep.py SWEEP_DIR OUTPUT_DIR [--metrics KEY ...]
           [--time KEY] [--error KEY] [--formats png,pdf]

SWEEP_DIR is the folder `octane sweep` writes (docs/experiments.md, "Sweeps"): its sweep.json
names the swept keys ("parameters", and the repetition key if any) and table.csv holds one row
per (point, controller). Writes into OUTPUT_DIR, each as PNG and PDF (--formats):
  metrics_vs_<key>   one panel per metric against the swept key <key> (for every key with
                     at least two numeric values), one line per controller and value of the
                     other keys, in numeric order; log axes where the values span more than
                     two decades; with repetitions, the median with its min-max spread
  pareto             compute time against tracking error, one marker per (point, controller),
                     the non-dominated points joined (lower-left is better)
--metrics picks the metrics (default: those of the sweep's pivot tables, else every metric
column that varies, at most 8); --time and
--error the Pareto axes (defaults: compute_median and the first of e_norm_rms,
load_error_position_rms, e_norm_final found). Needs Debian's python3-matplotlib (and numpy).
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import octane_plots as op  # noqa: E402
from octane_plots import np, plt  # noqa: E402

WHAT = "plot_sweep"
ERROR_CANDIDATES = ("e_norm_rms", "load_error_position_rms", "e_norm_final")
MAX_DEFAULT_METRICS = 8


def number(text):
    try:
        v = float(text)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


class Sweep:
    def __init__(self, folder):
        if not os.path.isdir(folder):
            raise op.PlotError(f"{WHAT}: sweep folder '{folder}' does not exist")
        self.manifest = op.read_json(os.path.join(folder, "sweep.json"), WHAT)
        params = self.manifest.get("parameters")
        if not isinstance(params, list):
            raise op.PlotError(f"{WHAT}: {folder}/sweep.json: expected a list \"parameters\"")
        self.repetition = self.manifest.get("repetition")
        self.parameters = [p for p in params if p != self.repetition]
        path = os.path.join(folder, "table.csv")
        table = op.read_csv(path, WHAT)
        for column in ["point", "controller"] + list(params):
            if column not in table:
                raise op.PlotError(f"{WHAT}: {path}: column '{column}' missing")
        self.text = {k[:-5]: v for k, v in table.items() if k.endswith(":text")}
        header = [k for k in table if not k.endswith(":text")]
        skip = {"point", "controller", "shared_from", *params}  # shared_from: a point id
        self.metrics = [k for k in header if k not in skip]
        self.values = {k: table[k] for k in self.metrics}
        self.rows = len(self.text["point"])
        self.units = units_of(folder, self.manifest)
        if self.rows == 0:
            raise op.PlotError(f"{WHAT}: {path} has no rows (no point completed?)")

    def column_text(self, key):
        return self.text[key]

    def numeric(self, key):
        values = [number(v) for v in self.text[key]]
        return None if any(v is None for v in values) else np.array(values)


def series_label(sweep, row, x_key):
    parts = [sweep.column_text("controller")[row]]
    for p in sweep.parameters:
        if p != x_key:
            parts.append(f"{p.split('.')[-1]}={sweep.column_text(p)[row]}")
    return ", ".join(parts)


def grouped(sweep, x_key, metric):
    """{label: (x values, median, low, high)} in numeric order of x; repetitions aggregated."""
    x_all = sweep.numeric(x_key)
    y_all = sweep.values[metric]
    groups = {}
    for row in range(sweep.rows):
        label = series_label(sweep, row, x_key)
        groups.setdefault(label, {}).setdefault(x_all[row], []).append(y_all[row])
    out = {}
    for label, by_x in groups.items():
        xs = sorted(by_x)
        ys = [np.array(by_x[x], dtype=float) for x in xs]
        med = np.array([np.nanmedian(y) if np.any(np.isfinite(y)) else np.nan for y in ys])
        lo = np.array([np.nanmin(y) if np.any(np.isfinite(y)) else np.nan for y in ys])
        hi = np.array([np.nanmax(y) if np.any(np.isfinite(y)) else np.nan for y in ys])
        out[label] = (np.array(xs), med, lo, hi)
    return dict(sorted(out.items(), key=lambda kv: op.natural_key(kv[0])))


class Label:
    """A stand-in run for op.styles: one line of a sweep figure."""

    def __init__(self, name):
        self.name = name


def pick_metrics(sweep, wanted):
    if wanted:
        missing = [m for m in wanted if m not in sweep.metrics]
        if missing:
            raise op.PlotError(f"{WHAT}: --metrics: no column {', '.join(missing)} in table.csv "
                               f"(available: {', '.join(sweep.metrics)})")
        return wanted
    # The metrics the sweep's author tabulated (its pivots) first; else every one that varies.
    pivots = [p.get("metric") for p in sweep.manifest.get("pivots") or [] if isinstance(p, dict)]
    pivots = [m for i, m in enumerate(pivots) if m in sweep.metrics and m not in pivots[:i]]
    if pivots:
        return pivots[:MAX_DEFAULT_METRICS]
    varying = []
    for m in sweep.metrics:
        v = sweep.values[m]
        v = v[np.isfinite(v)]
        if v.size and np.nanmax(v) != np.nanmin(v):
            varying.append(m)
    return varying[:MAX_DEFAULT_METRICS]


def fig_metrics_vs(sweep, x_key, metrics, out, formats):
    n = len(metrics)
    cols = min(3, n)
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(max(4.8 * cols, 9.0), 3.2 * rows + 1.6),
                             squeeze=False)
    for k in range(n, rows * cols):
        axes.flat[k].set_visible(False)
    labels = list(grouped(sweep, x_key, metrics[0]).keys())
    st = op.styles([Label(name) for name in labels])
    style_of = dict(zip(labels, st))
    x_values = sweep.numeric(x_key)
    for k, metric in enumerate(metrics):
        ax = axes.flat[k]
        all_y = []
        for label, (x, med, lo, hi) in grouped(sweep, x_key, metric).items():
            s = dict(style_of[label], marker="o", markersize=4)
            s["linewidth"] = 1.6
            ax.plot(x, med, **s)
            if np.any(hi > lo):
                ax.fill_between(x, lo, hi, color=s["color"], alpha=0.18, linewidth=0)
            all_y += list(lo) + list(hi)
        if op.log_axis_wanted(all_y):
            ax.set_yscale("log")
        if op.log_axis_wanted(x_values) and np.all(x_values > 0):
            ax.set_xscale("log")
        ax.set_xticks(sorted(set(x_values)))
        ax.set_xticklabels([f"{v:g}" for v in sorted(set(x_values))])
        ax.set_title(titled(metric, sweep.units), fontsize=10)
        ax.set_xlabel(x_key)
    title = f"Metrics against {x_key}"
    if sweep.repetition:
        title += f" (median over {sweep.repetition}; band: min-max)"
    for s in st:
        s["marker"] = "o"
    return op.finish(fig, axes, st, title, os.path.join(out, f"metrics_vs_{safe(x_key)}"),
                     formats)


def safe(key):
    key = key.replace("[", ".").replace("]", "")  # controllers[NMPC].horizon -> controllers.NMPC.horizon
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in key)


def units_of(folder, manifest):
    """Metric units from the first complete point's run metadata ({} when none is readable)."""
    for point in manifest.get("points") or []:
        if point.get("status") != "complete" or not point.get("folder"):
            continue
        results = os.path.join(folder, point["folder"], point.get("results") or "")
        if not os.path.isdir(results):
            continue
        for run in sorted(os.listdir(results)):
            meta = os.path.join(results, run, "metadata.json")
            if os.path.isfile(meta):
                try:
                    metrics = op.read_json(meta, WHAT).get("metrics", {})
                    return {k: v.get("unit", "") for k, v in metrics.items() if isinstance(v, dict)}
                except (op.PlotError, AttributeError):
                    return {}
        return {}
    return {}


def titled(metric, units):
    unit = units.get(metric, "")
    return f"{metric} [{'µs' if unit == 'us' else unit}]" if unit else metric


def pareto_front(x, y):
    """Indices of the non-dominated points (smaller x and y are better), sorted by x."""
    order = np.lexsort((y, x))  # by x, ties by y: of equal x only the smallest y can be on it
    front, best = [], math.inf
    for i in order:
        if np.isfinite(x[i]) and np.isfinite(y[i]) and y[i] < best:
            front.append(i)
            best = y[i]
    return front


def configurations(sweep, time_key, error_key):
    """One entry per (controller, swept values but the repetition): the median time and error
    over its repetitions, and its label."""
    groups = {}
    for r in range(sweep.rows):
        key = (sweep.column_text("controller")[r],
               tuple(sweep.column_text(p)[r] for p in sweep.parameters))
        groups.setdefault(key, []).append(r)
    out = []
    for (controller, values), rows in groups.items():
        x = sweep.values[time_key][rows]
        y = sweep.values[error_key][rows]
        label = ", ".join(f"{p.split('.')[-1]}={v}" for p, v in zip(sweep.parameters, values))
        out.append((controller, label,
                    np.nanmedian(x) if np.any(np.isfinite(x)) else np.nan,
                    np.nanmedian(y) if np.any(np.isfinite(y)) else np.nan))
    return out


def fig_pareto(sweep, time_key, error_key, out, formats):
    configs = configurations(sweep, time_key, error_key)
    x = np.array([c[2] for c in configs])
    y = np.array([c[3] for c in configs])
    controllers = sorted({c[0] for c in configs}, key=op.natural_key)
    st = op.styles([Label(c) for c in controllers])
    fig, ax = plt.subplots(figsize=(9.0, 6.0))
    for c, s in zip(controllers, st):
        rows = [i for i, cfg in enumerate(configs) if cfg[0] == c]
        ax.plot(x[rows], y[rows], linestyle="none", marker="o", markersize=6,
                color=s["color"], label=c)
    front = pareto_front(x, y)
    if front:
        ax.plot(x[front], y[front], color="#444444", linewidth=1.0, linestyle="--", zorder=0)
        for i in front:
            ax.annotate(configs[i][1], (x[i], y[i]), textcoords="offset points", xytext=(5, 4),
                        fontsize=7, color="#444444")
    if op.log_axis_wanted(x):
        ax.set_xscale("log")
    if op.log_axis_wanted(y):
        ax.set_yscale("log")
    ax.set_xlabel(titled(time_key, sweep.units))
    ax.set_ylabel(titled(error_key, sweep.units))
    ax.set_title("lower left is better; dashed: the non-dominated configurations", fontsize=10)
    handles = [dict(color=s["color"], linestyle="none", marker="o", label=s["label"])
               for s in st]
    extra = [{"color": "#444444", "linestyle": "--", "linewidth": 1.0, "label": "Pareto front"}]
    title = f"Compute time against tracking error ({len(configs)} configurations"
    title += f", medians over {sweep.repetition})" if sweep.repetition else ")"
    return op.finish(fig, [ax], handles, title, os.path.join(out, "pareto"), formats,
                     extra=extra)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sweep", help="sweep output folder (holding sweep.json and table.csv)")
    parser.add_argument("output", help="folder for the figures (created)")
    parser.add_argument("--metrics", nargs="+", metavar="KEY", help="metric columns to draw")
    parser.add_argument("--time", default="compute_median", metavar="KEY",
                        help="compute-time column of the Pareto plot")
    parser.add_argument("--error", metavar="KEY", help="error column of the Pareto plot")
    parser.add_argument("--formats", default="png,pdf", help="comma-separated: png, pdf, svg")
    args = parser.parse_args(argv)
    formats = op.parse_formats(args.formats)
    sweep = Sweep(args.sweep)
    metrics = pick_metrics(sweep, args.metrics)
    os.makedirs(args.output, exist_ok=True)
    written = []
    numeric_keys = [p for p in sweep.parameters
                    if sweep.numeric(p) is not None and len(set(sweep.numeric(p))) > 1]
    if metrics:
        for key in numeric_keys:
            written += fig_metrics_vs(sweep, key, metrics, args.output, formats)
    error = args.error or next((k for k in ERROR_CANDIDATES if k in sweep.metrics), None)
    for key, flag in ((args.time, "--time"), (error, "--error")):
        if key is None or key not in sweep.metrics:
            if flag == "--error" and args.error is None:
                print(f"{WHAT}: no tracking-error column ({', '.join(ERROR_CANDIDATES)}); "
                      "no Pareto plot (name one with --error)", file=sys.stderr)
                break
            if flag == "--time" and args.time == "compute_median" and key not in sweep.metrics:
                print(f"{WHAT}: no compute_median column; no Pareto plot", file=sys.stderr)
                break
            raise op.PlotError(f"{WHAT}: {flag}: no column '{key}' in table.csv (available: "
                               f"{', '.join(sweep.metrics)})")
    else:
        written += fig_pareto(sweep, args.time, error, args.output, formats)
    if not numeric_keys:
        print(f"{WHAT}: no swept key with two or more numeric values; no metric figures",
              file=sys.stderr)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
