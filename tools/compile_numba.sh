#!/usr/bin/env bash
# usage: tools/compile_numba.sh PYTHON
# Compile the numba caches of the simulator, the learning core and the controller
# (graspil_ros.{sim,learning,reproduction}.compile) for the installed copy of graspil_ros
# (run from /, so the venv's site-packages copy is imported: the nodes and the demo run it)
# and for this checkout (the tests import it from here). Each copy has its own cache next
# to its sources; the two copies compile at once, one CPU-bound process each (a clean
# clone on 2 cores, Dec 24: sim 15.5 / 15.7 s, learning 14.0 / 14.4 s, reproduction 11.6 /
# 12.0 s per copy, ~42 s for both). Exits non-zero when either copy fails.
set -uo pipefail
py="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"    # absolute, not resolved: the venv's
modules=(graspil_ros.sim.compile graspil_ros.learning.compile graspil_ros.reproduction.compile)
compile_copy() {
    local m
    for m in "${modules[@]}"; do "$py" -m "$m" || return 1; done
}
(cd / && compile_copy) &
installed=$!
compile_copy
here=$?
wait "$installed"
there=$?
if [ "$here" -ne 0 ] || [ "$there" -ne 0 ]; then
    echo "compile_numba: failed (checkout: exit $here, installed copy: exit $there)" >&2
    exit 1
fi
