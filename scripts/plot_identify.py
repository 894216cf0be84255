"""Figure of `rclrc identify`: measured vs predicted joint torque per joint over the validation range.

Usage: /usr/bin/python3 plot_identify.py [--wait] DIR   (reads DIR/validation.csv, writes DIR/torques.png)
--wait: import first, then read one line from stdin and draw only if it is "go" (end of input: exit 0, nothing
drawn). `rclrc identify` starts it that way before its work, so that the imports run beside it.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import plot_gate  # noqa: E402  (beside this script)


def main(out):
    path = os.path.join(out, "validation.csv")
    with open(path) as f:
        header = f.readline().strip().split(",")
        body = f.read()
    # One parse of the whole body (np.loadtxt is several times slower on ~6k x 36 cells).
    data = np.array(body.replace("\n", ",").rstrip(",").split(","), dtype=float).reshape(-1, len(header))
    data = data[::4]  # 250 Hz is plenty for torques smoothed to ~30 Hz, and 4x faster to draw
    t = data[:, 0]
    n = sum(1 for h in header if h.startswith("tau"))
    methods = []
    for h in header[1 + n:]:
        name = h.rstrip("0123456789")
        if name not in methods:
            methods.append(name)
    fig, axes = plt.subplots(n, 1, figsize=(10, 1.7 * n + 0.8), sharex=True, squeeze=False)
    for j in range(n):
        ax = axes[j, 0]
        ax.plot(t, data[:, 1 + j], color="k", lw=1.6, label="measured (smoothed)")
        for i, m in enumerate(methods):
            col = header.index(f"{m}{j + 1}")
            ax.plot(t, data[:, col], lw=0.9, ls="--" if m == "prior" else "-", label=m)
        ax.set_ylabel(f"$\\tau_{j + 1}$ [N m]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", ncol=len(methods) + 1, fontsize=8)
    axes[-1, 0].set_xlabel("t [s] (validation range)")
    fig.suptitle("rclrc identify: measured vs predicted joint torque")
    fig.tight_layout()
    tmp = os.path.join(out, ".torques.tmp.png")
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, os.path.join(out, "torques.png"))


if __name__ == "__main__":
    main(plot_gate.out_dir(__doc__))
