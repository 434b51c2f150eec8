"""Latency from a CyberGlove frame written to a pty to the JointState in another process.

Run by hand: ``.venv/bin/python bench/latency_bench.py [--frames N] [--rate HZ]``.

This process is the glove: it writes 8-bit frames to the master side of a real
pseudo-terminal at ``--rate`` Hz, each frame numbered in its first two sensor values, and
notes the write time. ``cyberglove_driver`` runs as its own process on the slave side
(``configure_device: false``: the bench does not answer commands) and publishes
``/cyberglove/raw`` over DDS; this process's probe node receives it and notes the arrival
time (same monotonic clock). Peer, measured in the same run: the same pty read and decoded
in this process with the same transport and decoder (no ROS, no second process). Target:
p99 < 5 ms. A histogram is written to ``--plot``.
"""

import argparse
import json
import os
import threading
import time

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from graspil_ros.devices import cyberglove  # noqa: E402
from graspil_ros.devices.emulators import PtyEndpoint  # noqa: E402
from graspil_ros.devices.link import DeviceLink  # noqa: E402
from graspil_ros.devices.transports import TransportConfig  # noqa: E402


def frame_for(k):
    """Return frame number ``k`` (its number in sensors 0 and 1)."""
    raw = [128] * 22
    raw[0], raw[1] = 1 + k % 254, 1 + (k // 254) % 254
    return cyberglove.encode_frame(raw)


def number_of(values):
    """Return the frame number from normalised sensor values 0 and 1."""
    a = int(round(values[0] * 254.0))
    b = int(round(values[1] * 254.0))
    return a + 254 * b


def writer(endpoint, n, rate, sent, stop):
    """Write n numbered frames at ``rate`` Hz, noting each write time."""
    period = 1.0 / rate
    t_next = time.monotonic()
    for k in range(n):
        if stop.is_set():
            return
        delay = t_next - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        data = frame_for(k)
        sent[k] = time.monotonic()
        os.write(endpoint.master, data)
        t_next += period


def summary(lat_ms):
    """p50 / p99 / max of latencies in ms."""
    a = np.asarray(lat_ms)
    return {'n': int(a.size), 'p50_ms': round(float(np.percentile(a, 50)), 3),
            'p99_ms': round(float(np.percentile(a, 99)), 3),
            'max_ms': round(float(a.max()), 3)}


def peer_run(n, rate):
    """Measure the same pty, transport and decoder in this process (no DDS)."""
    endpoint = PtyEndpoint()
    link = DeviceLink('cyberglove', TransportConfig(port=endpoint.path))
    link.open()
    sent, got = {}, {}
    stop = threading.Event()
    t = threading.Thread(target=writer, args=(endpoint, n, rate, sent, stop), daemon=True)
    t.start()
    deadline = time.monotonic() + n / rate + 5
    while len(got) < n and time.monotonic() < deadline:
        for rec in link.read(0.05):
            got[number_of(rec.normalised)] = time.monotonic()
    stop.set()
    link.close()
    endpoint.close()
    return [1000 * (got[k] - sent[k]) for k in got if k in sent]


def ros_run(n, rate, warmup, direct=True, priority=0):
    """Measure the driver in its own process, JointState received here."""
    from sensor_msgs.msg import JointState

    from graspil_ros.ros import qos
    from graspil_ros.ros.launch import Graph

    endpoint = PtyEndpoint()
    got = {}

    def on_raw(msg):
        got[number_of(msg.position)] = time.monotonic()
    with Graph() as graph:
        graph.node.create_subscription(JointState, '/cyberglove/raw', on_raw, qos.SENSOR)
        graph.start('cyberglove_driver', params={'port': endpoint.path,
                                                 'configure_device': False,
                                                 'publish_in_reader_thread': direct,
                                                 'reader_priority': priority,
                                                 'data_timeout': 60.0},
                    wait_topics=['/cyberglove/raw'])
        graph.spin_until(lambda: False, 1.0)        # let the subscription match
        sent = {}
        stop = threading.Event()
        total = 100000
        t = threading.Thread(target=writer, args=(endpoint, total, rate, sent, stop),
                             daemon=True)
        t.start()
        # discovery can take seconds on a loaded machine: count from the first frame received
        graph.spin_until(lambda: bool(got), 60)
        first = min(got) + warmup
        last = [time.monotonic()]

        def done():
            if time.monotonic() - last[0] > 2.0:
                last[0] = time.monotonic()
                print(f'  {len([k for k in got if k >= first])}/{n} JointStates received',
                      flush=True)
            return max(sent, default=0) >= first + n + 10
        graph.spin_until(done, n / rate + 60)
        stop.set()
        t.join(5)
        graph.spin_until(lambda: False, 0.3)
    endpoint.close()
    window = range(first, first + n)
    lat = [1000 * (got[k] - sent[k]) for k in window if k in got]
    return lat, len([k for k in window if k not in got])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--frames', type=int, default=2000)
    parser.add_argument('--rate', type=float, default=100.0)
    parser.add_argument('--warmup', type=int, default=100,
                        help='frames not counted after the first one received')
    parser.add_argument('--priority', type=int, default=0,
                        help="driver's reader_priority (SCHED_FIFO 1..99; 0 = normal)")
    parser.add_argument('--plot', default='bench/latency_bench.png')
    parser.add_argument('--json', default='')
    args = parser.parse_args()
    print(f'peer: pty -> decoder in this process, {args.frames} frames at {args.rate} Hz')
    peer = summary(peer_run(args.frames, args.rate))
    print(f'  {peer}')
    results = {'peer': peer}
    for direct in (True, False):
        mode = 'reader-thread publish' if direct else 'executor hand-off'
        print(f'ros ({mode}): pty -> cyberglove_driver process -> DDS -> this process, '
              f'{args.frames} frames (+{args.warmup} warm-up)')
        lat, lost = ros_run(args.frames, args.rate, args.warmup, direct, args.priority)
        ros = summary(lat)
        ros['lost'] = lost
        print(f'  {ros}')
        results['ros_direct' if direct else 'ros_executor'] = dict(ros, latencies=lat)
    ros = results['ros_direct']
    ratio = ros['p99_ms'] / peer['p99_ms'] if peer['p99_ms'] else float('inf')
    verdict = 'meets' if ros['p99_ms'] < 5.0 else 'MISSES'
    print(f'p99 {ros["p99_ms"]} ms ({verdict} the 5 ms target), {ratio:.1f}x the in-process '
          f'peer p99 {peer["p99_ms"]} ms; executor hand-off p99 '
          f'{results["ros_executor"]["p99_ms"]} ms')
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({k: {kk: vv for kk, vv in v.items() if kk != 'latencies'}
                       for k, v in results.items()}, f, indent=2)
    fig, ax = plt.subplots(figsize=(8, 4))
    for key, label in (('ros_direct', 'reader-thread publish'),
                       ('ros_executor', 'executor hand-off')):
        r = results[key]
        ax.hist(np.clip(r['latencies'], 0, 20), bins=np.linspace(0, 20, 201), alpha=0.6,
                label=f'{label} (p99 {r["p99_ms"]} ms)')
    ax.axvline(5.0, color='tab:red', linestyle='--', label='target p99 5 ms')
    ax.set_xlabel('frame written to pty -> JointState received, ms')
    ax.set_ylabel('frames')
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f'plot: {args.plot}')


if __name__ == '__main__':
    main()
