#!/usr/bin/python3
"""`rclrc sweep` on a tiny grid: the job list, the tables' schema and values (each run's own summary.json), a
failing run recorded as a row, grid-file errors and the figure.

usage: sweep_test.py RCLRC_BINARY
"""
import csv
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile

rclrc = sys.argv[1]
exe = os.path.realpath(rclrc)
tmp = tempfile.mkdtemp(prefix="rclrc_sweep_")
ARGS = ["--duration", "1", "--candidates", "2", "--controllers", "rclrc,clrc"]
METRICS = [("link_error_rel", "30"), ("link_error_rel", "100"), ("link_error_rel", "150"),
           ("fric_error_rel", "30"), ("fric_error_rel", "100"), ("fric_error_rel", "150"),
           ("task2_rms_error", None), ("identity_residual_max", None)]


def grid(name, text):
    path = os.path.join(tmp, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def sweep(*args):
    proc = subprocess.run([rclrc, "sweep", *args], capture_output=True, text=True, timeout=300)
    print(proc.stdout, proc.stderr)
    return proc


g = grid("grid.yaml", 'args: %s\nvary: {"--seed": [1, 2], "--noise-qd": [0, 0.001]}\n' % json.dumps(ARGS))
out = os.path.join(tmp, "out")
names = ["seed=1_noise-qd=0", "seed=1_noise-qd=0.001", "seed=2_noise-qd=0", "seed=2_noise-qd=0.001"]
values = [("1", "0"), ("1", "0.001"), ("2", "0"), ("2", "0.001")]  # the last key turns fastest

# The job list: one shell-quoted command line per run, the same executable, nothing run or written.
proc = sweep(g, "--out", out, "--emit-jobs")
assert proc.returncode == 0, proc.returncode
lines = proc.stdout.splitlines()
assert len(lines) == 4, lines
for line, name, (seed, noise) in zip(lines, names, values):
    assert shlex.split(line) == [exe, "reproduce", *ARGS, "--seed", seed, "--noise-qd", noise,
                                 "--out", os.path.join(out, name), "--no-plots"], line
assert not os.path.exists(out)

# The sweep itself, two at once.
proc = sweep(g, "--out", out, "--jobs", "2")
assert proc.returncode == 0, proc.returncode
with open(os.path.join(out, "sweep.csv")) as f:
    rows = list(csv.reader(f))
header = ["run", "seed", "noise-qd", "exit_status", "status"]
for c in ["rclrc", "clrc"]:
    header += ["%s.%s" % (c, m) + (".%s" % at if at else "") for m, at in METRICS]
assert rows[0] == header, rows[0]
assert len(rows) == 5, len(rows)
with open(os.path.join(out, "sweep.json")) as f:
    table = json.load(f)
assert table["vary"] == ["--seed", "--noise-qd"] and table["controllers"] == ["rclrc", "clrc"], table
assert len(table["runs"]) == 4
for row, run, name, (seed, noise) in zip(rows[1:], table["runs"], names, values):
    assert row[:5] == [name, seed, noise, "0", "ok"], row
    assert run["run"] == name and run["options"] == {"--seed": seed, "--noise-qd": noise}, run
    assert run["exit_status"] == 0 and run["ok"] is True and run["status"] == "ok", run
    assert os.path.getsize(os.path.join(out, name, "run.log")) > 0
    with open(os.path.join(out, name, "summary.json")) as f:
        summary = json.load(f)
    cells = iter(row[5:])
    for c in ["rclrc", "clrc"]:
        for m, at in METRICS:
            want = summary["controllers"][c][m]
            want = want[at] if at else want
            got = run["controllers"][c][m]
            got = got[at] if at else got
            assert got == want, (name, c, m, at, got, want)  # exactly the run's own value
            cell = next(cells)
            assert (cell == "" if want is None else float(cell) == want), (name, c, m, at, cell, want)
# The noise makes a difference, the seed too: the runs are not copies of each other.
ends = [r["controllers"]["rclrc"]["link_error_rel"]["150"] for r in table["runs"]]
assert len(set(ends)) == 4, ends
png = os.path.join(out, "sweep.png")
assert os.path.getsize(png) > 5000 and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"

# A failing run is a row with its exit status; the other run and the tables are still there.
g2 = grid("bad_plant.yaml", 'args: %s\nvary: {"--plant": ["rk4", "no-such-plant"]}\n' % json.dumps(ARGS))
out2 = os.path.join(tmp, "out2")
proc = sweep(g2, "--out", out2, "--jobs", "2")
assert proc.returncode == 2, proc.returncode
with open(os.path.join(out2, "sweep.csv")) as f:
    rows = list(csv.reader(f))
assert len(rows) == 3 and len(rows[0]) == 4 + 2 * len(METRICS), rows
ok, bad = rows[1], rows[2]
# A 1 s run reaches no 30 s / 100 s mark and no Task 2: those are null in its summary, empty here; the end
# values ("150" = the end of a shorter run) and the identity residual are there.
assert ok[:4] == ["plant=rk4", "rk4", "0", "ok"], ok
filled = [h for h, v in zip(rows[0], ok) if v]
assert all(any(h.endswith(k) for h in filled) for k in ("link_error_rel.150", "identity_residual_max")), ok
assert bad[0] == "plant=no-such-plant" and bad[2] != "0" and bad[3] == "exit " + bad[2], bad
assert not any(bad[4:]), bad
with open(os.path.join(out2, "sweep.json")) as f:
    runs = json.load(f)["runs"]
assert runs[1]["ok"] is False and runs[1]["exit_status"] != 0 and runs[1]["controllers"] == {}, runs[1]
assert "no-such-plant" in open(os.path.join(out2, "plant=no-such-plant", "run.log")).read()
assert os.path.exists(os.path.join(out2, "sweep.png"))

# --collect (after --emit-jobs on a cluster): tables from the runs' summaries; null, missing and non-numeric
# values are empty cells / null, a missing or unparsable summary is a failed row.
out4 = os.path.join(tmp, "out4")
summaries = {
    names[0]: '{"controllers": {"rclrc": {"link_error_rel": {"30": null, "150": 0.5}, "fric_error_rel": null,'
              ' "task2_rms_error": "nan", "identity_residual_max": 1e-3}}}',
    names[1]: '{"controllers": {"rclrc": ',
    names[3]: '{"controllers": {"rclrc": {"link_error_rel": {"30": 0.25, "100": 1.5e-5, "150": 1e-5}},'
              ' "clrc": {"identity_residual_max": 0.75}}}',
}
for name, text in summaries.items():
    os.makedirs(os.path.join(out4, name))
    with open(os.path.join(out4, name, "summary.json"), "w") as f:
        f.write(text)
proc = sweep(g, "--out", out4, "--collect")
assert proc.returncode == 2, proc.returncode
with open(os.path.join(out4, "sweep.csv")) as f:
    rows = list(csv.reader(f))
assert rows[0] == header, rows[0]  # rclrc first seen, then clrc
blank = [""] * len(METRICS)
assert rows[1] == [names[0], "1", "0", "", "ok", "", "", "0.5", "", "", "", "", "0.001"] + blank, rows[1]
assert rows[2][:4] == [names[1], "1", "0.001", ""] and rows[2][4].startswith("summary.json unreadable"), rows[2]
assert rows[2][5:] == blank * 2, rows[2]
assert rows[3] == [names[2], "2", "0", "", "no summary.json"] + blank * 2, rows[3]
assert rows[4] == [names[3], "2", "0.001", "", "ok", "0.25", "1.5e-05", "1e-05"] + [""] * 5 + [""] * 7 + ["0.75"]
with open(os.path.join(out4, "sweep.json")) as f:
    runs = json.load(f)["runs"]
assert runs[0]["exit_status"] is None and runs[0]["ok"] is True, runs[0]
assert runs[0]["controllers"]["rclrc"] == {
    "link_error_rel": {"30": None, "100": None, "150": 0.5}, "fric_error_rel": {"30": None, "100": None, "150": None},
    "task2_rms_error": None, "identity_residual_max": 1e-3}, runs[0]
assert [r["ok"] for r in runs] == [True, False, False, True], runs
assert runs[3]["controllers"]["rclrc"]["link_error_rel"]["100"] == 1.5e-5, runs[3]
assert os.path.exists(os.path.join(out4, "sweep.png"))  # drawn from the one run that reached 100 s

# `--plots` in args lets the runs draw their figures (and is not passed on).
g3 = grid("plots.yaml", 'args: ["--plots", "--duration", "1"]\nvary: {"--seed": [7]}\n')
proc = sweep(g3, "--out", out, "--emit-jobs")
assert shlex.split(proc.stdout) == [exe, "reproduce", "--duration", "1", "--seed", "7", "--out",
                                    os.path.join(out, "seed=7")], proc.stdout

# Grid-file errors name the file, the field and the reason, and nothing is run.
bad_grids = {
    "unknown.yaml": ('vary: {"--seed": [1]}\nrepeat: 2\n', "repeat: unknown key"),
    "scalar.yaml": ('vary: {"--seed": 3}\n', "vary.--seed: expected a list of values, got a scalar"),
    "empty.yaml": ('vary: {"--seed": []}\n', "vary.--seed: empty list"),
    "dup.yaml": ('vary:\n  --seed: [1]\n  --seed: [2]\n', "vary.--seed: duplicate option"),
    "dupkey.yaml": ('vary: {"--seed": [1]}\nvary: {"--seed": [2]}\n', "vary: duplicate key"),
    "both.yaml": ('args: ["--seed", "3"]\nvary: {"--seed": [1]}\n', "vary.--seed: also given in args"),
    "outargs.yaml": ('args: ["--out", "x"]\nvary: {"--seed": [1]}\n', "args[0]: --out is set by the sweep"),
    "outvary.yaml": ('vary: {"--out": ["a", "b"]}\n', "vary.--out: --out is set by the sweep"),
    "nested.yaml": ('vary: {"--seed": [[1, 2]]}\n', "vary.--seed[0]: expected a scalar (string or number), got a list"),
    "argmap.yaml": ('args: [{"a": 1}]\nvary: {"--seed": [1]}\n', "args[0]: expected a scalar"),
    "novary.yaml": ('args: []\n', "vary: missing"),
    "notopt.yaml": ('vary: {"seed": [1]}\n', "vary.seed: expected an option name"),
    "yaml.yaml": ('vary: {"--seed": [1, 2}\n', "not valid YAML"),
    "list.yaml": ('- 1\n- 2\n', "grid: expected a map with args and vary, got a list"),
}
for name, (text, message) in bad_grids.items():
    path = grid(name, text)
    out3 = os.path.join(tmp, "never")
    proc = sweep(path, "--out", out3)
    assert proc.returncode == 1, (name, proc.returncode)
    assert proc.stderr.startswith("rclrc: " + path + ":") and message in proc.stderr, (name, proc.stderr)
    assert not os.path.exists(out3), name
shutil.rmtree(tmp)
print("sweep: ok")
