"""`rclrc identify` and `rclrc replay` on the real Panda log (Gaz et al. 2019, ../shared/data/real/): the bounds
that the README states, the outputs' schema, replay's determinism, and the Python API on the same log.

The log is GPL-licensed and not part of the project: it is looked for at $RCLRC_REAL_LOG, else at
<source>/../shared/data/real/panda_gaz2019_traj1.csv. Without it this test exits 77, which ctest reports as
skipped (SKIP_RETURN_CODE), never as passed.
Usage: identify_real_test.py RCLRC_EXECUTABLE SOURCE_DIR PYTHON_MODULE_DIR
"""
import filecmp
import json
import os
import subprocess
import sys
import tempfile

rclrc_exe, source, pydir = sys.argv[1], sys.argv[2], sys.argv[3]
log = os.environ.get("RCLRC_REAL_LOG") or os.path.join(source, "..", "shared", "data", "real",
                                                        "panda_gaz2019_traj1.csv")
if not os.path.isfile(log):
    print("SKIP: real Panda log not found at", log)
    sys.exit(77)


def run(*args):
    proc = subprocess.run([rclrc_exe, *args], capture_output=True, text=True, timeout=600)
    print(" ".join(args), "\n", proc.stdout, proc.stderr)
    assert proc.returncode == 0, proc.returncode
    return proc


# identify: all three methods in one run, default split (2 s skip, 0:0.7 / 0.7:1), alpha 50.
out = tempfile.mkdtemp(prefix="rclrc_identify_real_")
run("identify", log, "--robot", "panda", "--out", out)
s = json.load(open(os.path.join(out, "summary.json")))
assert s["log"] == "panda_gaz2019_traj1.csv" and s["robot"] == "panda"
assert s["samples"] == 20544 and s["N"] == 64
assert abs(s["train_s"][0] - 2.0) < 1e-9 and abs(s["train_s"][1] - s["validate_s"][0]) < 1e-9
assert abs(s["validate_s"][1] - 20.999) < 1e-2
assert len(s["gaps"]) >= 1  # the log has steps of ~8.5 ms
methods = s["methods"]
for name in ["af", "ddf", "idim"]:
    m = methods[name]
    for key in ["alpha", "validation_rel_rms", "validation_rms", "train_lambda_min", "train_condition", "wall_s"]:
        assert key in m, (name, key)
    assert len(m["validation_rms"]) == 7
    assert m["train_lambda_min"] > 0 and m["train_condition"] > 1
assert methods["af"]["alpha"] == 50 and methods["idim"]["alpha"] is None
prior, af, ddf, idim = (methods[k]["validation_rel_rms"] for k in ["prior", "af", "ddf", "idim"])
print(f"validation relative RMS: prior {prior:.4f}, af {af:.4f}, ddf {ddf:.4f}, idim {idim:.4f}")
# The README's claims (issue #9): af at alpha 50 <= 0.047 and >= 20 % below Gaz et al.'s parameters; idim within
# 5 % of af; ddf at the same alpha is worse than af (the paper's point, on real data).
assert af <= 0.047, af
assert af <= 0.8 * prior, (af, prior)
assert abs(idim - af) <= 0.05 * af, (idim, af)
assert ddf > af, (ddf, af)
png = os.path.join(out, "torques.png")
assert os.path.getsize(png) > 10000 and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
ident = open(os.path.join(out, "identified.yaml")).read()
assert "methods:" in ident and "  af:" in ident and "base_parameters:" in ident and "friction:" in ident
assert not [f for f in os.listdir(out) if ".tmp" in f]  # no temporary file left

# replay: rclrc's online learner over the training range (default config: L^2 at alpha 10) vs batch af with the
# same filter.
outs = []
for i in range(2):
    o = tempfile.mkdtemp(prefix="rclrc_replay_real_")
    run("replay", log, "--robot", "panda", "--controller", "rclrc", "--out", o)
    outs.append(o)
r = json.load(open(os.path.join(outs[0], "replay.json")))
assert r["controller"] == "rclrc" and r["alpha"] == 10 and r["filter_order"] == 2
v = r["validation_rel_rms"]
assert set(v) == {"5", "10", "end"}
print(f"replay: {v}, batch af {r['batch_af_validation_rel_rms']:.4f}")
assert v["end"] <= 1.03 * r["batch_af_validation_rel_rms"], v
assert filecmp.cmp(os.path.join(outs[0], "replay.csv"), os.path.join(outs[1], "replay.csv"), shallow=False)
assert open(os.path.join(outs[0], "replay.json")).read().split('"wall_s"')[0] == \
    open(os.path.join(outs[1], "replay.json")).read().split('"wall_s"')[0]
with open(os.path.join(outs[0], "replay.csv")) as f:
    head = f.readline().strip().split(",")
assert head[0] == "t" and head[1] == "W1" and head[64] == "W64" and head[65] == "sigma_e" and head[-1] == "res7"

# The Python API gives the same scores.
sys.path.insert(0, pydir)
import rclrc  # noqa: E402

res = rclrc.identify(rclrc.Robot.panda(), log, method="af", alpha=50)
assert abs(res["validation_rel_rms"] - af) <= 1e-5 * af + 1e-6, (res["validation_rel_rms"], af)
assert abs(res["prior_validation_rel_rms"] - prior) <= 1e-5 * prior + 1e-6
print("ok")
