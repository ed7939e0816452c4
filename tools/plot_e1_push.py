#!/usr/bin/python3
"""E1 push sweep heat map from a finished sweep (quietstep sweep config/experiments/e1-push.yaml).

  /usr/bin/python3 tools/plot_e1_push.py [SWEEP_DIR] [FIGURE_DIR]

Writes e1_push.png: per controller, the push force (rows) against the phase of the trot cycle the
push lands in (columns), each cell the peak |roll| of the run (colour) or a cross where it fell.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def grid(rows, controller):
    forces = sorted({r["force"] for r in rows}, key=float)
    phases = sorted({r["phase"] for r in rows}, key=float)
    cells = {(r["force"], r["phase"]): r for r in rows if r["controller"] == controller}
    return forces, phases, cells


def main():
    sweep_dir = sys.argv[1] if len(sys.argv) > 1 else "out/experiments/e1-push"
    figure_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/figures"
    os.makedirs(figure_dir, exist_ok=True)
    rows = list(csv.DictReader(open(os.path.join(sweep_dir, "results.csv"))))
    controllers = [c for c in ["cmpc-fixed", "cmpc-fast", "nmpc"] if any(r["controller"] == c for r in rows)]
    fig, axes = plt.subplots(1, len(controllers), figsize=(4.0 * len(controllers) + 1.0, 3.6), squeeze=False,
                             constrained_layout=True)
    image = None
    for ax, c in zip(axes[0], controllers):
        forces, phases, cells = grid(rows, c)
        values = [[float(cells[(f, p)]["max_abs_roll_rad"]) if (f, p) in cells else float("nan") for p in phases]
                  for f in forces]
        image = ax.imshow(values, origin="lower", aspect="auto", cmap="viridis", vmin=0.0, vmax=0.7)
        for i, f in enumerate(forces):
            for j, p in enumerate(phases):
                if cells.get((f, p), {}).get("fell") == "true":
                    ax.text(j, i, "x", ha="center", va="center", color="red", fontsize=11, fontweight="bold")
        ax.set_xticks(range(len(phases)))
        ax.set_xticklabels([str(int(p)) for p in phases], fontsize=7)
        ax.set_yticks(range(len(forces)))
        ax.set_yticklabels(forces, fontsize=7)
        ax.set_xlabel("phase k of the trot cycle (12 of 0.05 s)", fontsize=8)
        if ax is axes[0][0]:
            ax.set_ylabel("sideways push, N x 0.01 s", fontsize=8)
        ax.set_title(f"{c}: peak |roll| (rad), x = fell", fontsize=9)
    fig.colorbar(image, ax=axes[0].tolist(), shrink=0.9, label="peak |roll| (rad)")
    fig.suptitle("E1 pushes at 1.2 m/s with the 25 N drag (simulation)", fontsize=10)
    fig.savefig(os.path.join(figure_dir, "e1_push.png"), dpi=70)


if __name__ == "__main__":
    main()
