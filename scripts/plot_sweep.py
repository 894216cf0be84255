#!/usr/bin/python3
"""Figure of `rclrc sweep`: link parameter error at 100 s against the first varied option, one line per
controller, the median over the other varied options with their min-max spread.

usage: plot_sweep.py DIR   (reads DIR/sweep.json) -> DIR/sweep.png
Uses only numpy and matplotlib from Debian (/usr/bin/python3); the C++ sweep does not depend on it.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"rclrc": "tab:blue", "clrc": "tab:orange", "slotine_li": "tab:green", "carc": "tab:red"}


def main(out):
    with open(os.path.join(out, "sweep.json")) as f:
        sweep = json.load(f)
    first = sweep["vary"][0]
    runs = sweep["runs"]
    # The first option's values as categories in grid order: 0 beside 1e-3 and 1e-2 stays readable.
    xs = []
    for r in runs:
        if r["options"][first] not in xs:
            xs.append(r["options"][first])
    fig, ax = plt.subplots(figsize=(7, 4.2))
    drawn = 0
    for k, name in enumerate(sweep["controllers"]):
        med, lo, hi, pos = [], [], [], []
        for i, x in enumerate(xs):
            v = [r["controllers"][name]["link_error_rel"]["100"] for r in runs
                 if r["ok"] and r["options"][first] == x and name in r["controllers"]]
            v = np.array([e for e in v if e is not None and e > 0])
            if v.size:
                pos.append(i + 0.06 * (k - 0.5))  # side by side, so that spreads do not hide each other
                med.append(np.median(v))
                lo.append(v.min())
                hi.append(v.max())
        if not pos:
            continue
        med, lo, hi = np.array(med), np.array(lo), np.array(hi)
        ax.errorbar(pos, med, yerr=[med - lo, hi - med], marker="o", capsize=4, lw=1.2,
                    color=COLORS.get(name), label=name.upper())
        drawn += 1
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels(xs)
    ax.set_xlabel(first)
    ax.set_ylabel(r"link parameter error at 100 s, $\|\tilde W\| / \|\tilde W(0)\|$")
    failed = sum(1 for r in runs if not r["ok"])
    others = ", ".join(sweep["vary"][1:])
    title = "median, min-max over " + others if others else "one run per value"
    if failed:
        title += " (%d failed run%s left out)" % (failed, "s" if failed > 1 else "")
    ax.set_title(title, fontsize=10)
    if drawn:
        ax.set_yscale("log")
        ax.legend()
    else:
        ax.text(0.5, 0.5, "no run reached 100 s", transform=ax.transAxes, ha="center", va="center")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    tmp = os.path.join(out, "sweep.png.tmp%d.png" % os.getpid())
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, os.path.join(out, "sweep.png"))  # whole file or the old one


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
