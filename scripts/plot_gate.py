"""The command line of the figure scripts that `rclrc` starts before its work: `SCRIPT [--wait] DIR`.

With --wait the script has done its imports when this runs, and waits for one line on stdin: "go" draws; end of
input or anything else exits 0 with nothing drawn (the command failed, diverged or was interrupted).
"""
import sys


def out_dir(usage):
    """DIR from sys.argv, after the go-ahead when --wait is given; exits with `usage` on a bad command line."""
    args = sys.argv[1:]
    wait = args[:1] == ["--wait"]
    if wait:
        args = args[1:]
    if len(args) != 1:
        sys.exit(usage)
    if wait and sys.stdin.readline().strip() != "go":
        sys.exit(0)
    return args[0]
