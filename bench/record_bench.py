#!/usr/bin/env python3
r"""Recording benchmark: the highest aggregate message rate the recorder keeps without loss.

Publishers of the 9 default demonstration topics (the recorder's ``DEFAULT_TOPICS``) run in
this process (realistic message sizes: 20-joint JointState, 9-actuator JointState targets,
PoseStamped, ContactState with two contacts, GraspTension, FingertipForceCommand); the
``recorder`` node runs in its own process, started with
:class:`graspil_ros.ros.launch.Graph` on an isolated domain. Every message carries a
sequence number (in ``header.stamp.sec``); after each run the bag is read back and every
sequence number of every topic is checked (missing, duplicated). A run is lossless when
nothing is missing.

The peer, measured in the same run on the same machine, is the same recorder on rclpy's
SingleThreadedExecutor (``executor:=single``, the fallback of ``ros/run.py``; ours runs on
the EventsExecutor): one rclpy executor callback per message, as a plain rclpy
raw-subscription recorder does. The ratio of the two lossless rates is reported.

    .venv/bin/python bench/record_bench.py --json bench_out/record.json \\
        --plot bench_out/record.png --rates 250,500,1000,1500 --seconds 60

Output JSON: ``{"lossless_hz": <aggregate msg/s>, "topics": 9, "seconds": ..., "runs":
[...], "peer": {...}, "ratio": ...}``.
"""

import argparse
import json
from pathlib import Path
import struct
import sys
import tempfile
import time

from geometry_msgs.msg import PoseStamped, Vector3
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState

from graspil_interfaces.msg import Contact, ContactState, FingertipForceCommand, GraspTension
from graspil_interfaces.srv import StartRecording, StopRecording
from graspil_ros.hand.layout import ACTUATORS, JOINTS
from graspil_ros.nodes.recorder import DEFAULT_TOPICS
from graspil_ros.ros.launch import Graph


def sample_messages():
    """One realistic message per default topic, as (topic, class, serialized bytes)."""
    js = JointState(name=list(JOINTS), position=[0.1] * len(JOINTS),
                    velocity=[0.0] * len(JOINTS), effort=[0.0] * len(JOINTS))
    glove = JointState(name=[f'sensor_{i}' for i in range(22)], position=[0.2] * 22)
    targets = JointState(name=list(ACTUATORS), position=[0.3] * len(ACTUATORS))
    pose = PoseStamped()
    pose.header.frame_id = 'world'
    pose.pose.orientation.w = 1.0
    contacts = ContactState(contacts=[Contact(finger='thumb', in_contact=True,
                                              normal_force=1.5),
                                      Contact(finger='index', in_contact=True,
                                              normal_force=1.6)])
    contacts.header.frame_id = 'world'
    tension = GraspTension(link_a=['thumb'], link_b=['index'], sigma=[1.6],
                           e12=[Vector3(y=1.0)], finger_names=['thumb', 'index'],
                           internal_forces=[Vector3(y=1.6), Vector3(y=-1.6)])
    forces = FingertipForceCommand(finger_names=['thumb', 'index', 'middle', 'ring',
                                                 'little'], forces=[1.0, 1.6, 0.0, 0.0, 0.0])
    by_topic = {
        '/cyberglove/joint_states': glove,
        '/hand_sim/joint_targets': targets,
        '/hand_sim/palm_target': pose,
        '/hand_sim/palm_pose': pose,
        '/hand_sim/joint_states': js,
        '/hand_sim/contacts': contacts,
        '/hand_sim/tension': tension,
        '/hand_sim/fingertip_forces': forces,
        '/hand_sim/object_pose': pose,
    }
    return [(t, type(by_topic[t]), serialize_message(by_topic[t])) for t in DEFAULT_TOPICS]


def seq_of(raw):
    """Sequence number stored in header.stamp.sec (CDR: 4-byte encapsulation first)."""
    return struct.unpack_from('<i', raw, 4)[0]


def with_seq(template, seq):
    """``template`` with its header.stamp.sec replaced by ``seq``."""
    buf = bytearray(template)
    struct.pack_into('<i', buf, 4, seq)
    return bytes(buf)


def check_bag(bag, n, topics):
    """Count missing and duplicated sequence numbers per topic in ``bag``."""
    seen = {t: [] for t in topics}
    with Reader(bag) as reader:
        for conn, _, raw in reader.messages():
            seen.setdefault(conn.topic, []).append(seq_of(raw))
    out = {}
    for topic in topics:
        got = seen.get(topic, [])
        unique = set(got)
        out[topic] = {'missing': n - len(unique & set(range(n))),
                      'duplicated': len(got) - len(unique)}
    return out


def run_rate(graph, pubs, hz, seconds, out_dir, tag):
    """Publish every topic at ``hz`` for ``seconds`` while recording; return the result."""
    name = f'{tag}_{int(hz)}hz_{int(time.time())}'
    res = graph.call(StartRecording, '/recorder/start', StartRecording.Request(name=name))
    if not res.success:
        raise RuntimeError(res.message)
    n = int(round(hz * seconds))
    t0 = time.monotonic()
    sent = 0
    next_report = t0 + 10.0
    while sent < n:
        due = min(n, int((time.monotonic() - t0) * hz) + 1)
        while sent < due:
            for _, pub, template in pubs:
                pub.publish(with_seq(template, sent))
            sent += 1
        now = time.monotonic()
        if now > next_report:
            print(f'  {tag} {hz:g} Hz: {now - t0:5.1f} s / {seconds:g} s', flush=True)
            next_report += 10.0
        time.sleep(max(0.0, t0 + sent / hz - time.monotonic()))
    elapsed = time.monotonic() - t0
    graph.spin_until(lambda: False, 1.5)          # let the last messages arrive
    stop = graph.call(StopRecording, '/recorder/stop', StopRecording.Request(), timeout=120)
    if not stop.success:
        raise RuntimeError(stop.message)
    per_topic = check_bag(Path(stop.bag_path), n, [t for t, _, _ in pubs])
    missing = sum(v['missing'] for v in per_topic.values())
    return {'per_topic_hz': hz, 'aggregate_hz': hz * len(pubs), 'messages': n * len(pubs),
            'recorded': int(stop.message_count), 'missing': missing,
            'duplicated': sum(v['duplicated'] for v in per_topic.values()),
            'publish_seconds': round(elapsed, 3), 'lossless': missing == 0,
            'per_topic': per_topic}


def sweep(rates, seconds, executor, tag, depth, storage):
    """Start a recorder on ``executor`` and run every rate; return the runs."""
    runs = []
    with tempfile.TemporaryDirectory(prefix='graspil_bench_') as tmp, \
            Graph(log_dir=Path(tmp) / 'logs') as graph:
        graph.start('recorder', params={
            'output_dir': str(Path(tmp) / 'bags'), 'executor': executor,
            'qos_depth': depth, 'storage': storage, 'recover_on_start': False},
            wait_services=['/recorder/start'])
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                         reliability=ReliabilityPolicy.RELIABLE)
        pubs = [(t, graph.node.create_publisher(cls, t, qos), raw)
                for t, cls, raw in sample_messages()]
        if not graph.spin_until(lambda: all(p.get_subscription_count() for _, p, _ in pubs),
                                30):
            raise RuntimeError('the recorder did not subscribe to every topic:\n'
                               + graph.logs())
        for hz in rates:
            print(f'{tag}: {len(pubs)} topics x {hz:g} Hz for {seconds:g} s', flush=True)
            result = run_rate(graph, pubs, hz, seconds, Path(tmp), tag)
            print(f'  -> {result["aggregate_hz"]:g} msg/s: missing {result["missing"]} of '
                  f'{result["messages"]}, duplicated {result["duplicated"]}', flush=True)
            runs.append(result)
            if not result['lossless']:
                break                                # higher rates only lose more
    return runs


def lossless_hz(runs):
    """Highest aggregate rate of a lossless run (0 if none)."""
    return max((r['aggregate_hz'] for r in runs if r['lossless']), default=0.0)


def plot(path, ours, peer):
    """Missing fraction against aggregate rate, ours and the peer."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for runs, label in ((ours, 'recorder (batch take)'), (peer, 'peer: one callback/msg')):
        if runs:
            ax.plot([r['aggregate_hz'] for r in runs],
                    [100.0 * r['missing'] / r['messages'] for r in runs], 'o-', label=label)
    ax.set_xlabel(f'aggregate rate [msg/s] ({len(DEFAULT_TOPICS)} topics)')
    ax.set_ylabel('messages lost [%]')
    ax.set_title('graspil recorder: loss vs. rate')
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)


def main(argv=None):
    """Run the benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--json', metavar='PATH', help='write the results as JSON')
    parser.add_argument('--plot', metavar='PATH', help='write loss vs. rate as PNG')
    parser.add_argument('--rates', default='250,500,1000,1500',
                        help='per-topic rates in Hz, ascending (default 250,500,1000,1500)')
    parser.add_argument('--seconds', type=float, default=60.0,
                        help='seconds per rate (default 60)')
    parser.add_argument('--depth', type=int, default=1000, help='QoS history depth')
    parser.add_argument('--storage', default='mcap', choices=('mcap', 'sqlite3'))
    parser.add_argument('--no-peer', action='store_true', help='skip the peer measurement')
    args = parser.parse_args(argv)
    rates = sorted(float(r) for r in args.rates.split(','))
    ours = sweep(rates, args.seconds, 'events', 'recorder', args.depth, args.storage)
    peer = [] if args.no_peer else sweep(rates, args.seconds, 'single', 'peer', args.depth,
                                         args.storage)
    result = {'lossless_hz': lossless_hz(ours), 'topics': len(DEFAULT_TOPICS),
              'seconds': args.seconds, 'storage': args.storage, 'runs': ours}
    if peer:
        result['peer'] = {'name': 'same recorder, executor=single (SingleThreadedExecutor)',
                          'lossless_hz': lossless_hz(peer), 'runs': peer}
        result['ratio'] = (result['lossless_hz'] / result['peer']['lossless_hz']
                           if result['peer']['lossless_hz'] else None)
    target = 1000.0 * len(DEFAULT_TOPICS)
    print(f'lossless: {result["lossless_hz"]:g} msg/s aggregate over {len(DEFAULT_TOPICS)} '
          f'topics for {args.seconds:g} s (target {target:g}: '
          f'{"met" if result["lossless_hz"] >= target else "NOT met"})')
    if peer:
        print(f'peer: {result["peer"]["lossless_hz"]:g} msg/s; ratio {result["ratio"]}')
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result, indent=2))
    if args.plot:
        plot(args.plot, ours, peer)
    return 0


if __name__ == '__main__':
    sys.exit(main())
