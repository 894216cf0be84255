#!/usr/bin/python3
"""`rclrc reproduce` from a careless or hostile command line (issue 13): each case is a defect that was fixed.

usage: cli_test.py RCLRC_BINARY
"""
import fcntl
import json
import csv
import os
import signal
import subprocess
import sys
import tempfile
import time

rclrc = sys.argv[1]
SHORT = ["--duration", "1", "--candidates", "2", "--controllers", "rclrc"]


def run(*args, timeout=300):
    proc = subprocess.run([rclrc, "reproduce", *args], capture_output=True, text=True, timeout=timeout)
    print("$ rclrc reproduce", " ".join(args), "->", proc.returncode)
    print(proc.stdout, proc.stderr)
    return proc


def case_plot_without_shell():
    # Item 2: --out reached a shell; a quote in it ran `touch`. Now the plotter gets it as one argument.
    base = tempfile.mkdtemp(prefix="rclrc_cli_")
    marker = os.path.join(base, "PWNED")
    out = os.path.join(base, "x'; touch %s; echo '" % marker)
    proc = run("--out", out, *SHORT)
    assert proc.returncode == 0, proc.returncode
    assert not os.path.exists(marker), "the --out text was run by a shell"
    for fig in ["fig2_trajectories.png", "fig3_comparison.png"]:
        assert os.path.getsize(os.path.join(out, fig)) > 10000, fig
    assert "figures:" in proc.stdout


def case_failed_plot_is_reported():
    # Item 2: a failed plot was reported as made. A directory where a figure goes makes savefig fail.
    out = tempfile.mkdtemp(prefix="rclrc_cli_plotfail_")
    os.mkdir(os.path.join(out, "fig2_trajectories.png"))
    proc = run("--out", out, *SHORT)
    assert proc.returncode == 3, proc.returncode
    assert "plotting failed" in proc.stderr and "no figures made" in proc.stderr, proc.stderr
    assert "figures:" not in proc.stdout
    # The figures are drawn in two processes; all or none: Fig. 3 (made) is not left beside the failed Fig. 2,
    # nor a temporary file.
    assert sorted(f for f in os.listdir(out) if f.endswith((".png", ".tmp"))) == ["fig2_trajectories.png"], \
        os.listdir(out)
    # A figure that fails while drawn, in the child (Fig. 2) or in the parent (Fig. 3; a directory where its
    # temporary file goes): the other figure, made, is not left, nor a temporary file.
    for failing in ["fig2_trajectories.png", "fig3_comparison.png"]:
        out = tempfile.mkdtemp(prefix="rclrc_cli_plotfail_draw_")
        os.mkdir(os.path.join(out, failing + ".tmp"))
        proc = run("--out", out, *SHORT)
        assert proc.returncode == 3, proc.returncode
        assert "no figures made" in proc.stderr, proc.stderr
        left = sorted(f for f in os.listdir(out) if f.endswith((".png", ".tmp")))
        assert left == [failing + ".tmp"], (failing, left)


def strict_json(path):
    def no_constants(name):
        raise AssertionError("not JSON: %s in %s" % (name, path))
    with open(path) as f:
        return json.load(f, parse_constant=no_constants)


def case_bad_options_are_rejected():
    # Item 13: --csv-decimation 0 was SIGFPE, nan and negative values passed, "" ran nothing and exited 0,
    # 1e9 s allocated until bad_alloc; item 12: a repeated controller wrote one CSV from two threads.
    out = tempfile.mkdtemp(prefix="rclrc_cli_opts_")
    for args, needle in [(["--csv-decimation", "0"], "--csv-decimation: must be >= 1"),
                         (["--duration", "nan"], "--duration: must be a finite number"),
                         (["--duration", "1e9"], "--duration: must be a finite number in (0, 1e5] s"),
                         (["--noise-qd", "nan"], "--noise-qd: must be a finite number >= 0"),
                         (["--noise-q", "-1"], "--noise-q: must be a finite number >= 0"),
                         (["--noise-seed", "-2"], "--noise-seed: must be in [0, 4294967295]"),
                         (["--coulomb-smoothing", "-1"], "--coulomb-smoothing: must be a finite number >= 0"),
                         (["--controllers", ""], "--controllers: no controller given"),
                         (["--controllers", "rclrc,rclrc"], "--controllers: 'rclrc' given twice"),
                         (["--substeps", "100000"], "--substeps: must be in [1, 1000]")]:
        base = {"--duration": "1", "--candidates": "2", "--controllers": "rclrc"}
        base.update(dict(zip(args[::2], args[1::2])))
        proc = run("--out", out, "--no-plots", *[x for kv in base.items() for x in kv])
        assert proc.returncode == 1, (args, proc.returncode)
        assert needle in proc.stderr, (args, proc.stderr)
    assert not os.path.exists(os.path.join(out, "summary.json"))


def case_summary_is_json_with_nulls():
    # Item 11: marks not reached were 0 (like perfect convergence) and NaN was written as -nan.
    out = tempfile.mkdtemp(prefix="rclrc_cli_json_")
    proc = run("--out", out, "--no-plots", *SHORT)
    assert proc.returncode == 0, proc.returncode
    c = strict_json(os.path.join(out, "summary.json"))["controllers"]["rclrc"]
    assert c["link_error_rel"]["30"] is None and c["link_error_rel"]["100"] is None
    assert c["link_error_rel"]["150"] > 0 and c["task1_rms_error"] > 0
    assert c["task2_rms_error"] is None and c["task2_max_error"] is None  # Task 2 starts at 100 s
    assert c["finite"] is True and c["diverged_at_s"] is None
    # Item 12: complete files only under their names, no temporary left behind.
    assert sorted(f for f in os.listdir(out) if not f.startswith(".")) == [
        "rclrc.csv", "summary.json", "task2_path.csv"], os.listdir(out)


def case_diverged_run_fails():
    # Item 11: a diverged run exited 0 with a table of zeros.
    out = tempfile.mkdtemp(prefix="rclrc_cli_diverge_")
    cfg = os.path.join(out, "explicit.yaml")
    with open(cfg, "w") as f:
        f.write("update: explicit\nGamma: 1.0e6\nprojection_scale: 0\n")  # the projection would bound it
    proc = run("--out", out, "--config", cfg, *SHORT)
    assert proc.returncode == 2, proc.returncode
    assert "rclrc: rclrc diverged at t = " in proc.stderr, proc.stderr
    assert "figures:" not in proc.stdout
    c = strict_json(os.path.join(out, "summary.json"))["controllers"]["rclrc"]
    assert c["finite"] is False and c["diverged_at_s"] >= 0, c
    assert c["link_error_rel"]["150"] is None


def case_locked_output_directory():
    # Item 12: two runs into one --out interleaved silently.
    out = tempfile.mkdtemp(prefix="rclrc_cli_lock_")
    with open(os.path.join(out, ".rclrc.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # stands in for a run in progress
        proc = run("--out", out, "--no-plots", *SHORT)
    assert proc.returncode == 1, proc.returncode
    assert "is in use by another run" in proc.stderr, proc.stderr
    assert not os.path.exists(os.path.join(out, "summary.json"))


def case_interrupted_run_leaves_no_truncated_output():
    # Item 12: SIGTERM left CSVs truncated mid-row under their real names.
    out = tempfile.mkdtemp(prefix="rclrc_cli_kill_")
    proc = subprocess.Popen([rclrc, "reproduce", "--out", out, "--duration", "60", "--candidates", "2",
                             "--controllers", "rclrc", "--no-plots"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while not os.path.exists(os.path.join(out, "rclrc.csv.tmp")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    assert proc.returncode != 0
    for name in ["rclrc.csv", "summary.json", "task2_path.csv"]:
        assert not os.path.exists(os.path.join(out, name)), name


def case_late_model_error_names_the_robot():
    # Item 14: model problems found after loading (trajectory design, base parameters) did not say which file.
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "models", "panda.yaml")
    with open(src) as f:
        text = f.read()
    home = "home: [0.0, -0.6, 0.0, -2.25, 0.0, 1.5, 0.8]"
    assert home in text
    path = os.path.join(tempfile.mkdtemp(prefix="rclrc_cli_edge_"), "edge.yaml")
    with open(path, "w") as f:  # joint 4 at its upper limit: loads, but no trajectory fits around home
        f.write(text.replace(home, "home: [0.0, -0.6, 0.0, -0.0698, 0.0, 1.5, 0.8]"))
    proc = run("--robot", path, "--out", os.path.dirname(path), "--no-plots", *SHORT)
    assert proc.returncode == 1, proc.returncode
    assert ("--robot %s: designExcitingTrajectory" % path) in proc.stderr, proc.stderr


def case_noise_seed_changes_the_noise_only():
    # --noise-seed draws another noise stream for the same Task 1 (--seed keeps the trajectory design).
    def columns(d, prefix):
        with open(os.path.join(d, "rclrc.csv")) as f:
            rows = list(csv.DictReader(f))
        return [[r[k] for k in r if k.startswith(prefix)] for r in rows]
    dirs = []
    for extra in ([], ["--noise-seed", "1"], ["--noise-seed", "7"]):
        d = tempfile.mkdtemp(prefix="rclrc_cli_noise_")
        proc = run("--out", d, "--no-plots", "--noise-qd", "0.01", *SHORT, *extra)
        assert proc.returncode == 0, proc.stderr
        dirs.append(d)
    assert columns(dirs[0], "q_d") == columns(dirs[2], "q_d")  # the same reference
    assert columns(dirs[0], "qd") == columns(dirs[1], "qd")    # --noise-seed 1 is the default stream of --seed 1
    assert columns(dirs[0], "qd") != columns(dirs[2], "qd")    # another stream


def case_plotter_started_early_draws_only_a_complete_study():
    # Issue #12: the plotting child starts before the study and imports while it runs; it must draw nothing for a
    # study that fails or is interrupted, and a failed start of the study must not wait for its import.
    out = tempfile.mkdtemp(prefix="rclrc_cli_gate_")
    t0 = time.time()
    proc = run("--out", out, "--substeps", "0", *SHORT)  # rejected when the study starts, plots on
    assert proc.returncode == 1 and "--substeps: must be in [1, 1000]" in proc.stderr, proc.stderr
    print("rejected in %.2f s" % (time.time() - t0))
    assert not [f for f in os.listdir(out) if f.endswith((".png", ".tmp"))], os.listdir(out)
    # Interrupted: the parent killed mid-study, its child reads the end of its input and draws nothing.
    proc = subprocess.Popen([rclrc, "reproduce", "--out", out, "--duration", "60", "--candidates", "2",
                             "--controllers", "rclrc"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while not os.path.exists(os.path.join(out, "rclrc.csv.tmp")) and time.time() < deadline:
        time.sleep(0.05)
    proc.kill()
    proc.wait(timeout=60)
    time.sleep(2.0)  # time for an orphaned plotter to finish its import and (wrongly) draw
    assert not [f for f in os.listdir(out) if f.endswith(".png")], os.listdir(out)
    # The script itself: --wait draws on "go" only.
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "plot_study.py")
    for stdin in ["", "stop\n"]:  # end of input, or anything but "go": exit 0, nothing drawn
        p = subprocess.run(["/usr/bin/python3", script, "--wait", out], input=stdin, capture_output=True, text=True,
                           timeout=120)
        assert p.returncode == 0, p.stderr
        assert not [f for f in os.listdir(out) if f.endswith(".png")], os.listdir(out)


CASES = [v for k, v in sorted(globals().items()) if k.startswith("case_")]
for c in CASES:
    c()
print("cli test: %d cases OK" % len(CASES))
