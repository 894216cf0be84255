#!/usr/bin/python3
"""Link-parameter error over time of `rclrc reproduce --payload` runs, against the plant's parameters at each
time (the new ones from t_c on), one line per run (docs/payload.md).

usage: plot_payload.py OUT.png LABEL=DIR [LABEL=DIR ...]   (DIR holds rclrc.csv and summary.json)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def relative_error(run_dir, controller="rclrc"):
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    c = summary["controllers"][controller]
    p = c["payload"]
    t_c = p["t_c"]
    with open(os.path.join(run_dir, controller + ".csv")) as f:
        rows = [(float(r["t"]), float(r["w_link_err"])) for r in csv.DictReader(f)]
    at = dict((round(t, 3), e) for t, e in rows)
    # The CSV holds the absolute error ‖W̃‖; the summary's marks give the two norms it is relative to.
    norm_before = at[30.0] / c["link_error_rel"]["30"]
    norm_after = at[round(t_c + 10.0, 3)] / p["link_error_rel"]["+10"]
    t = [r[0] for r in rows]
    e = [r[1] / (norm_before if r[0] < t_c else norm_after) for r in rows]
    return t, e, t_c, p


def main():
    out, runs = sys.argv[1], sys.argv[2:]
    fig, ax = plt.subplots(figsize=(8, 4.2))
    t_c = None
    for spec in runs:
        label, run_dir = spec.split("=", 1)
        t, e, t_c, p = relative_error(run_dir)
        marks = p["link_error_rel"]
        ax.semilogy(t, e, label="%s (+40 s: %.1e, +80 s: %.1e)" % (label, marks["+40"], marks["+80"]), lw=1.2)
    ax.axvline(t_c, color="k", lw=0.8, ls=":")
    for dt, target in [(40.0, 1e-2), (80.0, 1e-3)]:
        ax.plot([t_c + dt], [target], "kv", ms=6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("link parameter error, relative (plant's parameters now)")
    ax.set_title("Panda, 1.5 kg at 0.1 m on link 7 at t_c = %g s, Task 1 again from t_c (targets: ▼)" % t_c,
                 fontsize=9)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
