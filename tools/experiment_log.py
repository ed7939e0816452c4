"""Shared reading of a run's log.csv for the tools/plot_e*.py scripts."""
import csv

CONTROLLERS = ["cmpc-fixed", "cmpc-fast", "nmpc"]
COLORS = {"cmpc-fixed": "tab:red", "cmpc-fast": "tab:orange", "nmpc": "tab:blue"}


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
