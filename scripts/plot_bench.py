#!/usr/bin/python3
"""Plots of a bench folder (like the paper's Fig. 7): planning time of successful episodes and
action attempts per N per agent, as box plots. Usage: plot_bench.py BENCH_DIR"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(folder):
    rows = list(csv.DictReader(open(os.path.join(folder, "episodes.csv"))))
    agents = list(dict.fromkeys(r["agent"] for r in rows))
    ns = sorted({int(r["N"]) for r in rows})
    for key, title, only_success, fname, log in (
            ("planning_ms", "Planning time (ms), successful episodes", True, "planning_time.png", True),
            ("attempts", "Action attempts until the episode ends", False, "attempts.png", False)):
        fig, ax = plt.subplots(figsize=(2.2 + 1.4 * len(ns) * len(agents), 4.2))
        data, labels, positions = [], [], []
        for i, n in enumerate(ns):
            for j, a in enumerate(agents):
                v = [float(r[key]) for r in rows if r["agent"] == a and int(r["N"]) == n
                     and (r["success"] == "1" or not only_success)]
                data.append(v if v else [float("nan")])
                labels.append(f"{a}\nN={n}")
                positions.append(i * (len(agents) + 1) + j)
        ax.boxplot(data, positions=positions, widths=0.7, showfliers=True)
        ax.set_xticks(positions)
        ax.set_xticklabels(labels, fontsize=8)
        if log:
            ax.set_yscale("log")
        ax.set_title(title)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        tmp = os.path.join(folder, fname + ".tmp.png")
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, os.path.join(folder, fname))
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_bench.py BENCH_DIR")
    main(sys.argv[1])
