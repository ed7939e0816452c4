"""Shared reading of a run's log.csv for the tools/plot_e*.py scripts."""
import csv

CONTROLLERS = ["cmpc-fixed", "cmpc-fast", "nmpc"]
# Okabe-Ito colours (told apart with every common colour-vision deficiency), and a line style each
# so that a grey-scale print still separates them.
COLORS = {"cmpc-fixed": "#000000", "cmpc-fast": "#E69F00", "nmpc": "#0072B2",
          "default-like": "#D55E00", "quiet": "#0072B2", "stairs": "#0072B2"}
STYLES = {"cmpc-fixed": "--", "cmpc-fast": ":", "nmpc": "-", "default-like": "--", "quiet": "-", "stairs": "-"}


def label_bars(ax, xs, ys, fmt="{:g}"):
    """Writes each bar's value above it, so a bar of height 0 still reads as 0."""
    for x, y in zip(xs, ys):
        ax.annotate(fmt.format(y), (x, y), textcoords="offset points", xytext=(0, 2), ha="center",
                    va="bottom", fontsize=7)


def walk_columns(log_path, names):
    """The named columns over the walking phase, plus "t": time since walking started (s)."""
    out = {n: [] for n in ["t"] + names}
    t0 = None
    with open(log_path) as f:
        for row in csv.DictReader(f):
            if t0 is None and row["mode"] != "walk":
                continue
            time = float(row["t"])
            t0 = time if t0 is None else t0
            out["t"].append(time - t0)
            for n in names:
                out[n].append(float(row[n]))
    return out


def mean_rows(data, keys):
    """One row per value of `keys` (the sensor seeds pooled): numeric fields averaged, fell true if any
    run fell, failure_time_s the earliest fall; `runs` the number of rows pooled."""
    groups = {}
    for r in data:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    out = []
    for runs in groups.values():
        row = dict(runs[0])
        for key in row:
            if all(r[key] == row[key] for r in runs):
                continue  # the grouping axes, and any field the seeds share, stay as written
            try:
                row[key] = str(sum(float(r[key]) for r in runs) / len(runs))
            except (TypeError, ValueError):
                pass
        falls = [r for r in runs if r["fell"] == "true"]
        row["fell"] = "true" if falls else "false"
        if falls:
            row["failure_time_s"] = str(min(float(r["failure_time_s"]) for r in falls))
        row["runs"] = str(len(runs))
        out.append(row)
    return out
