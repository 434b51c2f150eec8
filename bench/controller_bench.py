"""Benchmark: the controller's achieved rate and period jitter over DDS (run by hand).

Starts hand_sim and controller as separate processes on an isolated domain, learns a quick
tension skill from simulated demonstrations, calls ``/controller/reproduce`` ``--runs``
times and reports the control rate and the p50 / p99 of the measured periods that the
controller itself measured (every tick measures its period), plus the rate at which the
commands arrived in a third process. Peer, measured in the same run and conditions (the
simulator running in another process): a bare rclpy node with a 1 kHz timer and nothing
else (``--peer``), the ceiling for any Python controller on this machine.

    .venv/bin/python bench/controller_bench.py [--runs 3]
"""

import argparse
import re
import subprocess
import sys
import tempfile
import time

import numpy as np


def peer(seconds):
    """Run a bare 1 kHz rclpy timer for ``seconds``; print its rate and jitter."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    rclpy.init()
    node = rclpy.create_node('bench_peer_timer')
    stamps = []
    node.create_timer(0.001, lambda: stamps.append(time.monotonic()))
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.01)
    p = np.diff(stamps)
    print(f'PEER {1.0 / p.mean():.1f} {np.percentile(p, 50) * 1e3:.3f} '
          f'{np.percentile(p, 99) * 1e3:.3f}')
    node.destroy_node()
    rclpy.shutdown()


def main():
    """Run the benchmark; print a table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--runs', type=int, default=3)
    ap.add_argument('--lockstep', action='store_true',
                    help='hand_sim and controller in lock-step')
    ap.add_argument('--peer', type=float, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.peer is not None:
        return peer(args.peer)

    from std_msgs.msg import Float64MultiArray

    from graspil_interfaces.srv import Reproduce
    from graspil_ros.reproduction import pipeline
    from graspil_ros.ros import qos
    from graspil_ros.ros.launch import Graph

    work = tempfile.mkdtemp(prefix='controller_bench_')
    print('learning a quick tension skill from 2 simulated demonstrations ...', flush=True)
    demos = pipeline.demonstration_vectors('simulated', n=2, seed=3, scale=0.6)
    pipeline.learn(demos, 'tension', n_states=4).save(f'{work}/tension.npz')
    rows = []
    with Graph(log_dir=f'{work}/logs') as g:
        from graspil_ros.nodes.hand_sim import LOCKSTEP_PARAMS
        sim = LOCKSTEP_PARAMS if args.lockstep else {
            'state_rate': 1000.0, 'tick_period': 0.001, 'command_timeout': 0.01,
            'marker_rate': 0.0}
        g.start('hand_sim', params=sim, wait_services=['/hand_sim/reset'])
        g.start('controller', params={'model_directory': work, 'bag_directory': work,
                                      'record': False, 'lockstep': args.lockstep},
                wait_services=['/controller/reproduce'])
        arrivals = []
        g.node.create_subscription(Float64MultiArray, '/hand_sim/commands',
                                   lambda m: arrivals.append(time.monotonic()), qos.COMMANDS)
        for k in range(args.runs):
            arrivals.clear()
            req = Reproduce.Request(model='tension', object_radius=0.04, object_mass=0.4,
                                    force_control=True, smoothing=0.0)
            start = time.monotonic()
            res = g.call(Reproduce, '/controller/reproduce', req, timeout=180)
            print(f'  {time.monotonic() - start:.1f} s wall', flush=True)
            m = re.search(r'control rate (\d+) Hz, period p50 ([\d.]+) ms, p99 ([\d.]+) ms',
                          res.message)
            a = np.diff(arrivals) if len(arrivals) > 10 else np.array([np.nan])
            rows.append((float(m.group(1)), float(m.group(2)), float(m.group(3)),
                         1.0 / np.nanmean(a), res.success))
            print(f'run {k + 1}: {res.message}', flush=True)
        # the peer runs while the simulator still runs in its process
        out = subprocess.run([sys.executable, __file__, '--peer', '5'], env=g.env,
                             capture_output=True, text=True, timeout=60).stdout
        p = [float(v) for v in out.split('PEER')[1].split()]
    r = np.array([row[:4] for row in rows])
    print()
    print(f'{"":<32}{"rate Hz":>10}{"p50 ms":>9}{"p99 ms":>9}')
    print(f'{"controller (its own periods)":<32}{r[:, 0].mean():>10.1f}{r[:, 1].mean():>9.3f}'
          f'{r[:, 2].mean():>9.3f}')
    print(f'{"commands arriving at a probe":<32}{r[:, 3].mean():>10.1f}')
    print(f'{"peer: bare rclpy 1 kHz timer":<32}{p[0]:>10.1f}{p[1]:>9.3f}{p[2]:>9.3f}')
    print(f'ratio controller / peer rate: {r[:, 0].mean() / p[0]:.3f}; reproductions '
          f'successful: {sum(row[4] for row in rows)}/{len(rows)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
