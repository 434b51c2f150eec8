"""One "host" of the two-host test (test_multihost.py), run inside its network namespace.

``python multihost.py a DOMAIN PEER_IP LOGDIR``: the operator station: emulated CyberGlove
and Flock of Birds on pseudo-terminals, ``cyberglove_driver``, ``fob_driver``,
``hand_mapper``, and a sequence publisher (``/multihost/seq``, std_msgs/Header with the
sequence number in ``stamp.sec``, reliable, 50 Hz). Prints ``A READY``, runs until stdin
closes.

``python multihost.py b DOMAIN PEER_IP LOGDIR``: the simulator host: ``hand_sim`` and
``recorder``. Waits until the operator's topics are discovered over the link, records,
prints ``RECORDING`` once 1 s of sequence numbers is in, then waits for ``UP`` on stdin
(the test took the link down and up again), records until the sequence publisher is heard
again for 2 s, stops, and prints one JSON line ``RESULT {...}``: the sequence numbers in
the bag, the messages per topic, the recorder's largest gaps from ``/diagnostics``.

Discovery crosses the veth link: ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` and the peer's
address in ``ROS_STATIC_PEERS``.
"""

import json
import os
from pathlib import Path
import sys
import threading
import time

SEQ_TOPIC = '/multihost/seq'
RECORDED = [SEQ_TOPIC, '/cyberglove/joint_states', '/fob/pose', '/hand_sim/joint_states',
            '/hand_sim/palm_pose']


def _env(domain, peer):
    os.environ.update({'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                       'ROS_STATIC_PEERS': peer})
    os.environ.pop('ROS_LOCALHOST_ONLY', None)


def side_a(graph, logdir):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Header

    from graspil_ros.devices.emulators import EmulatorProcess

    glove = EmulatorProcess('cyberglove', logdir / 'glove.tty')
    fob = EmulatorProcess('fob', logdir / 'fob.tty')
    graph.start('cyberglove_driver', params={'port': str(logdir / 'glove.tty')},
                wait_topics=['/cyberglove/joint_states'], timeout=60)
    graph.start('fob_driver', params={'port': str(logdir / 'fob.tty'),
                                      'format': 'position_quaternion'}, timeout=60)
    graph.start('hand_mapper', params={'calibration.file': str(logdir / 'cal.yaml')},
                wait_topics=['/hand_sim/joint_targets'], timeout=60)
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
    pub = graph.node.create_publisher(Header, SEQ_TOPIC, qos)
    seq = [0]

    def tick():
        seq[0] += 1
        msg = Header(frame_id='seq')
        msg.stamp.sec = seq[0]
        pub.publish(msg)

    graph.node.create_timer(0.02, tick)
    print('A READY', flush=True)
    done = threading.Event()
    threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
    graph.spin_until(done.is_set, 600)
    for emu in (glove, fob):
        emu.kill()


def side_b(graph, logdir):
    from diagnostic_msgs.msg import DiagnosticArray
    from rosbags.highlevel import AnyReader

    from graspil_interfaces.srv import StartRecording, StopRecording
    from graspil_ros.ros import qos

    graph.start('hand_sim', params={'state_rate': 50.0, 'marker_rate': 0.0},
                wait_services=['/hand_sim/reset'], timeout=60)
    graph.start('recorder', params={'output_dir': str(logdir / 'bags'), 'topics': RECORDED,
                                    'discovery_period': 0.1},
                wait_services=['/recorder/start'], timeout=60)
    # the operator station's topics, discovered over the link
    graph.wait_for(topics=[SEQ_TOPIC, '/cyberglove/joint_states', '/hand_sim/joint_targets'],
                   timeout=120)
    diags = []
    graph.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append,
                                   qos.RELIABLE)
    seen = []
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Header
    graph.node.create_subscription(Header, SEQ_TOPIC, lambda m: seen.append(
        (time.monotonic(), m.stamp.sec)), QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE))

    def recorder_has_all():
        for arr in diags:
            for st in arr.status:
                if st.name.startswith('recorder') and not {
                        kv.key: kv.value for kv in st.values}.get('waiting_for'):
                    return True
        return False

    assert graph.spin_until(recorder_has_all, 60), 'the recorder did not subscribe to all'
    res = graph.call(StartRecording, '/recorder/start', StartRecording.Request(
        name='demo_multihost', operator_name='multihost-test'))
    assert res.success, res.message
    t0 = time.monotonic()
    assert graph.spin_until(lambda: len([s for s in seen if s[0] > t0]) >= 50, 30), (
        f'{len(seen)} sequence numbers heard by the probe; recorder: '
        f'{[[(kv.key, kv.value) for kv in st.values] for arr in diags[-1:] for st in arr.status]}')
    print('RECORDING', flush=True)
    up = threading.Event()
    threading.Thread(target=lambda: (sys.stdin.readline(), up.set()), daemon=True).start()
    assert graph.spin_until(up.is_set, 120)
    t_up = time.monotonic()
    # recovered by themselves: the sequence and the glove are heard again, 2 s of it
    assert graph.spin_until(lambda: len([s for s in seen if s[0] > t_up]) >= 100, 60), \
        'no sequence numbers after the link came back'
    diags.clear()
    assert graph.spin_until(lambda: any(
        st.name.startswith('recorder') and 'max_gap_s /multihost/seq' in
        {kv.key for kv in st.values} for arr in diags for st in arr.status), 10)
    gaps = {}
    for arr in diags:
        for st in arr.status:
            if st.name.startswith('recorder'):
                gaps = {kv.key[len('max_gap_s '):]: float(kv.value) for kv in st.values
                        if kv.key.startswith('max_gap_s ')}
    stop = graph.call(StopRecording, '/recorder/stop', StopRecording.Request())
    assert stop.success, stop.message
    seqs, counts = [], {}
    with AnyReader([Path(stop.bag_path)]) as reader:
        for conn, _, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == SEQ_TOPIC:
                seqs.append(int(reader.deserialize(raw, conn.msgtype).stamp.sec))
    print('RESULT ' + json.dumps({'seqs': seqs, 'counts': counts, 'gaps': gaps,
                                  'bag': stop.bag_path}), flush=True)


def main():
    side, domain, peer, logdir = sys.argv[1], int(sys.argv[2]), sys.argv[3], Path(sys.argv[4])
    _env(domain, peer)
    from graspil_ros.ros.launch import Graph

    with Graph(log_dir=logdir / f'logs_{side}', domain_id=domain, isolated=False,
               probe_name=f'multihost_{side}') as graph:
        try:
            (side_a if side == 'a' else side_b)(graph, logdir)
        except Exception as error:  # noqa: BLE001 - reported to the test with the logs
            import traceback

            print(f'ERROR {error!r} {traceback.format_exc()}', flush=True)
            print(graph.logs(), flush=True)
            return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
