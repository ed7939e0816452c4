#!/usr/bin/python3
"""E2 noise and smoothness figures from a finished sweep (quietstep sweep config/experiments/e2-noise.yaml).

  /usr/bin/python3 tools/plot_e2.py [SWEEP_DIR] [FIGURE_DIR]

e2_noise_stride.png: the impact-noise proxy and the motor-and-gear noise proxy (with its Kd term)
relative to the default-like profile at the same speed (dB(rel), simulation proxies: 0 dB =
default-like), touchdown speed and stride length against speed, each the mean over the sensor seeds.
e2_touchdowns.png: histograms of the touchdowns' normal speed at 1.0 m/s, both profiles, all seeds
(each run's touchdowns.csv). e2_traces.png: forward velocity and pitch/roll-rate traces at 1.0 m/s
(the first seed). Prints the Markdown table.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from experiment_log import COLORS, STYLES, mean_rows, walk_columns  # noqa: E402

PROFILES = ["default-like", "quiet"]


def touchdown_speeds(sweep_dir, run):
    """The normal speeds of a run's touchdowns while walking (its touchdowns.csv), m/s."""
    path = os.path.join(sweep_dir, run["run"], "touchdowns.csv")
    if not os.path.exists(path):
        return []
    return [float(e["normal_speed_mps"]) for e in csv.DictReader(open(path)) if e["walking"] == "1"]


def plot_touchdown_histograms(sweep_dir, runs, figure_dir, speed="1.0"):
    fig, ax = plt.subplots(figsize=(7, 3.2))
    bins = [0.025 * k for k in range(41)]  # 0-1 m/s
    for p in PROFILES:
        speeds = [v for r in runs if r["profile"] == p and r["speed"] == speed for v in touchdown_speeds(sweep_dir, r)]
        if not speeds:
            continue
        ordered = sorted(speeds)
        p95 = ordered[min(len(ordered) - 1, int(0.95 * len(ordered)))]
        ax.hist(speeds, bins=bins, color=COLORS[p], alpha=0.55, histtype="stepfilled",
                label=f"{p}: {len(speeds)} touchdowns, mean {sum(speeds) / len(speeds):.2f}, p95 {p95:.2f} m/s")
    ax.axvline(0.35, color="0.3", ls=":", lw=1)
    ax.set_xlabel(f"touchdown normal speed (m/s), {speed} m/s commanded, all sensor seeds")
    ax.set_ylabel("touchdowns")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title("E2 touchdown speeds (simulation; the dotted line: issue 16's p95 goal)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e2_touchdowns.png"), dpi=70)


def main():
    sweep_dir = sys.argv[1] if len(sys.argv) > 1 else "out/experiments/e2"
    figure_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/figures"
    os.makedirs(figure_dir, exist_ok=True)
    runs = list(csv.DictReader(open(os.path.join(sweep_dir, "results.csv"))))
    speeds = sorted({r["speed"] for r in runs}, key=float)
    get = {(r["profile"], r["speed"]): r for r in mean_rows(runs, ["profile", "speed"])}

    print("| speed (m/s) | profile | fell | speed (m/s) | noise proxy dB(rel) | touchdown speed mean / p95 (m/s) |"
          " stride (m) | steps/s | RMS roll / pitch rate (rad/s) | vertical accel RMS (m/s²) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    rel = {p: [] for p in PROFILES}
    motor = {p: [] for p in PROFILES}
    damping = {p: [] for p in PROFILES}
    for s in speeds:
        base = get.get(("default-like", s))
        for p in PROFILES:
            r = get.get((p, s))
            if r is None:
                continue
            db = float(r["impact_noise_proxy_db"]) - float(base["impact_noise_proxy_db"]) if base else float("nan")
            rel[p].append(db)
            for series, key in ((motor, "motor_noise_proxy_db"), (damping, "motor_damping_db")):
                series[p].append(float(r[key]) - float(base[key]) if base else float("nan"))
            print(f"| {s} | {p} | {'yes' if r['fell'] == 'true' else 'no'} | {float(r['mean_forward_speed_mps']):.3f} | "
                  f"{db:+.1f} | {float(r['touchdown_speed_mean_mps']):.3f} / {float(r['touchdown_speed_p95_mps']):.3f} | "
                  f"{float(r['stride_length_m']):.3f} | {float(r['step_frequency_hz']):.2f} | "
                  f"{float(r['rms_roll_rate_radps']):.3f} / {float(r['rms_pitch_rate_radps']):.3f} | "
                  f"{float(r['vertical_accel_rms_mps2']):.2f} |")

    fig, axes = plt.subplots(1, 4, figsize=(14, 3.5))
    xs = [float(s) for s in speeds]
    for p in PROFILES:
        style = dict(color=COLORS[p], ls=STYLES[p], marker="o" if p == "quiet" else "s")
        axes[0].plot(xs, rel[p], label=p, **style)
        axes[1].plot(xs, [float(get[(p, s)]["touchdown_speed_mean_mps"]) for s in speeds], **style)
        axes[2].plot(xs, [float(get[(p, s)]["stride_length_m"]) for s in speeds], **style)
        axes[3].plot(xs, motor[p], label=f"{p}: motor proxy", **style)
        if p == "quiet":
            axes[3].plot(xs, damping[p], color=COLORS[p], ls=":", marker="^", label="quiet: of it, the Kd term")
    axes[0].set_ylabel("impact-noise proxy, dB(rel)")
    axes[0].set_title("noise proxy (0 dB = default-like)", fontsize=10)
    axes[1].set_title("mean touchdown normal speed (m/s)", fontsize=10)
    axes[2].set_title("stride length (m)", fontsize=10)
    axes[3].set_ylabel("dB(rel)")
    axes[3].set_title("motor-and-gear proxy (0 dB = default-like)", fontsize=10)
    axes[3].legend(fontsize=7)
    for ax in axes:
        ax.set_xlabel("commanded speed (m/s)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("E2 (simulation; the noise number is a proxy, not a sound measurement)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e2_noise_stride.png"), dpi=70)

    plot_touchdown_histograms(sweep_dir, runs, figure_dir)

    first_seed = min((r["sensors.seed"] for r in runs), key=float)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    for p in PROFILES:
        log = os.path.join(sweep_dir, f"profile={p},speed=1.0,sensors.seed={first_seed}", "log.csv")
        if not os.path.exists(log):
            continue
        c = walk_columns(log, ["vx", "wx_body", "wy_body"])
        for ax, n in zip(axes, ["vx", "wy_body", "wx_body"]):
            ax.plot(c["t"][::2], c[n][::2], color=COLORS[p], ls=STYLES[p], lw=0.7, label=p)
    for ax, title in zip(axes, ["forward velocity (m/s, world x)", "pitch rate (rad/s)", "roll rate (rad/s)"]):
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[2].set_xlabel("time since walking started (s), 1.0 m/s commanded")
    axes[2].set_xlim(5, 8)
    fig.tight_layout()
    fig.savefig(os.path.join(figure_dir, "e2_traces.png"), dpi=70)


if __name__ == "__main__":
    main()
