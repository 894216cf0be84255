#!/usr/bin/python3
"""Short `rclrc reproduce --payload` run: the summary's payload object (t_c, marks finite or null) and the
option checks.

usage: reproduce_payload_test.py RCLRC_BINARY
"""
import json
import math
import os
import subprocess
import sys
import tempfile

rclrc = sys.argv[1]


def run(*args):
    out = tempfile.mkdtemp(prefix="rclrc_payload_")
    proc = subprocess.run([rclrc, "reproduce", "--out", out, "--no-plots", *args], capture_output=True, text=True,
                          timeout=600)
    return proc, out


# Task 1 is 30 s: the payload comes at 31 s, the run ends at 42 s, so +10 is reached and +40, +80 are not.
cfg = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
cfg.write("restart_threshold: 1e-3\nexpiry_rate: 0.01\n")
cfg.close()
proc, out = run("--duration", "42", "--candidates", "2", "--controllers", "rclrc", "--config", cfg.name,
                "--payload", "1.5,0,0,0.1", "--payload-time", "31")
print(proc.stdout, proc.stderr)
assert proc.returncode == 0, proc.returncode
s = json.load(open(os.path.join(out, "summary.json")))
c = s["controllers"]["rclrc"]
assert c["finite"] is True
p = c["payload"]
assert p["t_c"] == 31 and p["mass"] == 1.5 and p["com"] == [0, 0, 0.1], p
assert set(p["link_error_rel"]) == {"+10", "+40", "+80"}, p
e10 = p["link_error_rel"]["+10"]
assert isinstance(e10, float) and math.isfinite(e10) and 0 < e10 < 1, p
assert p["link_error_rel"]["+40"] is None and p["link_error_rel"]["+80"] is None, p
x = c["expiry"]  # the rule is on in this run's config
assert isinstance(x["restarts"], int) and x["restarts"] >= 0, x
assert x["residual_statistic_max"] is None or math.isfinite(x["residual_statistic_max"]), x
assert c["task2_rms_error"] is None  # the payload schedule has no Task 2
assert c["link_error_rel"]["100"] is None

# Without --payload the summary has no payload object (the default study's schema is unchanged).
proc, out = run("--duration", "1", "--candidates", "2", "--controllers", "rclrc")
assert proc.returncode == 0, proc.stderr
c = json.load(open(os.path.join(out, "summary.json")))["controllers"]["rclrc"]
assert "payload" not in c and "expiry" not in c, c

# Option checks: each names the option.
for args, needle in [(["--payload", "1.5,0,0"], "--payload"),
                     (["--payload", "1.5,0,0,0.1"], "--payload-time"),
                     (["--payload-time", "40"], "--payload-time"),
                     (["--payload", "-1,0,0,0", "--payload-time", "40"], "--payload"),
                     (["--payload", "1.5,0,0,0.1", "--payload-time", "10"], "--payload-time"),
                     (["--payload", "1.5,0,0,0.1", "--payload-time", "60", "--duration", "50"], "--payload-time")]:
    proc, _ = run("--candidates", "1", "--controllers", "rclrc", *args)
    assert proc.returncode != 0 and needle in proc.stderr, (args, proc.returncode, proc.stderr)
print("reproduce payload test: OK")
