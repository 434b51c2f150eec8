"""A node that does not stop says where it is (ros/run.py, ros/launch.py).

SIGUSR1 prints every thread's Python stack into the node's log and the node runs on; a
clean-up slower than ``CLEANUP_DUMP`` prints them by itself and still ends with exit code 0;
the launcher asks only a process that catches the signal (its default action ends a
process).
"""

import os
import signal
import sys
import textwrap
import time

from graspil_ros.ros.launch import NodeProcess
from graspil_ros.ros.run import CLEANUP_DUMP, STACKS_SIGNAL


def _wait_log(proc, text, timeout=20.0):
    deadline = time.monotonic() + timeout
    while text not in proc.log():
        assert time.monotonic() < deadline, f'{text!r} not in the log:\n{proc.log()}'
        assert proc.alive(), f'{proc.name} exited:\n{proc.log()}'
        time.sleep(0.05)


def test_a_node_prints_its_stacks_on_sigusr1_and_runs_on(ros_graph, tmp_path):
    proc = ros_graph.start('hand_mapper', params={'calibration.file': str(tmp_path / 'c.yaml')},
                           wait_services=['/hand_mapper/calibrate'])
    assert proc.catches(STACKS_SIGNAL)
    assert proc.dump_stacks()
    _wait_log(proc, 'most recent call first')
    assert 'in spin' in proc.log()              # the main thread, in ros/run.py's spin loop
    assert proc.alive()
    assert ros_graph.interrupt_all() == []      # it stops at SIGINT as before
    assert proc.popen.returncode == 0


def test_the_launcher_does_not_send_the_signal_to_a_process_that_does_not_catch_it(tmp_path):
    proc = NodeProcess('sleeper', ['sleep', '60'], dict(os.environ), tmp_path / 'sleep.log')
    try:
        assert not proc.catches(STACKS_SIGNAL)
        assert not proc.dump_stacks()
        assert proc.alive()
    finally:
        proc.kill()
    assert proc.popen.returncode == -signal.SIGKILL


def test_a_slow_clean_up_prints_every_stack_and_ends_with_exit_code_0(ros_graph, tmp_path):
    script = tmp_path / 'slow_close.py'
    script.write_text(textwrap.dedent(f"""
        import time
        from rclpy.node import Node
        from graspil_ros.ros.run import run_node

        class SlowClose(Node):
            def __init__(self):
                super().__init__('slow_close')
                self.create_timer(0.05, self.tick)
                self.ticked = False

            def tick(self):
                if not self.ticked:
                    print('spinning', flush=True)
                    self.ticked = True

            def close(self):
                time.sleep({CLEANUP_DUMP + 1.0})

        raise SystemExit(run_node(SlowClose, []))
        """))
    proc = ros_graph.start([sys.executable, str(script)], label='slow_close')
    _wait_log(proc, 'spinning')
    assert proc.stop(timeout=CLEANUP_DUMP + 20.0) == 0
    log = proc.log()
    assert 'most recent call first' in log and 'in close' in log, log
