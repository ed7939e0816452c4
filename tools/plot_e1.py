#!/usr/bin/python3
"""E1 balance figures from a finished sweep (quietstep sweep config/experiments/e1-balance.yaml).

  /usr/bin/python3 tools/plot_e1.py [SWEEP_DIR] [FIGURE_DIR]

Writes e1_traces.png (body roll/pitch rates and roll/pitch of the three controllers at one
swing time) and e1_peaks.png (peak |roll| and |pitch| per controller and swing time, falls marked).
Defaults: out/experiments/e1 and docs/figures. Runs with Debian's python3-matplotlib.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from experiment_log import COLORS, CONTROLLERS, STYLES, label_bars, walk_columns  # noqa: E402

PUSH_TIME = 10.0  # s after walking starts (config/scenarios/e1-balance.yaml)


def plot_traces(sweep_dir, figure_dir, swing):
    fig, axes = plt.subplots(2, 2, figsize=(10, 5.5), sharex=True)
    for c in CONTROLLERS:
        log = os.path.join(sweep_dir, f"controller={c},swing={swing}", "log.csv")
        if not os.path.exists(log):
            continue
        cols = walk_columns(log, ["roll", "pitch", "wx_body", "wy_body"])
        t, roll, pitch, wx, wy = cols["t"], cols["roll"], cols["pitch"], cols["wx_body"], cols["wy_body"]
        every = 4  # 125 Hz is plenty for the figure and keeps the PNG small
        for ax, y in zip(axes.flat, [wx, wy, roll, pitch]):
            ax.plot(t[::every], y[::every], color=COLORS[c], ls=STYLES[c], lw=0.7, label=c)
    titles = ["roll rate (rad/s)", "pitch rate (rad/s)", "roll (rad)", "pitch (rad)"]
    for ax, title in zip(axes.flat, titles):
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
        ax.axvline(PUSH_TIME, color="grey", lw=0.8)
        ax.annotate("100 N push", (PUSH_TIME, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -10),
                    textcoords="offset points", fontsize=7, color="grey")
    for ax in axes[1]:
        ax.set_xlabel("time since walking started (s)")
    axes[0][0].legend(fontsize=8, loc="upper left")
    fig.suptitle(f"E1: 1.2 m/s, 25 N drag at 45 deg, 100 N push at 10 s; swing {swing} s (simulation)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e1_traces.png"), dpi=70)


def plot_peaks(sweep_dir, figure_dir):
    rows = list(csv.DictReader(open(os.path.join(sweep_dir, "results.csv"))))
    swings = sorted({r["swing"] for r in rows})
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    width = 0.25
    for k, key in enumerate(["max_abs_roll_rad", "max_abs_pitch_rad"]):
        ax = axes[k]
        for i, c in enumerate(CONTROLLERS):
            xs, ys, fell = [], [], []
            for j, s in enumerate(swings):
                r = next((r for r in rows if r["controller"] == c and r["swing"] == s), None)
                if r is None:
                    continue
                xs.append(j + (i - 1) * width)
                ys.append(float(r[key]))
                fell.append(r["fell"] == "true")
            ax.bar(xs, ys, width, color=COLORS[c], label=c, edgecolor="black", linewidth=0.5)
            label_bars(ax, xs, ys, "{:.2f}")
            for x, y, f in zip(xs, ys, fell):
                if f:
                    ax.annotate("fell", (x, y), textcoords="offset points", xytext=(0, 10), ha="center", fontsize=7)
        ax.set_xticks(range(len(swings)))
        ax.set_xticklabels([f"swing {s} s" for s in swings])
        ax.set_title("peak |roll| (rad)" if k == 0 else "peak |pitch| (rad)", fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e1_peaks.png"), dpi=80)


def main():
    sweep_dir = sys.argv[1] if len(sys.argv) > 1 else "out/experiments/e1"
    figure_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/figures"
    os.makedirs(figure_dir, exist_ok=True)
    plot_traces(sweep_dir, figure_dir, "0.30")
    plot_peaks(sweep_dir, figure_dir)
    print(f"written {figure_dir}/e1_traces.png, {figure_dir}/e1_peaks.png")


if __name__ == "__main__":
    main()
