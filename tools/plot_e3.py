#!/usr/bin/python3
"""E3 figure and table from a finished sweep (quietstep sweep config/experiments/e3-slippery-turn.yaml).

  /usr/bin/python3 tools/plot_e3.py [SWEEP_DIR] [FIGURE_DIR]

For each controller, told the floor's friction and not: the commanded and achieved yaw rate over the ramp, and the largest
yaw rate held (1 s moving average of the achieved rate) before the robot fell or the run ended.
Writes e3_yaw_ramp.png and prints a Markdown table.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from experiment_log import COLORS, CONTROLLERS, STYLES, walk_columns  # noqa: E402

def yaw_rates(log_path):
    """Time since walking, commanded and achieved (world z) yaw rate, at 500 Hz."""
    c = walk_columns(log_path, ["roll", "pitch", "wx_body", "wy_body", "wz_body", "cmd_yaw_rate"])
    rate = []
    for roll, pitch, wx, wy, wz in zip(c["roll"], c["pitch"], c["wx_body"], c["wy_body"], c["wz_body"]):
        # World yaw rate from body rates and attitude: wz_world = R[2,:] . w_body.
        r2 = (-math.sin(pitch), math.cos(pitch) * math.sin(roll), math.cos(pitch) * math.cos(roll))
        rate.append(r2[0] * wx + r2[1] * wy + r2[2] * wz)
    return c["t"], c["cmd_yaw_rate"], rate


def held_rate(t, rate, window=1.0):
    """Largest 1 s moving average of the achieved yaw rate."""
    if not t:
        return 0.0
    n = max(1, int(round(window / (t[1] - t[0])))) if len(t) > 1 else 1
    best, acc = 0.0, 0.0
    for i, r in enumerate(rate):
        acc += r
        if i >= n:
            acc -= rate[i - n]
        if i >= n - 1:
            best = max(best, acc / n)
    return best


FRICTION = [("told", "told mu = 0.1"), ("untold", "not told (assumes 0.4, lowers it after slips)")]


def main():
    sweep_dir = sys.argv[1] if len(sys.argv) > 1 else "out/experiments/e3"
    figure_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/figures"
    os.makedirs(figure_dir, exist_ok=True)
    results = {(r["controller"], r["friction"]): r for r in csv.DictReader(open(os.path.join(sweep_dir, "results.csv")))}
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    print("| controller | friction | fell | fell at (s) | largest yaw rate held for 1 s (rad/s) |")
    print("|---|---|---|---|---|")
    for ax, (friction, title) in zip(axes, FRICTION):
        for c in CONTROLLERS:
            log = os.path.join(sweep_dir, f"controller={c},friction={friction}", "log.csv")
            if not os.path.exists(log):
                continue
            t, cmd, rate = yaw_rates(log)
            ax.plot(t[::5], rate[::5], color=COLORS[c], ls=STYLES[c], lw=0.8, label=f"{c} (achieved)")
            r = results.get((c, friction), {})
            fell = r.get("fell") == "true"
            print(f"| {c} | {friction} | {'yes' if fell else 'no'} | {r.get('failure_time_s', '') if fell else '-'} | "
                  f"{held_rate(t, rate):.2f} |")
            if c == CONTROLLERS[-1]:
                ax.plot(t[::5], cmd[::5], color="k", lw=0.8, ls="--", label="commanded (after rate limit)")
        ax.set_xlabel("time since the ramp started (s)")
        ax.set_title(f"friction {title}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("yaw rate (rad/s)")
    axes[0].legend(fontsize=8)
    fig.suptitle("E3: turning in place on a mu = 0.15 floor, yaw-rate ramp (simulation)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e3_yaw_ramp.png"), dpi=70)


if __name__ == "__main__":
    main()
