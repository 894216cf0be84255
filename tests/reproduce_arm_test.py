#!/usr/bin/python3
"""Short `rclrc reproduce --robot ARM` run on a built-in arm (rclrc's RK4 plant and MuJoCo): the summary
carries the arm's name and sizes, the acceleration-free identity holds, the commanded torques stay within the
effort limits and the joints within their limits.

usage: reproduce_arm_test.py RCLRC_BINARY ARM DOF N
"""
import json
import os
import subprocess
import sys
import tempfile

rclrc, arm, dof, N = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])


def run(plant, controllers, duration):
    out = tempfile.mkdtemp(prefix="rclrc_reproduce_%s_%s_" % (arm, plant))
    proc = subprocess.run([rclrc, "reproduce", "--robot", arm, "--out", out, "--duration", str(duration),
                           "--candidates", "8", "--plant", plant, "--controllers", controllers, "--no-plots"],
                          capture_output=True, text=True, timeout=600)
    print(proc.stdout, proc.stderr)
    assert proc.returncode == 0, proc.returncode
    s = json.load(open(os.path.join(out, "summary.json")))
    assert s["robot"] == arm and s["N"] == N and s["plant"] == plant, s
    with open(os.path.join(out, controllers.split(",")[0] + ".csv")) as f:
        header = f.readline().strip().split(",")
    assert header[1:dof + 1] == ["q%d" % j for j in range(1, dof + 1)] and "q%d" % (dof + 1) not in header
    for name, c in s["controllers"].items():
        assert c["finite"] is True, (name, c)
        assert 0 < c["max_torque_ratio"] <= 1.0, (name, c["max_torque_ratio"])
        assert c["max_joint_ratio"] <= 1.0, (name, c["max_joint_ratio"])
        assert c["task1_rms_error"] < 0.1, (name, c["task1_rms_error"])
    return s["controllers"]


c = run("rk4", "rclrc,clrc", 5)
r, d = c["rclrc"], c["clrc"]
assert r["identity_residual_max"] < 2e-3, r["identity_residual_max"]
assert d["identity_residual_max"] > 10 * r["identity_residual_max"]
r2 = run("mujoco", "rclrc", 2)["rclrc"]
assert r2["identity_residual_max"] < 2e-3, r2
print("reproduce %s test: OK" % arm)
