"""One writer per bag (issue 16): recovery never touches a bag that is being recorded."""

import os
import subprocess
import sys

import pytest
from test_recorder import Publishers, read_bag, start_recorder, start_request, TOPICS
import yaml

from graspil_ros.bags.lock import BagLock, is_locked, LOCK_FILE
from graspil_ros.bags.recover import BagInUseError, is_complete, recover
from graspil_ros.bags.writer import BagError, BagWriter, check_bag_name, MAX_NAME


def _write(bag, n, flush_every=100):
    from graspil_ros.bags.typestore import typestore
    s = typestore()
    T = s.types
    w = BagWriter(bag, metadata={'operator': 'x'}).open()
    w.add_topic('/js', 'sensor_msgs/msg/JointState', [{'reliability': 'reliable'}])
    for i in range(n):
        m = T['sensor_msgs/msg/JointState'](
            header=T['std_msgs/msg/Header'](
                stamp=T['builtin_interfaces/msg/Time'](sec=i, nanosec=0), frame_id=''),
            name=['a'], position=__import__('numpy').array([float(i)]),
            velocity=__import__('numpy').zeros(0), effort=__import__('numpy').zeros(0))
        w.write('/js', 10**18 + i * 1000, bytes(s.serialize_cdr(m, 'sensor_msgs/msg/JointState')))
        if i % flush_every == flush_every - 1:
            w.flush()
    return w


def _metadata_count(bag):
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    return info['message_count']


def test_an_open_bag_is_locked_and_recovery_leaves_it_alone(tmp_path):
    bag = tmp_path / 'live'
    w = _write(bag, 250)
    assert is_locked(bag) and w.lock.held
    before = (bag / 'live.mcap').stat()
    with pytest.raises(BagInUseError, match='in use by another writer.*pid'):
        recover(bag)
    after = (bag / 'live.mcap').stat()
    assert (after.st_ino, after.st_size) == (before.st_ino, before.st_size)
    assert not is_complete(bag)
    # a second writer in the same directory works beside it
    other = _write(tmp_path / 'other', 10)
    other.close()
    w.close()
    assert not is_locked(bag)
    _, seqs = read_bag(bag)
    assert seqs['/js'] == list(range(250)) and _metadata_count(bag) == 250
    assert _metadata_count(tmp_path / 'other') == 10
    assert not recover(bag).recovered


def test_a_writer_whose_file_was_replaced_writes_no_false_metadata(tmp_path):
    bag = tmp_path / 'b'
    w = _write(bag, 50)
    os.replace(bag / 'b.mcap', bag / 'moved.mcap.bak')
    (bag / 'b.mcap').write_bytes(b'')
    with pytest.raises(BagError, match='replaced or removed by another process'):
        w.close()
    assert not (bag / 'metadata.yaml').exists()
    assert not is_locked(bag)


def test_recovery_keeps_the_torn_original_and_says_what_it_did(tmp_path):
    bag = tmp_path / 'torn'
    script = ('import os, sys; sys.path.insert(0, sys.argv[2]); '
              'from test_bag_locking import _write; _write(sys.argv[1], 300); os._exit(9)')
    subprocess.run([sys.executable, '-c', script, str(bag), str(os.path.dirname(__file__))],
                   check=False)
    assert not is_locked(bag), 'the kernel drops the lock of a dead writer'
    mcap = bag / 'torn.mcap'
    with open(mcap, 'ab') as f:
        f.write(b'\x06' + (10**6).to_bytes(8, 'little') + b'torn')   # a torn chunk record
    size = mcap.stat().st_size
    result = recover(bag)
    assert result.recovered and result.message_count == 300 and result.truncated_bytes > 0
    assert result.kept == bag / 'torn.mcap.interrupted'
    assert result.kept.stat().st_size == size, 'the original bytes are kept'
    assert 'recovered 300 messages' in result.text and 'torn.mcap.interrupted' in result.text
    assert (bag / LOCK_FILE).exists() and not is_locked(bag)


def test_a_lock_held_in_this_process_also_refuses():
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        with BagLock(d, 'test'):
            assert is_locked(d)
            with pytest.raises(OSError, match='test'):
                BagLock(d).acquire()
        assert not is_locked(d)


def test_a_long_name_is_refused_with_the_limit():
    with pytest.raises(BagError, match=f'200 characters; the limit is {MAX_NAME}'):
        check_bag_name('x' * 200)
    check_bag_name('x' * MAX_NAME)          # at the limit: accepted


@pytest.mark.ros
def test_two_recorders_on_one_directory_both_record_everything(ros_graph, tmp_path):
    from graspil_interfaces.srv import StartRecording, StopRecording
    from graspil_ros.cli import main

    out = tmp_path / 'bags'
    a = start_recorder(ros_graph, out, name='recorder_a')
    pubs = Publishers(ros_graph)
    pubs.wait_matched()
    res = ros_graph.call(StartRecording, '/recorder_a/start', start_request('live'))
    assert res.success, res.message
    pubs.run(1.0)
    # B's start-up recovery finds the running bag: it must skip it and say so
    b = start_recorder(ros_graph, out, name='recorder_b')
    assert ros_graph.spin_until(lambda: 'skipped' in b.log(), 20), b.log()
    assert str(out / 'live') in b.log() and 'in use' in b.log()
    # so does graspil reindex on the directory, while A records
    assert main(['reindex', str(out)]) == 0
    assert not is_complete(out / 'live')
    # bad requests are refused up front, naming the field and the limit
    for req, expected in ((start_request('nan', radius=float('nan')), 'object_radius'),
                          (start_request('inf', mass=float('inf')), 'object_mass'),
                          (start_request('x' * 200), f'limit is {MAX_NAME}')):
        bad = ros_graph.call(StartRecording, '/recorder_b/start', req)
        assert not bad.success and expected in bad.message, bad.message
    assert not (out / ('x' * 200)).exists() and not (out / 'nan').exists()
    res = ros_graph.call(StartRecording, '/recorder_b/start', start_request('second'))
    assert res.success, res.message
    pubs.run(1.0)
    stop_a = ros_graph.call(StopRecording, '/recorder_a/stop', StopRecording.Request())
    stop_b = ros_graph.call(StopRecording, '/recorder_b/stop', StopRecording.Request())
    assert stop_a.success and stop_b.success, (stop_a.message, stop_b.message)
    for stop, name in ((stop_a, 'live'), (stop_b, 'second')):
        bag = out / name
        _, seqs = read_bag(bag)
        held = sum(len(v) for v in seqs.values())
        assert held == stop.message_count == _metadata_count(bag), (name, held, stop)
        assert yaml.safe_load((bag / 'graspil.yaml').read_text())['status'] == 'complete'
        for topic in TOPICS:
            got = seqs[topic]
            assert got == sorted(got) and len(set(got)) == len(got)
    assert a.alive() and b.alive()


def test_export_leaves_out_a_bag_being_recorded_and_says_so(tmp_path, capsys):
    from graspil_ros.demos.export import ExportError, find_bag_dirs
    live = _write(tmp_path / 'live', 20)
    _write(tmp_path / 'done', 20).close()
    assert find_bag_dirs([tmp_path]) == [(tmp_path / 'done').resolve()]
    err = capsys.readouterr().err
    assert 'skipped' in err and 'live' in err and 'in use' in err
    assert not is_complete(tmp_path / 'live')
    with pytest.raises(ExportError, match='being recorded'):
        find_bag_dirs([tmp_path / 'live'])
    live.close()
    assert len(find_bag_dirs([tmp_path])) == 2
