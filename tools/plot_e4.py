#!/usr/bin/python3
"""E4 success counts from a finished sweep (quietstep sweep config/experiments/e4-terrain.yaml).

  /usr/bin/python3 tools/plot_e4.py [SWEEP_DIR] [FIGURE_DIR]

Prints a Markdown table (successes out of the seeds run, per controller and terrain) and
writes e4_success.png.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from experiment_log import COLORS, CONTROLLERS, label_bars  # noqa: E402


def main():
    sweep_dir = sys.argv[1] if len(sys.argv) > 1 else "out/experiments/e4"
    figure_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/figures"
    os.makedirs(figure_dir, exist_ok=True)
    rows = list(csv.DictReader(open(os.path.join(sweep_dir, "results.csv"))))
    terrains = []
    for r in rows:
        if r["terrain.type"] not in terrains:
            terrains.append(r["terrain.type"])
    counts = {}
    for r in rows:
        key = (r["controller"], r["terrain.type"])
        ok, n = counts.get(key, (0, 0))
        counts[key] = (ok + (r["fell"] != "true"), n + 1)
    print("| controller | " + " | ".join(terrains) + " |")
    print("|---|" + "---|" * len(terrains))
    for c in CONTROLLERS:
        cells = [f"{counts[(c, t)][0]} / {counts[(c, t)][1]}" if (c, t) in counts else "-" for t in terrains]
        print(f"| {c} | " + " | ".join(cells) + " |")
    fig, ax = plt.subplots(figsize=(7, 3.5))
    width = 0.25
    for i, c in enumerate(CONTROLLERS):
        xs = [j + (i - 1) * width for j in range(len(terrains))]
        ys = [counts.get((c, t), (0, 0))[0] for t in terrains]
        ax.bar(xs, ys, width, color=COLORS[c], label=c, edgecolor="black", linewidth=0.5)
        label_bars(ax, xs, ys)
    trials = max(n for _, n in counts.values()) if counts else 0
    ax.set_ylim(0, trials * 1.15 + 1)
    ax.set_xticks(range(len(terrains)))
    ax.set_xticklabels(terrains)
    ax.set_ylabel(f"trials without a fall (of {trials})")
    ax.set_title("E4: blind walking at 0.6 m/s over randomised terrain (simulation)", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e4_success.png"), dpi=70)


if __name__ == "__main__":
    main()
