#!/bin/sh
# Xvfb (Debian package xvfb) for test/test_live_view.py, the only thing that needs an X
# display: installed here when that test is present and Xvfb is not. Without root or apt
# the test skips and says why; setup does not fail for it.
[ -f test/test_live_view.py ] || exit 0
command -v Xvfb >/dev/null 2>&1 && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "setup: installing xvfb (Debian package) for test/test_live_view.py"
    export DEBIAN_FRONTEND=noninteractive
    if apt-get update -qq && apt-get install -y -qq xvfb >/dev/null; then
        exit 0
    fi
fi
echo "setup: could not install xvfb (needs root and apt-get); test/test_live_view.py will skip"
exit 0
