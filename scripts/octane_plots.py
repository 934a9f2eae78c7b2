"""Shared pieces of octane's plot scripts (plot_experiment.py, plot_paper.py, plot_sweep.py).

Reading an experiment folder (docs/experiments.md, "Output"), styling runs, legends in numeric
order, notes on coinciding curves, and saving each figure as PNG and PDF. Needs Debian's
python3-matplotlib (and numpy). Not a command of its own.
"""

import csv
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 150
DEFAULT_FORMATS = ("png", "pdf")
LIMIT_COLOUR = "#B22222"
PALETTE = ["#1F77B4", "#2CA02C", "#9467BD", "#FF7F0E", "#8C564B", "#E377C2",
           "#17BECF", "#BCBD22", "#7F7F7F"]
LINESTYLES = ["-", "--", "-.", ":"]


class PlotError(SystemExit):
    """A bad folder or file: the message names it (the scripts exit with it, no traceback)."""


def natural_key(text):
    """Sort key that orders embedded numbers by value: N5 < N10 < N20 (not N10 < N20 < N5)."""
    parts = re.split(r"(-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)", str(text))
    key = []
    for i, part in enumerate(parts):
        if i % 2 == 1:
            key.append((0, float(part), ""))
        elif part:
            key.append((1, 0.0, part.lower()))
    return key


def read_csv(path, what="plot"):
    """Columns of a CSV file as numpy arrays (NaN for empty or text fields); text columns are
    kept as lists of strings under the key '<name>:text'."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise PlotError(f"{what}: cannot read '{path}': {e.strerror}")
    if not rows:
        raise PlotError(f"{what}: '{path}' is empty")
    header, body = rows[0], rows[1:]
    columns = {}
    for i, name in enumerate(header):
        values, texts = [], []
        for row in body:
            field = row[i] if i < len(row) else ""
            texts.append(field)
            try:
                values.append(float(field) if field != "" else math.nan)
            except ValueError:
                values.append(math.nan)
        columns[name] = np.array(values)
        columns[name + ":text"] = texts
    return columns


def read_json(path, what="plot"):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise PlotError(f"{what}: cannot read '{path}': {e.strerror}")
    except ValueError as e:
        raise PlotError(f"{what}: '{path}' is not valid JSON: {e}")


class Run:
    """One run folder: its controller name, its trajectory columns and, where present, the
    model-specific signals.csv."""

    def __init__(self, folder, name=None, what="plot"):
        self.folder = folder
        self.name = name or os.path.basename(folder)
        meta = os.path.join(folder, "metadata.json")
        if name is None and os.path.exists(meta):
            try:
                self.name = read_json(meta, what)["run"]["controller"]
            except (KeyError, TypeError):
                pass
        self.trajectory = read_csv(os.path.join(folder, "trajectory.csv"), what)
        signals = os.path.join(folder, "signals.csv")
        self.signals = read_csv(signals, what) if os.path.exists(signals) else None

    def column(self, name):
        if name not in self.trajectory:
            raise PlotError(f"column '{name}' missing from {self.folder}/trajectory.csv")
        return self.trajectory[name]


class Experiment:
    """An experiment folder. Its runs are the ones experiment.json lists (so folders left from an
    earlier run of the same experiment never enter a figure); without experiment.json, every
    subfolder holding a trajectory.csv, with a warning."""

    def __init__(self, folder, what="plot"):
        if not os.path.isdir(folder):
            raise PlotError(f"{what}: results folder '{folder}' does not exist")
        self.folder = folder
        summary = os.path.join(folder, "experiment.json")
        self.summary = read_json(summary, what) if os.path.exists(summary) else None
        self.runs = []
        status = (self.summary or {}).get("status")
        if status not in (None, "complete"):
            print(f"{what}: {summary} says the experiment is {status}"
                  f"{' (' + str(self.summary.get('error')) + ')' if self.summary.get('error') else ''}"
                  "; plotting the runs it finished", file=sys.stderr)
        if self.summary is not None and isinstance(self.summary.get("runs"), list):
            for entry in self.summary["runs"]:
                name = entry.get("controller")
                sub = entry.get("folder") or _folder_of(folder, name)
                path = os.path.join(folder, sub) if sub else None
                if path is None or not os.path.isfile(os.path.join(path, "trajectory.csv")):
                    raise PlotError(f"{what}: run '{name}' listed in {summary} has no "
                                    f"trajectory.csv (expected {path}/trajectory.csv)")
                self.runs.append(Run(path, name, what))
        else:
            for entry in sorted(os.listdir(folder)):
                sub = os.path.join(folder, entry)
                if os.path.isfile(os.path.join(sub, "trajectory.csv")):
                    self.runs.append(Run(sub, None, what))
            if self.runs:
                print(f"{what}: {folder} has no experiment.json; plotting every run folder "
                      "found", file=sys.stderr)
        if not self.runs:
            raise PlotError(f"{what}: no <run>/trajectory.csv under '{folder}'")

    @property
    def model(self):
        return (self.summary or {}).get("model", {})

    def input_limits(self, names):
        """(lower, upper) per input name from experiment.json's model; None where unbounded."""
        model = self.model
        lower = model.get("input_lower") or []
        upper = model.get("input_upper") or []
        known = model.get("input_names") or []
        out = {}
        for i, n in enumerate(known):
            if n in names:
                out[n] = (lower[i] if i < len(lower) else None,
                          upper[i] if i < len(upper) else None)
        return out

    def units(self, kind):
        model = self.model
        names = model.get(f"{kind}_names") or []
        units = model.get(f"{kind}_units") or []
        return {n: (units[i] if i < len(units) else "") for i, n in enumerate(names)}


def _folder_of(folder, name):
    """The run folder of a controller in results written before experiment.json named it."""
    for entry in sorted(os.listdir(folder)):
        meta = os.path.join(folder, entry, "metadata.json")
        if os.path.exists(meta):
            try:
                if read_json(meta)["run"]["controller"] == name:
                    return entry
            except (KeyError, TypeError, PlotError):
                continue
    return None


def family_of(name):
    """A run's family: its name with the numbers taken out (NMPC N5, NMPC N10 -> 'nmpc n#')."""
    return re.sub(r"-?\d+(?:\.\d+)?", "#", name.lower()).strip()


def shades(colour, n):
    """n distinct shades of one colour, from darker to lighter (the colour itself first)."""
    if n <= 1:
        return [colour]
    rgb = np.array(mcolors.to_rgb(colour))
    out = []
    for i in range(n):
        f = i / (n - 1)  # 0: the colour, then towards a darker and a lighter end in turn
        if i % 2 == 1:
            c = rgb * (1.0 - 0.45 * f)
        else:
            c = rgb + (1.0 - rgb) * 0.55 * f
        out.append(mcolors.to_hex(np.clip(c, 0.0, 1.0)))
    return out


def styles(runs, colour_of=None, family=family_of):
    """One style per run. Runs of one family share a hue in distinct shades and line styles;
    families get distinct colours (colour_of(name) may fix a family's colour). Earlier runs are
    drawn wider, so a curve that another covers exactly still shows as its rim."""
    families = {}
    for run in runs:
        families.setdefault(family(run.name), []).append(run.name)
    palette = iter(PALETTE * 4)
    base = {}
    for fam, names in families.items():
        fixed = colour_of(names[0]) if colour_of else None
        base[fam] = fixed or next(palette)
    counters = {}
    out = []
    for i, run in enumerate(runs):
        fam = family(run.name)
        members = families[fam]
        n = counters.get(fam, 0)
        counters[fam] = n + 1
        colour = shades(base[fam], len(members))[n] if len(members) > 1 else base[fam]
        out.append({"color": colour, "linestyle": LINESTYLES[n % len(LINESTYLES)],
                    "linewidth": min(1.2 + 0.6 * (len(runs) - 1 - i), 3.2), "label": run.name})
    return out


COINCIDE_RTOL = 1e-6


def coinciding(names, series, rtol=COINCIDE_RTOL):
    """Groups of names whose series are equal to rtol of the largest magnitude (NaN = NaN)."""
    groups, used = [], set()
    for i, a in enumerate(series):
        if i in used or a is None:
            continue
        group = [names[i]]
        for j in range(i + 1, len(series)):
            b = series[j]
            if j in used or b is None or np.shape(a) != np.shape(b):
                continue
            scale = max(np.nanmax(np.abs(a)) if np.any(np.isfinite(a)) else 0.0, 1e-300)
            same_nan = np.array_equal(np.isnan(a), np.isnan(b))
            if same_nan and np.nanmax(np.abs(a - b), initial=0.0) <= rtol * scale:
                group.append(names[j])
                used.add(j)
        if len(group) > 1:
            groups.append(group)
    return groups


def coincidence_note(names, per_run):
    """A note naming the runs whose curves coincide in every panel of a figure, or None.
    per_run[i] is the list of run i's plotted series (one per panel)."""
    flat = [np.concatenate([np.ravel(np.asarray(s, dtype=float)) for s in series])
            if series else None for series in per_run]
    groups = coinciding(names, flat)
    if not groups:
        return None
    parts = [" = ".join(sorted(g, key=natural_key)) for g in groups]
    return (f"curves coincide (equal to {COINCIDE_RTOL:g} of the largest value, drawn on top of "
            "each other): " + "; ".join(sorted(parts, key=natural_key)))


def finish(fig, axes, handles_styles, title, path_stem, formats=DEFAULT_FORMATS, extra=None,
           note=None, sort_legend=True):
    """Grid, a legend in numeric order (or as given) in a fixed band at the top, an optional
    note under it, then the figure saved once per format. Returns the paths written."""
    for ax in np.ravel(axes):
        ax.grid(True, alpha=0.35)
    ordered = sorted(handles_styles, key=lambda s: natural_key(s["label"])) if sort_legend \
        else list(handles_styles)
    handles = [plt.Line2D([], [], **s) for s in ordered]
    for s in extra or []:
        handles.append(plt.Line2D([], [], **s))
    height = fig.get_figheight()
    fig.suptitle(title, y=1.0 - 0.12 / height, va="top", fontsize=12)
    ncol = max(1, min(len(handles), 6, int(fig.get_figwidth() / 2.3)))
    rows = int(math.ceil(len(handles) / ncol))
    fig.legend(handles=handles, loc="upper center", ncol=ncol,
               bbox_to_anchor=(0.5, 1.0 - 0.42 / height), frameon=False, fontsize=9)
    top = 0.42 + 0.24 * rows + 0.1  # inches: title, then the legend's rows
    if note:
        fig.text(0.5, 1.0 - top / height, note, ha="center", va="top", fontsize=9,
                 style="italic", color="#444444", wrap=True)
        top += 0.3
    fig.tight_layout(rect=(0, 0, 1, 1.0 - top / height))
    written = []
    for fmt in formats:
        path = f"{path_stem}.{fmt}"
        fig.savefig(path, dpi=DPI)
        written.append(path)
    plt.close(fig)
    return written


def log_axis_wanted(values, decades=2.0):
    """True when positive data spans more than `decades` decades (a log axis reads better)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    return v.size > 1 and np.log10(v.max() / v.min()) > decades


def parse_formats(text):
    formats = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    bad = [f for f in formats if f not in ("png", "pdf", "svg")]
    if bad or not formats:
        raise PlotError(f"--formats: expected a comma-separated list of png, pdf, svg; got "
                        f"'{text}'")
    return formats
