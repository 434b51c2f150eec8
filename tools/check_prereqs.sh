#!/usr/bin/env bash
# Stops `make setup` with one line naming what is missing and how to get it.
set -u
py="${1:-python3.11}"
if ! command -v "$py" >/dev/null 2>&1; then
  echo "make setup: $py not found; install Python 3.11 (Debian: apt-get install python3.11 python3.11-venv, or pyenv install 3.11) or run make PYTHON=/path/to/python3.11" >&2
  exit 1
fi
if ! "$py" -c 'import sys, venv, ensurepip; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
  echo "make setup: $py is not a Python 3.11 with venv and ensurepip; the Jazzy wheels are cp311 only (Debian: apt-get install python3.11-venv)" >&2
  exit 1
fi
for tool in cmake make c++; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "make setup: $tool not found; it builds graspil_interfaces (Debian: apt-get install cmake build-essential)" >&2
    exit 1
  fi
done
