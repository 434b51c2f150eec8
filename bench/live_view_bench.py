"""Does the live view slow the simulator? hand_sim's real-time factor with gui on and off.

Run under an X display (``xvfb-run -s '-screen 0 1024x768x24' .venv/bin/python
bench/live_view_bench.py``). hand_sim runs wall-clock locked (``realtime: true``, the
teleoperation setting), so 1.0 is the target; the peer is the same node without the view,
in the same minutes, alternating. Each run waits ``--settle`` s (the window opens), then
counts the sim time ``/clock`` advances in ``--window`` s of wall time.
"""

import argparse
import os
import time

from rosgraph_msgs.msg import Clock

from graspil_ros.ros.launch import Graph


def one(gui, settle, window):
    with Graph() as graph:
        graph.env['DISPLAY'] = os.environ.get('DISPLAY', '')
        graph.start('hand_sim', params={'gui': gui}, wait_topics=['/clock'], timeout=60)
        ticks = []
        graph.node.create_subscription(Clock, '/clock', ticks.append, 10)
        graph.spin_until(lambda: False, settle)
        t0, c0 = time.monotonic(), ticks[-1].clock
        graph.spin_until(lambda: False, window)
        wall = time.monotonic() - t0
        c1 = ticks[-1].clock
        return ((c1.sec - c0.sec) + (c1.nanosec - c0.nanosec) * 1e-9) / wall


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--settle', type=float, default=15.0)
    parser.add_argument('--window', type=float, default=5.0)
    args = parser.parse_args()
    if not os.environ.get('DISPLAY'):
        raise SystemExit('no DISPLAY: run under xvfb-run (see the docstring)')
    results = {True: [], False: []}
    for k in range(args.runs):
        for gui in (False, True):
            rtf = one(gui, args.settle, args.window)
            results[gui].append(rtf)
            print(f'run {k + 1}: gui={gui!s:5} real-time factor {rtf:.3f}', flush=True)
    print(f'load: {open("/proc/loadavg").read().split()[:3]}')
    for gui, v in results.items():
        print(f'gui={gui!s:5} best {max(v):.3f}, range {min(v):.3f}-{max(v):.3f} '
              f'({len(v)} runs)')


if __name__ == '__main__':
    main()
