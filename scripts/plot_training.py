#!/usr/bin/python3
"""The learning curves of a training run, as the paper's Fig. 5: episode length, episode reward
and success rate against environment steps. The success panel shows the rate over the last 100
episodes and, as the paper computes it, over the last 10. Usage:
    plot_training.py TRAIN_LOG.csv OUT.png [TRAIN_LOG.csv ...]   (several logs: one line each,
                                                                   labelled by their folder)
Exit status: 0 drawn, 2 bad usage or an unreadable log, 3 when matplotlib is missing."""
import csv
import os
import sys


def moving(values, window):
    out, total = [], 0.0
    for i, v in enumerate(values):
        total += v
        if i >= window:
            total -= values[i - window]
        out.append(total / min(i + 1, window))
    return out


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[-3].strip(), file=sys.stderr)
        return 2
    logs, out = [argv[1]] + argv[3:], argv[2]
    runs = []
    for path in logs:
        try:
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
            steps = [int(r["step"]) for r in rows]
            length = [float(r["length"]) for r in rows]
            reward = [float(r["reward"]) for r in rows]
            success = [float(r["success"]) for r in rows]
        except (OSError, KeyError, ValueError) as e:
            print(f"error: {path}: not a training log ({e})", file=sys.stderr)
            return 2
        label = os.path.basename(os.path.dirname(os.path.abspath(path)))
        runs.append((label, steps, length, reward, success))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("error: matplotlib is missing (Debian: python3-matplotlib)", file=sys.stderr)
        return 3
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for label, steps, length, reward, success in runs:
        tag = f"{label}: " if len(runs) > 1 else ""
        axes[0].plot(steps, moving(length, 100), label=f"{tag}mean of last 100")
        axes[1].plot(steps, moving(reward, 100), label=f"{tag}mean of last 100")
        axes[2].plot(steps, [100 * v for v in moving(success, 10)], alpha=0.35,
                     label=f"{tag}last 10 (the paper's)")
        axes[2].plot(steps, [100 * v for v in moving(success, 100)], label=f"{tag}last 100")
    for ax, title in zip(axes, ["episode length", "episode reward", "success rate (%)"]):
        ax.set_title(title)
        ax.set_xlabel("environment steps")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[2].set_ylim(-2, 102)
    fig.tight_layout()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
