#!/usr/bin/python3
"""Plots of a bench folder (like the paper's Fig. 7): planning time of successful episodes and
action attempts per N per agent, as box plots. Usage: plot_bench.py BENCH_DIR

Draws what can be drawn: a plot with no data (no successful episode, so planning time has no
value to put on its log axis) is skipped with one line on stderr, and no old PNG of that name is
left behind. Exit status: 0 when every plot was drawn or skipped for want of data, 2 for bad
usage or an unreadable episodes.csv, 3 when matplotlib is missing."""
import csv
import math
import os
import sys


def plot(plt, folder, rows, key, title, only_success, fname, log):
    agents = list(dict.fromkeys(r["agent"] for r in rows))
    ns = sorted({int(r["N"]) for r in rows})
    data, labels, positions = [], [], []
    for i, n in enumerate(ns):
        for j, a in enumerate(agents):
            v = [float(r[key]) for r in rows if r["agent"] == a and int(r["N"]) == n
                 and (r["success"] == "1" or not only_success)]
            v = [x for x in v if math.isfinite(x) and (x > 0 or not log)]
            data.append(v)
            labels.append(f"{a}\nN={n}")
            positions.append(i * (len(agents) + 1) + j)
    path = os.path.join(folder, fname)
    if os.path.exists(path):
        os.remove(path)
    if not any(data):
        why = "no successful episode" if only_success else "no episode"
        print(f"plot_bench: {fname} not drawn: {why} to plot", file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(2.2 + 1.4 * len(ns) * len(agents), 4.2))
    # A box per cell that has data; an empty cell keeps its label and says so.
    ax.boxplot([d for d in data if d], positions=[p for p, d in zip(positions, data) if d],
               widths=0.7, showfliers=True)
    ax.set_xticks(positions)
    ax.set_xticklabels([lab if d else lab + "\n(none)" for lab, d in zip(labels, data)],
                       fontsize=8)
    ax.set_xlim(min(positions) - 1, max(positions) + 1)
    if log:
        ax.set_yscale("log")
    ax.set_title(title)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)
    plt.close(fig)


def main(folder):
    try:
        with open(os.path.join(folder, "episodes.csv")) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        print(f"plot_bench: cannot read {folder}/episodes.csv: {e.strerror}", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_bench: matplotlib is missing (Debian package python3-matplotlib)",
              file=sys.stderr)
        return 3
    for spec in (("planning_ms", "Planning time (ms), successful episodes", True,
                  "planning_time.png", True),
                 ("attempts", "Action attempts until the episode ends", False, "attempts.png",
                  False)):
        plot(plt, folder, rows, *spec)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: plot_bench.py BENCH_DIR", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
