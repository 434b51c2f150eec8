"""``make setup`` compiles every numba signature the nodes and the experiments run.

The compile modules (``graspil_ros.{sim,learning,reproduction}.compile``) call the compiled
code once so that its cache exists before any node starts; a signature they miss is
compiled by the first process that runs it (10-30 s on a busy machine). On Dec 24 the
teleoperated hand's servo (``servo_torques``) and the fingertips' kinematics
(``kinematics_packed``) were missed: the first hand_sim of a teleop graph after ``make
setup`` compiled both while it started (``NUMBA_DEBUG_CACHE=1``: "index saved" in its log
before it served), and the first process of the checkout that ran a scripted grasp.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]


def test_the_compile_modules_cover_what_the_workload_calls():
    env = {**os.environ, 'PYTHONPATH': str(ROOT)}       # this checkout, as the tests
    done = subprocess.run([sys.executable, str(ROOT / 'test' / 'support' / 'numba_coverage.py')],
                          env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    added = json.loads(done.stdout.strip().splitlines()[-1])
    assert added == {}, ('compiled outside make setup (add a call with these types to the '
                         f'compile module): {added}')
