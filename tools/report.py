#!/usr/bin/python3
"""Regenerates the tables and figures of docs/experiments.md from a report (quietstep report).

  /usr/bin/python3 tools/report.py --report out/report --docs docs/experiments.md \
      --figures docs/figures [--bench build/release/bench]

The document holds generated blocks between markers:

  <!-- BEGIN GENERATED e1 -->
  ... (rewritten by this script; edit the prose around it, not this)
  <!-- END GENERATED e1 -->

Each block starts with the line naming the commit, date and machine the results came from
(report.json). Every block of the document must have a generator here and every generator a block.
The figures are redrawn by tools/plot_e*.py from the same results. With --bench, the benchmark
programs (make bench) run first and the `bench` block lists their median CPU times.
Runs with Debian's python3 (and python3-matplotlib for the figures).
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys

from experiment_log import mean_rows

HERE = os.path.dirname(os.path.abspath(__file__))


def rows(report, exp):
    path = os.path.join(report, exp, "results.csv")
    if not os.path.exists(path):
        raise SystemExit(f"report.py: {path} is missing: run `quietstep report` first")
    return list(csv.DictReader(open(path)))


def num(row, key, fmt="{:.3f}"):
    v = row.get(key, "")
    if v in ("", "null"):
        return "—"
    try:
        return fmt.format(float(v))
    except ValueError:
        return v


def yes_no(v):
    return "**yes**" if v == "true" else "no"


def fell(row):
    if row["fell"] != "true":
        return "no"
    return f"**yes** ({num(row, 'failure_time_s', '{:.1f}')} s)"


def table(header, lines):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in line) + " |" for line in lines]
    return "\n".join(out)


def pair(row, a, b, fmt="{:.3f}"):
    return f"{num(row, a, fmt)} / {num(row, b, fmt)}"


# ---- one generator per block


def block_claims(report):
    claims = json.load(open(os.path.join(report, "claims.json")))["claims"]
    lines = []
    for c in claims:
        verdict = c["verdict"]
        if verdict == "met":
            verdict = "met"
        elif verdict.startswith("FAILED"):
            verdict = "**FAILED**"
        lines.append([c["claim"], c["source"], c["experiment"], f"`{c['threshold']}`", c["measured"], verdict])
    met = sum(1 for c in claims if c["verdict"] == "met")
    text = table(["claim", "source", "experiment", "threshold", "measured", "verdict"], lines)
    return text + f"\n\n{met} of {len(claims)} claims met; `open` claims are not reached yet (their measured value stands)."


def block_basics(report):
    lines = []
    for r in rows(report, "basics"):
        lines.append([r["controller"], r["motion"], fell(r), num(r, "mean_forward_speed_mps"),
                      num(r, "mean_yaw_rate_radps"), pair(r, "rms_roll_rate_radps", "rms_pitch_rate_radps"),
                      pair(r, "max_abs_roll_rad", "max_abs_pitch_rad"),
                      num(r, "max_height_error_m", "{:.4f}"), num(r, "horizontal_drift_m")])
    return table(["controller", "motion", "fell", "forward speed (m/s)", "yaw rate (rad/s)",
                  "RMS roll / pitch rate (rad/s)", "max \\|roll\\| / \\|pitch\\| (rad)", "max height error (m)",
                  "distance moved (m)"], lines)


def block_estimation(report):
    lines = []
    for r in rows(report, "estimation"):
        lines.append([r["case"], r["estimator"], fell(r), num(r, "mean_forward_speed_mps"),
                      pair(r, "rms_roll_rate_radps", "rms_pitch_rate_radps"),
                      pair(r, "max_abs_roll_rad", "max_abs_pitch_rad"),
                      num(r, "estimate_velocity_rms_error_mps"),
                      num(r, "estimate_height_max_error_m", "{:.4f}"), num(r, "sensor_rejections", "{:.0f}")])
    return table(["case", "estimator", "fell", "forward speed (m/s)", "RMS roll / pitch rate (rad/s)",
                  "max \\|roll\\| / \\|pitch\\| (rad)", "velocity error RMS (m/s)", "max height error (m)",
                  "rejected samples"], lines)


def block_e1(report):
    lines = []
    order = {"cmpc-fixed": 0, "cmpc-fast": 1, "nmpc": 2}
    for r in sorted(rows(report, "e1"), key=lambda r: (order.get(r["controller"], 9), r["swing"])):
        lines.append([r["controller"], r["swing"], fell(r), num(r, "mean_forward_speed_mps"),
                      pair(r, "rms_roll_rate_radps", "rms_pitch_rate_radps"),
                      pair(r, "peak_roll_rate_radps", "peak_pitch_rate_radps", "{:.2f}"),
                      pair(r, "max_abs_roll_rad", "max_abs_pitch_rad"), num(r, "mpc_updates_per_s", "{:.0f}"),
                      num(r, "mpc_failures", "{:.0f}")])
    return table(["controller", "swing (s)", "fell", "forward speed (m/s)", "RMS roll / pitch rate (rad/s)",
                  "peak roll / pitch rate (rad/s)", "max \\|roll\\| / \\|pitch\\| (rad)", "MPC updates/s",
                  "failed solves"], lines)


def block_e2(report):
    data = mean_rows(rows(report, "e2"), ["profile", "speed"])
    base = {r["speed"]: r for r in data if r["profile"] == "default-like"}

    def rel(r, key):
        b = base.get(r["speed"])
        return f"{float(r[key]) - float(b[key]):+.1f}" if b else "—"

    lines = []
    for r in sorted(data, key=lambda r: (float(r["speed"]), r["profile"])):
        per_step = float(r["stride_length_m"]) / 2.0  # a trot: two steps per stride
        lines.append([r["speed"], r["profile"], fell(r), num(r, "mean_forward_speed_mps"),
                      rel(r, "impact_noise_proxy_db"), rel(r, "motor_noise_proxy_db"), rel(r, "motor_damping_db"),
                      pair(r, "touchdown_speed_mean_mps", "touchdown_speed_p95_mps"), num(r, "stride_length_m"),
                      f"{per_step:.3f}", num(r, "step_frequency_hz", "{:.2f}"),
                      pair(r, "rms_roll_rate_radps", "rms_pitch_rate_radps"), num(r, "vertical_accel_rms_mps2", "{:.2f}")])
    seeds = len({r["sensors.seed"] for r in rows(report, "e2")})
    return (f"Means over {seeds} sensor seeds per cell (the dB(rel) columns: the mean of the levels, the "
            "default-like profile's at the same speed subtracted).\n\n" +
            table(["speed (m/s)", "profile", "fell", "speed (m/s)", "impact proxy dB(rel)", "motor proxy dB(rel)",
                   "of it, k_d term dB(rel)", "touchdown speed mean / p95 (m/s)", "stride (m)",
                   "body travel per step (m)", "strides/s", "RMS roll / pitch rate (rad/s)",
                   "vertical accel RMS (m/s²)"], lines))


def block_e3(report):
    lines = []
    for r in rows(report, "e3"):
        lines.append([r["controller"], r["friction"], fell(r), num(r, "max_yaw_rate_held_1s_radps", "{:.2f}"),
                      num(r, "slips", "{:.0f}"), num(r, "min_friction_estimate", "{:.2f}"),
                      r.get("failure_reason", "") or "—"])
    return table(["controller", "friction", "fell", "largest yaw rate held for 1 s (rad/s)", "slips detected",
                  "lowest friction estimate", "why it fell"], lines)


def survivors(data, key):
    """(runs without a fall, runs) per key(row)."""
    counts = {}
    for r in data:
        ok, n = counts.get(key(r), (0, 0))
        counts[key(r)] = (ok + (r["fell"] != "true"), n + 1)
    return counts


def monotonic_phases(data, controller):
    """(phases whose survival is monotonic in the force, phases): no fall at a force below one survived."""
    forces = sorted({r["force"] for r in data}, key=float)
    phases = sorted({r["phase"] for r in data}, key=float)
    fell = {(r["force"], r["phase"]): r["fell"] == "true" for r in data if r["controller"] == controller}
    ok = 0
    for p in phases:
        seq = [fell[(f, p)] for f in forces if (f, p) in fell]
        first_fall = seq.index(True) if True in seq else len(seq)
        ok += all(seq[first_fall:])
    return ok, len(phases)


def block_e1_push(report):
    """Per controller and force: runs without a fall of the 12 phases, the phases' fall pattern, peak roll."""
    data = rows(report, "e1-push")
    forces = sorted({r["force"] for r in data}, key=float)
    controllers = [c for c in ["cmpc-fixed", "cmpc-fast", "nmpc"] if any(r["controller"] == c for r in data)]
    lines = []
    for c in controllers:
        for f in forces:
            runs = sorted((r for r in data if r["controller"] == c and r["force"] == f), key=lambda r: float(r["phase"]))
            ok = sum(r["fell"] != "true" for r in runs)
            pattern = "".join("x" if r["fell"] == "true" else "·" for r in runs)
            rolls = sorted(float(r["max_abs_roll_rad"]) for r in runs)
            cell = f"{ok} / {len(runs)}" if ok == len(runs) else f"**{ok} / {len(runs)}**"
            lines.append([c, f, cell, f"`{pattern}`", f"{rolls[len(rolls) // 2]:.3f}", f"{rolls[-1]:.3f}"])
    text = table(["controller", "push (N)", "phases without a fall", "phase 0 … 11 (x: fell)",
                  "peak \|roll\| median (rad)", "peak \|roll\| worst (rad)"], lines)
    mono = ", ".join("{}: {} of {}".format(c, *monotonic_phases(data, c)) for c in controllers)
    return text + f"\n\nPhases whose survival is monotonic in the force (no fall below a force it survives): {mono}."


def block_e1_drag(report):
    """Per controller, swing time and drag: the seeds' falls, speed, RMS roll rate and its ratio to the
    undisturbed walk of the same controller and swing time, peak roll."""
    data = rows(report, "e1-drag")
    order = {"cmpc-fixed": 0, "cmpc-fast": 1, "nmpc": 2}
    groups = {}
    for r in data:
        groups.setdefault((r["controller"], r["swing"], r["drag"]), []).append(r)
    mean = lambda runs, key: sum(float(r[key]) for r in runs) / len(runs)
    lines = []
    for (c, swing, drag), runs in sorted(groups.items(), key=lambda kv: (order.get(kv[0][0], 9), kv[0][1], float(kv[0][2]))):
        falls = sum(r["fell"] == "true" for r in runs)
        cell = f"{falls} of {len(runs)}" if falls == 0 else f"**{falls} of {len(runs)}**"
        roll = mean(runs, "rms_roll_rate_radps")
        base = groups.get((c, swing, "0"))
        ratio = "—" if drag == "0" or not base else f"{roll / mean(base, 'rms_roll_rate_radps'):.2f}"
        lines.append([c, swing, drag, cell, f"{mean(runs, 'mean_forward_speed_mps'):.3f}", f"{roll:.3f}", ratio,
                      f"{max(float(r['max_abs_roll_rad']) for r in runs):.3f}"])
    return table(["controller", "swing (s)", "drag (N)", "fell", "forward speed (m/s)", "RMS roll rate (rad/s)",
                  "against no drag", "max \\|roll\\| (rad)"], lines)


def block_e4(report):
    terrains = ["blocks", "boxes", "slippery"]
    counts = survivors(rows(report, "e4"), lambda r: (r["controller"], r["terrain.type"]))
    lines = []
    for c in ["cmpc-fixed", "cmpc-fast", "nmpc"]:
        lines.append([c] + ["{} / {}".format(*counts.get((c, t), (0, 0))) for t in terrains])
    # The NMPC with the depth camera on (config/quiet-camera.yaml); that sweep has no plate.
    seeing = survivors(rows(report, "e4-camera"), lambda r: r["terrain.type"])
    lines.append(["nmpc, depth camera"] + ["{} / {}".format(*seeing[t]) if t in seeing else "–" for t in terrains])
    return table(["controller"] + terrains, lines)


def block_e4_low_friction(report):
    """Pass/fail grid: runs without a fall of all runs, per controller and speed (rows), yaw rate (columns)."""
    data = rows(report, "e4-low-friction")
    yaw_rates = sorted({r["command.yaw_rate"] for r in data}, key=float)
    speeds = sorted({r["command.vx"] for r in data}, key=float)
    counts = survivors(data, lambda r: (r["controller"], r["command.vx"], r["command.yaw_rate"]))
    lines = []
    for c in ["cmpc-fixed", "cmpc-fast", "nmpc"]:
        for v in speeds:
            cells = []
            for w in yaw_rates:
                ok, n = counts.get((c, v, w), (0, 0))
                cells.append(f"{ok} / {n}" if ok == n else f"**{ok} / {n}**")
            lines.append([c, v] + cells)
    return table(["controller", "speed (m/s)"] + [f"yaw rate {w} rad/s" for w in yaw_rates], lines)


def block_e5_stairs(report):
    data = rows(report, "e5-stairs")
    base = {r["profile"]: float(r["impact_noise_proxy_db"]) for r in data}
    lines = []
    for r in data:
        rel = float(r["impact_noise_proxy_db"]) - base.get("default-like", float("nan"))
        lines.append([r["profile"], fell(r), num(r, "max_trunk_z_m", "{:.2f}"), num(r, "stair_pauses", "{:.0f}"),
                      pair(r, "max_abs_roll_rad", "max_abs_pitch_rad"), pair(r, "rms_roll_rad", "rms_pitch_rad"),
                      f"{rel:+.1f}", num(r, "touchdown_speed_mean_mps", "{:.2f}")])
    return table(["profile", "fell", "highest trunk (m)", "pauses", "peak roll / pitch (rad)",
                  "RMS roll / pitch (rad)", "impact proxy dB(rel to default-like)", "touchdown speed (m/s)"], lines)


def course_rows(data, key):
    lines = []
    for r in data:
        lines.append([r[key], yes_no(r["course_completed"]), fell(r), num(r, "stair_pauses", "{:.0f}"),
                      num(r, "side_touchdowns", "{:.0f}"),
                      num(r, "final_x_m", "{:.2f}"), pair(r, "max_abs_roll_rad", "max_abs_pitch_rad"),
                      (r.get("failure_reason") or "—")[:60]])
    return lines


def block_e5_course(report):
    data = rows(report, "e5-course")
    done = sum(1 for r in data if r["course_completed"] == "true")
    rolls = sorted(float(r["max_abs_roll_rad"]) for r in data)
    text = (f"**{done} of {len(data)}** evaluation seeds complete the course. Peak roll "
            f"{rolls[0]:.3f}–{rolls[-1]:.3f} rad (median {rolls[len(rolls) // 2]:.3f}).\n\n")
    return text + table(["seed", "completed", "fell", "pauses", "toe on a riser", "final x (m)", "peak roll / pitch (rad)",
                         "why it fell"], course_rows(data, "seed"))


def block_e5_variants(report):
    data = rows(report, "e5-variants")
    rises = sorted({r["terrain.rise"] for r in data}, key=float)
    treads = sorted({r["terrain.tread"] for r in data}, key=float)
    cells = {}
    for r in data:
        cells.setdefault((r["terrain.rise"], r["terrain.tread"]), []).append(r)
    lines = []
    for rise in rises:
        line = [f"{float(rise):.2f} m"]
        for tread in treads:
            runs = cells.get((rise, tread), [])
            done = sum(1 for r in runs if r["course_completed"] == "true")
            text = f"{done} / {len(runs)}" if runs else "—"
            failed = [r for r in runs if r["course_completed"] != "true"]
            if failed:
                why = (failed[0].get("failure_reason") or "did not finish the course")[:50]
                text = f"**{text}** ({why})"
            line.append(text)
        lines.append(line)
    done = sum(1 for r in data if r["course_completed"] == "true")
    return (f"{done} of {len(data)} runs completed (9 variants x {len(data) // max(len(cells), 1)} sensor seeds; "
            "each cell: completed / runs).\n\n" + table(["rise / tread"] + [f"{float(t):.2f} m" for t in treads], lines))


def block_report_runs(report):
    info = json.load(open(os.path.join(report, "report.json")))
    lines = [[e["id"], e["ran"], e["kept"], e["failed"], f"{e['wall_time_s']:.0f}"] for e in info["experiments"]]
    return (table(["experiment", "runs run", "runs kept (this commit)", "failed to run", "wall time (s)"], lines) +
            f"\n\nWhole report: {info['wall_time_s'] / 60:.1f} min wall time, {info['jobs']} runs in parallel.")


def run_benchmarks(bench_dir, out):
    os.makedirs(out, exist_ok=True)
    for name in sorted(os.listdir(bench_dir)):
        exe = os.path.join(bench_dir, name)
        if not (name.startswith("bench_") and os.access(exe, os.X_OK) and os.path.isfile(exe)):
            continue
        print(f"  bench {name}", flush=True)
        subprocess.run([exe, "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true",
                        "--benchmark_min_time=0.2", f"--benchmark_out={os.path.join(out, name + '.json')}",
                        "--benchmark_out_format=json"], stdout=subprocess.DEVNULL, check=False)


def block_bench(report):
    folder = os.path.join(report, "bench")
    lines = []
    for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
        data = json.load(open(os.path.join(folder, name)))
        for b in data.get("benchmarks", []):
            if b.get("aggregate_name") != "median":
                continue
            unit = b.get("time_unit", "ns")
            lines.append([name[:-5], b["run_name"], f"{b['cpu_time']:.3g} {unit}", f"{b['real_time']:.3g} {unit}"])
    if not lines:
        return "Benchmarks not run (`quietstep report --bench build/release/bench`)."
    return table(["program", "benchmark", "median CPU time", "median wall time"], lines)


GENERATORS = {
    "claims": block_claims, "basics": block_basics, "estimation": block_estimation, "e1": block_e1,
    "e1-push": block_e1_push, "e1-drag": block_e1_drag, "e2": block_e2, "e3": block_e3, "e4": block_e4, "e4-low-friction": block_e4_low_friction, "e5-stairs": block_e5_stairs, "e5-course": block_e5_course,
    "e5-variants": block_e5_variants, "report-runs": block_report_runs, "bench": block_bench,
}

FIGURES = [("plot_e1.py", "e1"), ("plot_e1_push.py", "e1-push"), ("plot_e2.py", "e2"), ("plot_e3.py", "e3"), ("plot_e4.py", "e4"),
           ("plot_e5.py", "e5-stairs")]

BLOCK = re.compile(r"(<!-- BEGIN GENERATED ([\w-]+) -->\n)(.*?)(<!-- END GENERATED \2 -->)", re.S)


def provenance(report):
    info = json.load(open(os.path.join(report, "report.json")))
    return f"_Generated by `quietstep report` from commit `{info['commit']}` on {info['date']}, {info['machine']}._\n\n"


def rewrite(docs, report):
    text = open(docs).read()
    found = set()
    head = provenance(report)

    def replace(m):
        name = m.group(2)
        if name not in GENERATORS:
            raise SystemExit(f"report.py: {docs} has a block '{name}' no generator knows")
        found.add(name)
        return m.group(1) + head + GENERATORS[name](report) + "\n" + m.group(4)

    text = BLOCK.sub(replace, text)
    missing = set(GENERATORS) - found
    if missing:
        raise SystemExit(f"report.py: {docs} lacks the blocks {sorted(missing)}")
    open(docs, "w").write(text)
    print(f"  rewrote {len(found)} generated blocks of {docs}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--report", default="out/report")
    p.add_argument("--docs", default="docs/experiments.md")
    p.add_argument("--figures", default="docs/figures")
    p.add_argument("--bench", default="", help="folder of the benchmark programs to run first")
    a = p.parse_args()
    if a.bench:
        run_benchmarks(a.bench, os.path.join(a.report, "bench"))
    os.makedirs(a.figures, exist_ok=True)
    for script, exp in FIGURES:
        r = subprocess.run([sys.executable, os.path.join(HERE, script), os.path.join(a.report, exp), a.figures],
                           stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            raise SystemExit(f"report.py: {script} failed")
    print(f"  redrew the figures in {a.figures}")
    rewrite(a.docs, a.report)


if __name__ == "__main__":
    main()
