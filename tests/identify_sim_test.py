"""Identification checked on simulated data: `rclrc reproduce` writes a noise-free closed-loop log (matched,
smooth Coulomb friction), `rclrc identify --method af` recovers the plant's base and friction parameters from it
to <= 1e-4 relative, and `rclrc replay` reads the same log. Also the CLI's errors for bad logs.
Usage: identify_sim_test.py RCLRC_EXECUTABLE PYTHON_MODULE_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import yaml

rclrc_exe, pydir = sys.argv[1], sys.argv[2]
sys.path.insert(0, pydir)
import rclrc  # noqa: E402


def run(*args, expect=0):
    proc = subprocess.run([rclrc_exe, *args], capture_output=True, text=True, timeout=600)
    print(" ".join(args), "\n", proc.stdout, proc.stderr)
    assert proc.returncode == expect, proc.returncode
    return proc


sim = tempfile.mkdtemp(prefix="rclrc_idsim_")
run("reproduce", "--out", sim, "--duration", "20", "--controllers", "rclrc", "--csv-decimation", "1", "--no-plots")
log = os.path.join(sim, "rclrc.csv")
out = tempfile.mkdtemp(prefix="rclrc_idsim_out_")
# The study's torque is a command held over each 1 ms period (--tau-hold previous); its plant uses tanh(qd/0.01).
# Measured: base 1.4e-5, friction 6.1e-5 (the floor of the filtered identity on the RK4 plant, NOTES §5).
run("identify", log, "--out", out, "--method", "af,idim", "--tau-hold", "previous", "--coulomb-smoothing", "0.01")
s = json.load(open(os.path.join(out, "summary.json")))
assert s["samples"] == 20000 and s["N"] == 64 and s["gaps"] == []
ident = yaml.safe_load(open(os.path.join(out, "identified.yaml")))
robot = rclrc.Robot.panda()
bp = robot.base_parameters()
Wb, Wf = bp.P_p @ robot.parameters(), robot.friction_parameters()
af = ident["methods"]["af"]
est_b = np.array([p["value"] for p in af["base_parameters"]])
assert [p["name"] for p in af["base_parameters"]] == list(bp.names)
est_f = np.concatenate([af["friction"][k] for k in ("viscous", "coulomb", "offset")])
el, ef = np.linalg.norm(est_b - Wb) / np.linalg.norm(Wb), np.linalg.norm(est_f - Wf) / np.linalg.norm(Wf)
print(f"af on the simulated log: base {el:.3g}, friction {ef:.3g}")
assert el <= 1e-4 and ef <= 1e-4, (el, ef)
assert s["methods"]["af"]["validation_rel_rms"] < 1e-3
assert not os.path.exists(os.path.join(out, "torques.png")) or os.path.getsize(os.path.join(out, "torques.png")) > 0

rep = tempfile.mkdtemp(prefix="rclrc_idsim_replay_")
run("replay", log, "--out", rep, "--tau-hold", "previous", "--coulomb-smoothing", "0.01", "--csv-decimation", "100")
r = json.load(open(os.path.join(rep, "replay.json")))
assert r["validation_rel_rms"]["end"] < r["validation_rel_rms"]["5"] or r["validation_rel_rms"]["5"] < 1e-2

# Bad logs and options: a clear message naming the file and line, exit 1, no output written.
bad = os.path.join(out, "bad.csv")
with open(log) as f, open(bad, "w") as g:
    for i, line in enumerate(f):
        g.write(line if i != 5 else line.replace(",", ",x", 1))
        if i > 10:
            break
bad_out = os.path.join(out, "bad_out")
p = run("identify", bad, "--out", bad_out, expect=1)
assert "bad.csv: line 6: column 2 (q1): not a number" in p.stderr, p.stderr
assert not os.path.exists(os.path.join(bad_out, "summary.json"))
p = run("identify", log, "--out", bad_out, "--train", "0.9:0.1", expect=1)
assert "--train" in p.stderr or "train" in p.stderr
p = run("identify", log, "--out", bad_out, "--method", "af,ls", expect=1)
assert "unknown identification method 'ls'" in p.stderr
# The figure's child is started before the work (issue #12): a failed command ends it, nothing is drawn.
assert not os.path.exists(os.path.join(bad_out, "torques.png"))
print("ok")
