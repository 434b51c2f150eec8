#!/usr/bin/env bash
# Builds the graspil_interfaces package (msg_defs/) with plain cmake into the venv, which
# the PyPI Jazzy wheels use as their ROS prefix. Each step names itself when it fails.
set -u
venv="$(cd "${1:?usage: build_interfaces.sh VENV [BUILD_DIR] [SOURCE_DIR]}" && pwd)"
src="$(cd "${3:-$(dirname "$0")/../msg_defs}" && pwd)"
build="${2:-$(dirname "$0")/../build/graspil_interfaces}"
mkdir -p "$build"
build="$(cd "$build" && pwd)"
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export PATH="$venv/bin:$PATH"

step() {  # step NAME LOG COMMAND...
  local name="$1" log="$2"
  shift 2
  echo "graspil_interfaces: $name"
  if ! "$@" >"$log" 2>&1; then
    echo "graspil_interfaces: step '$name' failed; its errors and last lines ($log):" >&2
    grep -m 8 -iE -A 2 '(error|failed)' "$log" >&2
    echo "..." >&2
    tail -n 12 "$log" >&2
    exit 1
  fi
}

step "cmake configure" "$build/configure.log" \
  cmake -S "$src" -B "$build" \
  -DCMAKE_BUILD_TYPE=Release \
  -DBUILD_TESTING=OFF \
  -DCMAKE_PREFIX_PATH="$venv" \
  -DCMAKE_INSTALL_PREFIX="$venv" \
  -DPython3_EXECUTABLE="$venv/bin/python"
step "cmake build" "$build/build.log" cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)"
step "cmake install" "$build/install.log" cmake --install "$build"
step "import check" "$build/import.log" "$venv/bin/python" -c \
  'from graspil_interfaces.msg import GraspTension; from graspil_interfaces.srv import Learn; GraspTension(); Learn.Request()'
echo "graspil_interfaces: installed into $venv"
