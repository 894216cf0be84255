#!/usr/bin/python3
"""summary.json's "parameters" (W, Ŵ, W_e) and scripts/estimate_bias.py: the end-of-run parameters agree with
the summary's errors, and the bias/spread split recovers a known bias and spread on synthetic runs.

usage: estimate_bias_test.py RCLRC_BINARY SCRIPTS_DIR
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

rclrc, scripts = sys.argv[1], sys.argv[2]
script = os.path.join(scripts, "estimate_bias.py")
tmp = tempfile.mkdtemp(prefix="rclrc_bias_")


def run_script(*args):
    p = subprocess.run(["/usr/bin/python3", script, *args], capture_output=True, text=True, timeout=120)
    print(p.stdout, p.stderr)
    return p


# 1. A short study: the parameters are N finite numbers each, and Ŵ's error is the summary's error at the end.
out = os.path.join(tmp, "study")
p = subprocess.run([rclrc, "reproduce", "--out", out, "--duration", "1.5", "--candidates", "2", "--no-plots",
                    "--controllers", "rclrc"], capture_output=True, text=True, timeout=300)
assert p.returncode == 0, p.stderr
s = json.load(open(os.path.join(out, "summary.json")))
c = s["controllers"]["rclrc"]
par = c["parameters"]
N, m = s["N"], s["m"]
W, Wh = np.array(par["W"]), np.array(par["W_hat"])
assert W.shape == (N,) and Wh.shape == (N,) and np.isfinite(W).all() and np.isfinite(Wh).all()
We = np.array(par["W_e"])  # a window is selected within the first second (σ = 0, the IE threshold)
assert We.shape == (N,) and np.isfinite(We).all()
rel_e = np.linalg.norm(We[:m] - W[:m]) / np.linalg.norm(W[:m])
assert abs(rel_e / c["ls_link_error_rel"] - 1) < 1e-5, (rel_e, c["ls_link_error_rel"])
rel = np.linalg.norm(Wh[:m] - W[:m]) / np.linalg.norm(W[:m])
assert abs(rel / c["link_error_rel"]["150"] - 1) < 1e-5, (rel, c["link_error_rel"])
relf = np.linalg.norm(Wh[m:] - W[m:]) / np.linalg.norm(W[m:])
assert abs(relf / c["fric_error_rel"]["150"] - 1) < 1e-5, (relf, c["fric_error_rel"])
assert 0.5 < rel < 1.0  # Ŵ(0) = 0 and 1.5 s of learning: it has moved, not converged


# 2. Synthetic runs: e_i = b + noise with known b and spread.
def write_runs(name, W, errors, m):
    d = os.path.join(tmp, name)
    for i, e in enumerate(errors):
        rd = os.path.join(d, "run%03d" % i)
        os.makedirs(rd)
        summary = {"N": len(W), "m": m, "controllers": {"rclrc": {"parameters": {
            "W": list(W), "W_hat": list(W + e), "W_e": None}}}}
        json.dump(summary, open(os.path.join(rd, "summary.json"), "w"))
    return d


rng = np.random.default_rng(7)
N, m, K = 12, 8, 400
W = rng.normal(size=N) + 2.0
b = np.zeros(N)
b[:m] = 0.03 * rng.normal(size=m)
sd = 0.02
d = write_runs("biased", W, [b + sd * rng.normal(size=N) for _ in range(K)], m)
js = os.path.join(tmp, "biased.json")
p = run_script("--json", js, d)
assert p.returncode == 0, p.stderr
r = json.load(open(js))
assert r["runs"] == K
true_bias = np.linalg.norm(b[:m]) / np.linalg.norm(W[:m])
true_random = sd * math.sqrt(m) / np.linalg.norm(W[:m])
assert abs(r["link"]["bias"] / true_bias - 1) < 0.1, (r["link"], true_bias)
assert abs(r["link"]["random_rms"] / true_random - 1) < 0.05, (r["link"], true_random)
# Friction part: no bias, so the estimate is within the mean's own noise, s/√K (three of it).
true_random_f = sd * math.sqrt(N - m) / np.linalg.norm(W[m:])
assert r["friction"]["bias"] < 3 * true_random_f / math.sqrt(K), r["friction"]
assert abs(r["friction"]["random_rms"] / true_random_f - 1) < 0.1, r["friction"]

# A bias as small as the mean's own noise, s/√K, is still resolved: the s²/K term is what removes that noise
# (150 link parameters, so that the estimate itself is tight).
N2, m2 = 200, 150
W2 = rng.normal(size=N2) + 2.0
b2 = np.zeros(N2)
b2[:m2] = rng.normal(size=m2)
b2 *= sd * math.sqrt(m2) / math.sqrt(K) / np.linalg.norm(b2)  # ‖b‖ = s/√K
d2 = write_runs("small_bias", W2, [b2 + sd * rng.normal(size=N2) for _ in range(K)], m2)
p = run_script("--json", js, d2)
assert p.returncode == 0, p.stderr
r2 = json.load(open(js))
assert abs(r2["link"]["bias"] / (np.linalg.norm(b2[:m2]) / np.linalg.norm(W2[:m2])) - 1) < 0.2, r2["link"]

# Against a reference run whose own error is the bias: no bias is left against it.
ref = write_runs("reference", W, [b], m)
p = run_script("--json", js, "--reference", os.path.join(ref, "run000"), d)
assert p.returncode == 0, p.stderr
r = json.load(open(js))
assert r["link"]["bias_vs_reference"] < 3 * true_random / math.sqrt(K), r["link"]
assert abs(r["link"]["reference_error"] / true_bias - 1) < 1e-9

# Runs of different plants are refused, and a sweep directory without runs.
other = write_runs("other", W * 1.01, [b], m)
p = run_script(d, other)
assert p.returncode != 0 and "not of the same plant" in p.stderr, p.stderr
p = run_script("--of", "W_e", d)  # the synthetic runs have no stored fit (null, as before a selection)
assert p.returncode != 0 and "no parameters.W_e" in p.stderr, p.stderr
os.makedirs(os.path.join(tmp, "empty"))
p = run_script(os.path.join(tmp, "empty"))
assert p.returncode != 0 and "neither a run" in p.stderr, p.stderr
print("ok")
