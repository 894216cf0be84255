#!/usr/bin/python3
"""Figures of `rclrc reproduce` (the paper's Fig. 2 and Fig. 3), drawn from its CSV logs and summary.json.

usage: plot_study.py DIR   -> DIR/fig2_trajectories.png, DIR/fig3_comparison.png
Uses only numpy and matplotlib from Debian (/usr/bin/python3); the C++ study does not depend on it.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def main(out):
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    names = list(summary["controllers"].keys())
    logs = {c: load(os.path.join(out, c + ".csv")) for c in names}
    first = logs[names[0]]
    n = sum(1 for k in first if k.startswith("q_d"))
    t = first["t"]
    label = "%s: n = %d, N = %d (m = %d)" % (summary.get("robot", "?"), n, summary.get("N", 0), summary.get("m", 0))

    # Fig. 2: desired joint trajectories, and the flange path of Task 2 is shown through the joint references.
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    for j in range(1, n + 1):
        ax[0].plot(t, first["q_d%d" % j], lw=0.9, label="$q_{d,%d}$" % j)
    ax[0].set_xlabel("t [s]")
    ax[0].set_ylabel("desired joint position [rad]")
    ax[0].set_title("Desired trajectories: Task 1 (0-30 s), hold, Task 2 (100-150 s)")
    ax[0].legend(ncol=4, fontsize=7)
    ax[0].grid(alpha=0.3)
    xy = os.path.join(out, "task2_path.csv")
    if os.path.exists(xy):
        p = np.loadtxt(xy, delimiter=",", skiprows=1, ndmin=2)
        ax[1].plot(p[:, 1], p[:, 2], lw=1.0)
        ax[1].set_xlabel("x [m] (frame 0)")
        ax[1].set_ylabel("y [m] (frame 0)")
        ax[1].set_title("Task 2: flange path FK(q_d) in the X-Y plane")
        ax[1].axis("equal")
        ax[1].grid(alpha=0.3)
    fig.suptitle(label)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig2_trajectories.png"), dpi=120)
    plt.close(fig)

    # Fig. 3: (a) ||W~_link||, (b) ||W~_fric||, (c) ||e|| in Task 1, (d) ||e|| in Task 2.
    fig, ax = plt.subplots(2, 2, figsize=(12, 7.5))
    for c in names:
        d = logs[c]
        e = np.sqrt(sum(d["e%d" % j] ** 2 for j in range(1, n + 1)))
        ax[0, 0].semilogy(d["t"], np.maximum(d["w_link_err"], 1e-12), label=c.upper())
        ax[0, 1].semilogy(d["t"], np.maximum(d["w_fric_err"], 1e-12), label=c.upper())
        m1 = d["t"] <= 30.0
        m2 = d["t"] >= 100.0
        ax[1, 0].semilogy(d["t"][m1], np.maximum(e[m1], 1e-12), label=c.upper())
        ax[1, 1].semilogy(d["t"][m2], np.maximum(e[m2], 1e-12), label=c.upper())
    titles = [r"(a) $\|\tilde W_{link}\|$", r"(b) $\|\tilde W_{fric}\|$", r"(c) $\|e\|$ in Task 1 [rad]",
              r"(d) $\|e\|$ in Task 2 [rad]"]
    for a, title in zip(ax.flat, titles):
        a.set_title(title)
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3, which="both")
        a.legend()
    fig.suptitle(label)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3_comparison.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
