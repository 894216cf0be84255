#!/usr/bin/python3
"""Short `rclrc reproduce` run (a few simulated seconds): CSV and JSON schema, figures, sane numbers.

usage: reproduce_test.py RCLRC_BINARY
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

rclrc = sys.argv[1]
out = tempfile.mkdtemp(prefix="rclrc_reproduce_")
proc = subprocess.run([rclrc, "reproduce", "--out", out, "--duration", "3", "--candidates", "4",
                       "--controllers", "rclrc,clrc"], capture_output=True, text=True, timeout=600)
print(proc.stdout, proc.stderr)
assert proc.returncode == 0, proc.returncode
summary = json.load(open(os.path.join(out, "summary.json")))
for key in ["robot", "N", "m", "dt", "wall_s", "controllers"]:
    assert key in summary, key
assert summary["robot"] == "panda" and summary["N"] == 64 and summary["m"] == 43 and summary["dt"] == 0.001
assert set(summary["controllers"]) == {"rclrc", "clrc"}
fields = ["link_error_rel", "fric_error_rel", "task1_rms_error", "task2_rms_error", "task2_max_error",
          "identity_residual_max", "sigma_e", "step_us_median", "step_us_p99"]
for name, c in summary["controllers"].items():
    for f in fields:
        assert f in c, (name, f)
    assert set(c["link_error_rel"]) == {"30", "100", "150"}
    assert c["finite"] is True
    assert 0 < c["link_error_rel"]["150"] <= 1.5, c  # the estimate moves and does not blow up in 3 s
    assert c["task1_rms_error"] < 0.1
    assert c["step_us_median"] > 0
# The acceleration-free identity is far tighter than the DDF one even in 3 s (paper's point).
r, d = summary["controllers"]["rclrc"], summary["controllers"]["clrc"]
assert r["identity_residual_max"] < 2e-3, r["identity_residual_max"]
assert d["identity_residual_max"] > 10 * r["identity_residual_max"]
n = 7
for name in ["rclrc", "clrc"]:
    with open(os.path.join(out, name + ".csv")) as f:
        rows = list(csv.reader(f))
    header = rows[0]
    expect = (["t"] + ["q%d" % j for j in range(1, n + 1)] + ["qd%d" % j for j in range(1, n + 1)] +
              ["q_d%d" % j for j in range(1, n + 1)] +
              ["e%d" % j for j in range(1, n + 1)] + ["tau%d" % j for j in range(1, n + 1)] +
              ["w_link_err", "w_fric_err", "sigma_e"])
    assert header == expect, header
    assert len(rows) - 1 == 300, len(rows)  # 3 s at 1 kHz, one row per 10 steps
    assert abs(float(rows[-1][0]) - 2.99) < 1e-9
for fig in ["fig2_trajectories.png", "fig3_comparison.png"]:
    p = os.path.join(out, fig)
    assert os.path.getsize(p) > 10000, p
    assert open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
# The same study on MuJoCo as the plant: same schema, the acceleration-free identity holds there too.
out2 = tempfile.mkdtemp(prefix="rclrc_reproduce_mujoco_")
proc = subprocess.run([rclrc, "reproduce", "--out", out2, "--duration", "2", "--candidates", "4", "--plant", "mujoco",
                       "--controllers", "rclrc", "--no-plots"], capture_output=True, text=True, timeout=600)
print(proc.stdout, proc.stderr)
assert proc.returncode == 0, proc.returncode
s2 = json.load(open(os.path.join(out2, "summary.json")))
assert s2["plant"] == "mujoco" and summary["plant"] == "rk4"
r2 = s2["controllers"]["rclrc"]
assert r2["finite"] is True and r2["identity_residual_max"] < 2e-3, r2
print("reproduce test: OK")
