#!/bin/sh
# Installs the current build into a temporary prefix, builds examples/ against it and runs the example.
# Usage: install_test.sh <cmake> <build dir> <source dir>
set -eu
cmake_cmd=$1
build_dir=$2
source_dir=$3
tmp=$(mktemp -d "${TMPDIR:-/tmp}/rclrc_install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

"$cmake_cmd" --install "$build_dir" --prefix "$tmp/prefix" > "$tmp/install.log"
# The package carries its license.
grep -q "BSD 3-Clause License" "$tmp/prefix/share/doc/rclrc/LICENSE" || { echo "LICENSE not installed"; exit 1; }
"$cmake_cmd" -S "$source_dir/examples" -B "$tmp/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log"
"$cmake_cmd" --build "$tmp/build" > "$tmp/build.log"

# The example must link to the installed library, not to the build tree.
grep -q "rclrc_DIR:PATH=$tmp/prefix/" "$tmp/build/CMakeCache.txt" || { echo "rclrc not found in the prefix"; exit 1; }
ldd "$tmp/build/panda_dynamics" | grep "librclrc" | grep -q "$tmp/prefix/" || {
  echo "example does not load the installed librclrc:"; ldd "$tmp/build/panda_dynamics"; exit 1; }

"$tmp/build/panda_dynamics" | tee "$tmp/out.txt"
grep -q "^M(q_home)" "$tmp/out.txt"
grep -q "^tau(q_home" "$tmp/out.txt"

# The control-loop example: 20 s of RCLRC on the simulated Panda; it exits non-zero unless it tracks and learns.
"$tmp/build/adaptive_control_loop" | tee "$tmp/loop.txt"
grep -q "^rejected inputs: 0" "$tmp/loop.txt"

# The installed command-line tool (when built) finds the installed library too.
if [ -x "$tmp/prefix/bin/rclrc" ]; then "$tmp/prefix/bin/rclrc" info --robot panda; fi
# The installed figure scripts find their helper module (plot_gate.py) beside them: with --wait and no go-ahead
# they import everything and exit 0, drawing nothing.
for s in plot_study.py plot_identify.py; do
  /usr/bin/python3 "$tmp/prefix/share/rclrc/$s" --wait "$tmp/none" < /dev/null || { echo "installed $s fails"; exit 1; }
done
echo "install test passed"
