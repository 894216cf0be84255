#!/usr/bin/python3
"""Bias and spread of the learned parameters over runs that differ only in their noise stream.

Each run's summary.json holds, per controller, the plant's W, the final estimate Ŵ and the stored data's fit
W_e = Θ_e⁻¹N_e ("parameters"). Over K runs of the same plant and trajectory with independent noise streams
(`rclrc sweep` varying `--noise-seed`), the error e_i = Ŵ_i − W splits into a bias b = E[e] and a random part:
with ē the mean error and s² = Σ‖e_i − ē‖²/(K − 1), E‖ē‖² = ‖b‖² + E‖e − b‖²/K, so ‖b‖² is estimated by
‖ē‖² − s²/K (0 when negative: no bias is resolved). With --reference (a noise-free run of the same seed) the
bias is also given against that run's error, which is the noise-free floor: b − e_0. Norms are relative, the
link part by ‖W_link‖ and the friction part by ‖W_fric‖, as in the study's table.

usage: estimate_bias.py [--controller NAME] [--of W_hat|W_e] [--reference DIR] [--json OUT] DIR [DIR ...]
       (a DIR holding summary.json is one run; a DIR without one, a sweep: its subdirectories are the runs)
"""
import argparse
import json
import math
import os
import statistics
import sys


def fail(msg):
    sys.exit("estimate_bias.py: " + msg)


def load(run_dir, controller, of):
    path = os.path.join(run_dir, "summary.json")
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        fail("%s: %s" % (path, e))
    c = s.get("controllers", {}).get(controller)
    if c is None:
        fail("%s: no controller %r" % (path, controller))
    p = c.get("parameters")
    if not p or p.get(of) is None:
        fail("%s: controller %r has no parameters.%s (a run before any selection, or an older rclrc)"
             % (path, controller, of))
    W, X = p["W"], p[of]
    if len(W) != s["N"] or len(X) != s["N"] or any(v is None for v in W + X):
        fail("%s: parameters of %r are not %d finite numbers" % (path, controller, s["N"]))
    return s["m"], W, X


def runs_of(dirs):
    out = []
    for d in dirs:
        if os.path.exists(os.path.join(d, "summary.json")):
            out.append(d)
        elif os.path.isdir(d):
            sub = sorted(os.path.join(d, e) for e in os.listdir(d)
                         if os.path.exists(os.path.join(d, e, "summary.json")))
            if not sub:
                fail("%s: neither a run (summary.json) nor a sweep (runs in subdirectories)" % d)
            out += sub
        else:
            fail("%s: no such directory" % d)
    return out


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def analyse(runs, reference=None):
    """runs: [(m, W, X)], all of the same plant. Returns the decomposition as a dict."""
    K = len(runs)
    if K < 2:
        fail("needs at least two runs, got %d" % K)
    m, W = runs[0][0], runs[0][1]
    for mi, Wi, _ in runs:
        if mi != m or max(abs(a - b) for a, b in zip(Wi, W)) > 1e-12 * (1 + norm(W)):
            fail("the runs are not of the same plant (their W differ); average only over noise streams")
    E = [[x - w for x, w in zip(X, W)] for _, _, X in runs]
    N = len(W)
    mean = [sum(e[j] for e in E) / K for j in range(N)]
    parts = {"link": (0, m), "friction": (m, N)}
    res = {"runs": K}
    for name, (a, b) in parts.items():
        scale = norm(W[a:b])
        if scale == 0:
            continue
        ind = [norm(e[a:b]) / scale for e in E]
        s2 = sum(norm([e[j] - mean[j] for j in range(a, b)]) ** 2 for e in E) / (K - 1) / scale ** 2
        mean_err = norm(mean[a:b]) / scale
        r = {
            "median": statistics.median(ind),
            "rms": math.sqrt(sum(x * x for x in ind) / K),
            "mean_error": mean_err,                          # ‖ē‖
            "random_rms": math.sqrt(s2),                     # s, one run's random part
            "bias": math.sqrt(max(0.0, mean_err ** 2 - s2 / K)),  # ‖b‖ estimated
        }
        if reference is not None:
            e0 = [x - w for x, w in zip(reference[2], reference[1])]
            r["reference_error"] = norm(e0[a:b]) / scale
            r["bias_vs_reference"] = math.sqrt(max(0.0, norm([mean[j] - e0[j] for j in range(a, b)]) ** 2
                                                   / scale ** 2 - s2 / K))
        res[name] = r
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--controller", default="rclrc")
    ap.add_argument("--of", choices=["W_hat", "W_e"], default="W_hat")
    ap.add_argument("--reference")
    ap.add_argument("--json")
    a = ap.parse_args()
    runs = [load(d, a.controller, a.of) for d in runs_of(a.dirs)]
    ref = load(a.reference, a.controller, a.of) if a.reference else None
    if ref is not None and (ref[0] != runs[0][0] or
                            max(abs(x - y) for x, y in zip(ref[1], runs[0][1])) > 1e-12 * (1 + norm(ref[1]))):
        fail("--reference: not the runs' plant (its W differs)")
    res = analyse(runs, ref)
    res.update({"controller": a.controller, "of": a.of})
    print("%s, %s, %d runs (relative errors)" % (a.controller, a.of, res["runs"]))
    for name in ("link", "friction"):
        if name not in res:
            continue
        r = res[name]
        line = ("  %-8s median %.2e  rms %.2e  |  mean %.2e  bias %.2e  random %.2e per run"
                % (name, r["median"], r["rms"], r["mean_error"], r["bias"], r["random_rms"]))
        if "reference_error" in r:
            line += "  |  noise-free %.2e, bias against it %.2e" % (r["reference_error"], r["bias_vs_reference"])
        print(line)
    if a.json:  # whole or not at all
        tmp = a.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(res, f, indent=1)
        os.replace(tmp, a.json)


if __name__ == "__main__":
    main()
