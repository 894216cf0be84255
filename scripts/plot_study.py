#!/usr/bin/python3
"""Figures of `rclrc reproduce` (the paper's Fig. 2 and Fig. 3), drawn from its CSV logs and summary.json.

usage: plot_study.py [--wait] DIR   -> DIR/fig2_trajectories.png, DIR/fig3_comparison.png
--wait: import first, then read one line from stdin and draw only if it is "go" (end of input: exit 0, nothing
drawn). `rclrc reproduce` starts it that way before the study, so that the imports run beside the simulation.
Uses only numpy and matplotlib from Debian (/usr/bin/python3); the C++ study does not depend on it.
"""
import json
import os
import sys
import traceback

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import LogLocator, NullLocator  # noqa: E402

import plot_gate  # noqa: E402  (beside this script)


FIGURES = ["fig2_trajectories.png", "fig3_comparison.png"]
# The figures are made at the dpi they are saved with, so that tight_layout measures the text the PNG draws: the
# save then reuses those text layouts (a fifth less time for Fig. 3, the one that sets the run's end).
DPI = 120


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

    # The two figures are independent: Fig. 2 in a forked child, Fig. 3 here, on two cores. Each is drawn to
    # a temporary name and both are renamed only when both were made: all figures or none.
    child = os.fork()
    if child == 0:
        status = 1
        try:
            fig2(out, first, n, t, label)
            status = 0
        except BaseException:
            traceback.print_exc()
        finally:
            os._exit(status)
    try:
        fig3(out, logs, names, n, label)
        ok = True
    except Exception:
        traceback.print_exc()
        ok = False
    _, status = os.waitpid(child, 0)
    code = os.waitstatus_to_exitcode(status)
    paths = [os.path.join(out, name) for name in FIGURES]
    blocked = [p for p in paths if os.path.lexists(p) and not os.path.isfile(p)]
    if code != 0:
        why = "Fig. 2 failed (exit status %d)" % code
    elif not ok:
        why = "Fig. 3 failed"
    elif blocked:
        why = "not a regular file: " + ", ".join(blocked)
    else:
        why = None
    done = []
    if why is None:
        try:
            for p in paths:
                os.replace(p + ".tmp", p)
                done.append(p)
            return
        except OSError as e:
            why = str(e)
    for p in done:  # the set is incomplete: none of it stays
        os.remove(p)
    for p in paths:
        if os.path.isfile(p + ".tmp"):
            os.remove(p + ".tmp")
    sys.exit("plot_study.py: " + why)


def fig2(out, first, n, t, label):
    """Fig. 2: desired joint trajectories, and the flange path of Task 2 in the X-Y plane."""
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2), dpi=DPI)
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
    fig.savefig(os.path.join(out, FIGURES[0] + ".tmp"), dpi=DPI, format="png")
    plt.close(fig)


def fig3(out, logs, names, n, label):
    """Fig. 3: (a) ||W~_link||, (b) ||W~_fric||, (c) ||e|| in Task 1, (d) ||e|| in Task 2."""
    fig, ax = plt.subplots(2, 2, figsize=(12, 7.5), dpi=DPI)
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
        # Every decade labelled and gridded, no minor ticks: matplotlib's eight minor ticks per decade over up to
        # twelve decades were 0.3 s of the figure's 0.7 s (issue #12: the figure ends the study's run).
        a.yaxis.set_major_locator(LogLocator(base=10, numticks=30))
        a.yaxis.set_minor_locator(NullLocator())
        a.grid(alpha=0.3)
        a.legend()
    fig.suptitle(label)
    fig.tight_layout()
    fig.savefig(os.path.join(out, FIGURES[1] + ".tmp"), dpi=DPI, format="png")
    plt.close(fig)


if __name__ == "__main__":
    main(plot_gate.out_dir(__doc__))
