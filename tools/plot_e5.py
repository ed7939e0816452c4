#!/usr/bin/python3
"""E5 stair figures from a finished sweep (quietstep sweep config/experiments/e5-stairs.yaml).

  /usr/bin/python3 tools/plot_e5.py [SWEEP_DIR] [FIGURE_DIR]

Writes e5_stairs_traces.png (roll and pitch of the stair profile and the default-like baseline on the
13/60 stairs, with the trunk height and the stair phase) and e5_map.png (a top view of the stair
profile's elevation map at its pause on the first step, with the touchdown points of its feet). Defaults:
out/experiments/e5-stairs and docs/figures. Runs with Debian's python3-matplotlib.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from experiment_log import COLORS, STYLES, walk_columns  # noqa: E402

PROFILES = {p: COLORS[p] for p in ["stairs", "default-like"]}
LEGS = ["FR", "FL", "RR", "RL"]


def plot_traces(stairs_dir, figure_dir):
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for p, color in PROFILES.items():
        log = os.path.join(stairs_dir, f"profile={p}", "log.csv")
        if not os.path.exists(log):
            continue
        cols = walk_columns(log, ["roll", "pitch", "z"])
        every = 4
        for ax, name in zip(axes, ["roll", "pitch", "z"]):
            ax.plot(cols["t"][::every], cols[name][::every], color=color, ls=STYLES[p], lw=0.8, label=p)
    for ax, title in zip(axes, ["roll (rad)", "pitch (rad)", "trunk height (m)"]):
        ax.set_ylabel(title, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time since walking started (s)")
    fig.suptitle("E5: three 13 cm / 60 cm steps, camera + elevation map (simulation)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e5_stairs_traces.png"), dpi=110)
    plt.close(fig)


def touchdowns(log_path):
    """Foot positions where each foot's true contact starts (x, y per leg)."""
    points = {leg: [] for leg in LEGS}
    last = {leg: "1" for leg in LEGS}
    with open(log_path) as f:
        for row in csv.DictReader(f):
            for leg in LEGS:
                c = row["contact_" + leg]
                if c == "1" and last[leg] == "0" and row["mode"] == "walk":
                    points[leg].append((float(row["foot_x_" + leg]), float(row["foot_y_" + leg])))
                last[leg] = c
    return points


def plot_map(run_dir, figure_dir):
    map_path, log_path = os.path.join(run_dir, "map_first_pause.csv"), os.path.join(run_dir, "log.csv")
    if not os.path.exists(map_path):
        return
    xs, ys, hs, bad_x, bad_y = [], [], [], [], []
    with open(map_path) as f:
        for row in csv.DictReader(f):
            xs.append(float(row["x"]))
            ys.append(float(row["y"]))
            hs.append(float(row["height"]))
            if float(row["steppability"]) <= 0.0:
                bad_x.append(float(row["x"]))
                bad_y.append(float(row["y"]))
    fig, ax = plt.subplots(figsize=(9, 4.2))
    sc = ax.scatter(xs, ys, c=hs, s=3, marker="s", cmap="viridis", linewidths=0)
    ax.scatter(bad_x, bad_y, s=2, marker="s", color="0.85", linewidths=0, label="not steppable")
    for leg, marker in zip(LEGS, ["o", "o", "^", "^"]):
        pts = touchdowns(log_path)[leg]
        ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, marker=marker, facecolors="none",
                   edgecolors="red" if leg in ("FR", "RR") else "black", linewidths=0.8, label=f"{leg} touchdowns")
    fig.colorbar(sc, ax=ax, label="map height (m)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=7, loc="upper left", ncol=3)
    ax.set_title("E5: the elevation map at the pause on the first step (3 m around the robot) and every touchdown",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e5_map.png"), dpi=110)
    plt.close(fig)


def main():
    stairs_dir = sys.argv[1] if len(sys.argv) > 1 else "out/experiments/e5-stairs"
    figure_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/figures"
    os.makedirs(figure_dir, exist_ok=True)
    plot_traces(stairs_dir, figure_dir)
    plot_map(os.path.join(stairs_dir, "profile=stairs"), figure_dir)


if __name__ == "__main__":
    main()
