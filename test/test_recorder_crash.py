"""SIGKILL the recorder mid-demonstration: the bag is readable and lost <= the last second."""

import signal
import time

import pytest
from rosbags.highlevel import AnyReader
from test_recorder import Publishers, read_bag, start_recorder, start_request, TOPICS
import yaml

from graspil_interfaces.srv import StartRecording
from graspil_ros.bags.recover import is_complete, recover

pytestmark = pytest.mark.ros


@pytest.mark.parametrize('storage,compression', [('mcap', 'zstd'), ('sqlite3', 'none')])
def test_sigkill_leaves_a_readable_bag(ros_graph, tmp_path, storage, compression):
    out = tmp_path / 'bags'
    proc = start_recorder(ros_graph, out, storage=storage, compression=compression,
                          flush_period=0.5)
    pubs = Publishers(ros_graph)
    pubs.wait_matched()
    res = ros_graph.call(StartRecording, '/recorder/start',
                         start_request('killed', operator='ana'))
    assert res.success, res.message
    pubs.run(2.5, hz=200.0)
    proc.kill(signal.SIGKILL)          # mid-demonstration, publishers still running
    killed_at = time.monotonic()
    assert not proc.alive()
    bag = out / 'killed'
    assert not is_complete(bag), 'a killed recorder cannot have written metadata.yaml'

    result = recover(bag)
    assert result.recovered and result.message_count > 0
    _, seqs = read_bag(bag)
    for topic in TOPICS:
        got = seqs[topic]
        assert got == list(range(len(got))), f'{topic}: gap or disorder after recovery'
        # everything published more than 1 s before the kill is in the bag
        old_enough = sum(1 for t in pubs.times if t < killed_at - 1.0)
        assert len(got) >= old_enough, (topic, len(got), old_enough)
    with AnyReader([bag]) as reader:
        assert reader.message_count == result.message_count
    sidecar = yaml.safe_load((bag / 'graspil.yaml').read_text())
    assert sidecar['status'] == 'recovered' and sidecar['metadata']['operator'] == 'ana'
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['custom_data']['graspil.metadata.operator'] == 'ana'
    assert not recover(bag).recovered, 'a second recovery must change nothing'


def test_restarted_recorder_recovers_and_refuses_the_name(ros_graph, tmp_path):
    out = tmp_path / 'bags'
    proc = start_recorder(ros_graph, out)
    pubs = Publishers(ros_graph)
    pubs.wait_matched()
    assert ros_graph.call(StartRecording, '/recorder/start', start_request('k')).success
    pubs.run(1.5)
    proc.kill(signal.SIGKILL)
    assert not is_complete(out / 'k')
    # recover_on_start. The killed node's services linger in the DDS graph until its
    # participant lease expires, and a client may match only the dead server and wait for
    # ever: the restarted recorder gets its own node name, so its services are new.
    start_recorder(ros_graph, out, name='recorder_restarted')
    assert ros_graph.spin_until(lambda: is_complete(out / 'k'), 20)
    _, seqs = read_bag(out / 'k')
    assert len(seqs[TOPICS[0]]) > 0
    again = ros_graph.call(StartRecording, '/recorder_restarted/start', start_request('k'))
    assert not again.success and 'never overwritten' in again.message


WRITER_SCRIPT = """
import os, sys
import numpy as np
from graspil_ros.bags.typestore import typestore
from graspil_ros.bags.writer import BagWriter
s = typestore()
T = s.types
w = BagWriter(sys.argv[1], storage=sys.argv[2], compression=sys.argv[3],
              metadata={'operator': 'x'}).open()
w.add_topic('/js', 'sensor_msgs/msg/JointState', [{'reliability': 'reliable'}])
for i in range(3000):
    m = T['sensor_msgs/msg/JointState'](
        header=T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](sec=i, nanosec=0),
                                        frame_id=''),
        name=['a'], position=np.array([float(i)]), velocity=np.zeros(0), effort=np.zeros(0))
    # receive times slightly out of order, as with several subscriptions
    w.write('/js', 10**18 + i * 1000 + (500 if i % 2 else 0),
            bytes(s.serialize_cdr(m, 'sensor_msgs/msg/JointState')))
    if i % 1000 == 999:
        w.flush()
os._exit(9)          # no close(): what a SIGKILL leaves
"""


@pytest.mark.parametrize('storage,compression', [('mcap', 'none'), ('mcap', 'zstd'),
                                                 ('sqlite3', 'zstd')])
def test_reindex_cli_after_hard_exit_and_torn_tail(tmp_path, capsys, storage, compression):
    import subprocess
    import sys

    from graspil_ros.cli import main
    bag = tmp_path / 'b'
    subprocess.run([sys.executable, '-c', WRITER_SCRIPT, str(bag), storage, compression],
                   check=False)
    assert not is_complete(bag)
    if storage == 'mcap':
        mcap = bag / 'b.mcap'
        size = mcap.stat().st_size
        with open(mcap, 'r+b') as f:      # tear the last chunk in the middle
            f.truncate(size - 16015 - 200)   # its message index (16015 B) and more
    assert main(['reindex', str(tmp_path)]) == 0
    assert 'recovered' in capsys.readouterr().out
    _, seqs = read_bag(bag)
    got = seqs['/js']
    expected = 2000 if storage == 'mcap' else 3000    # the torn third chunk is dropped
    assert got == list(range(expected))
    assert main(['reindex', str(bag)]) == 0
    assert 'nothing to do' in capsys.readouterr().out
