#!/usr/bin/python3
"""`rclrc reproduce` from a careless or hostile command line (issue 13): each case is a defect that was fixed.

usage: cli_test.py RCLRC_BINARY
"""
import os
import subprocess
import sys
import tempfile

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


CASES = [v for k, v in sorted(globals().items()) if k.startswith("case_")]
for c in CASES:
    c()
print("cli test: %d cases OK" % len(CASES))
