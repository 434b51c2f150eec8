"""A disk that fills up mid-recording: clear errors, the node keeps running, the bag is kept."""

import shutil
import subprocess

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from test_recorder import read_bag, start_recorder, start_request

from graspil_interfaces.srv import StartRecording, StopRecording
from graspil_ros.bags.recover import recover, RecoverError
from graspil_ros.ros import qos

pytestmark = pytest.mark.ros


@pytest.fixture
def tiny_disk(tmp_path):
    """A 384 KiB tmpfs (needs root and mount rights; skipped otherwise)."""
    mnt = tmp_path / 'tiny'
    mnt.mkdir()
    res = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=384k', 'tmpfs', str(mnt)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here: {res.stderr.strip()}')
    try:
        yield mnt
    finally:
        subprocess.run(['umount', '-l', str(mnt)], check=False)


def test_full_disk_mid_recording(ros_graph, tiny_disk, tmp_path):
    proc = start_recorder(ros_graph, tiny_disk, topics=['/t/big'], min_free_space=0.0,
                          flush_period=0.2)
    diags = []
    ros_graph.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append,
                                       qos.RELIABLE)
    pub = ros_graph.node.create_publisher(JointState, '/t/big', QoSProfile(
        depth=100, reliability=ReliabilityPolicy.RELIABLE))
    assert ros_graph.spin_until(lambda: pub.get_subscription_count() > 0, 20)
    res = ros_graph.call(StartRecording, '/recorder/start', start_request('fills'))
    assert res.success, res.message
    msg = JointState(position=[float(i) for i in range(2000)])     # ~16 kB each
    seq = [0]

    def failed():
        msg.header.stamp.sec = seq[0]
        pub.publish(msg)
        seq[0] += 1
        return any(s.level == s.ERROR and 'full' in s.message
                   for d in diags for s in d.status)
    assert ros_graph.spin_until(failed, 30), 'no disk-full error on /diagnostics'
    assert proc.alive()
    stop = ros_graph.call(StopRecording, '/recorder/stop', StopRecording.Request())
    assert not stop.success and 'disk is full' in stop.message
    assert stop.bag_path.endswith('fills')
    again = ros_graph.call(StartRecording, '/recorder/start', start_request('more'))
    assert not again.success and 'full' in again.message
    assert proc.alive()
    # recovery needs space too: on the full disk it says so ...
    with pytest.raises(RecoverError, match='No space left'):
        recover(tiny_disk / 'fills')
    # ... and on a disk with space what was flushed before the disk filled is readable
    copy = tmp_path / 'fills'
    shutil.copytree(tiny_disk / 'fills', copy)
    recover(copy)
    _, seqs = read_bag(copy)
    got = seqs['/t/big']
    assert len(got) > 3 and got == list(range(len(got)))
