"""Every shipped bag decodes with an independent reader: ``mcap`` + ``mcap-ros2-support``.

No code of graspil_ros (nor rosbags) is involved in reading: the test opens each
``bags/**/*.mcap`` with the mcap package's seeking reader, decodes every message from the
schema stored in the file (mcap_ros2's dynamic CDR decoder) and checks the counts against
the file's own statistics and against ``metadata.yaml``. A bag written or recovered wrongly
by us (a bad schema, a bad index, a torn chunk) fails here.
"""

from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / 'bags').rglob('*.mcap'))


def test_bags_are_shipped():
    assert len(SHIPPED) >= 10, 'the repository ships its demonstration bags under bags/'


@pytest.mark.parametrize('path', SHIPPED, ids=[str(p.relative_to(ROOT)) for p in SHIPPED])
def test_shipped_bag_decodes_with_mcap_ros2(path):
    per_channel = {}
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None, 'no summary section'
        for schema, channel, _message, decoded in reader.iter_decoded_messages(
                log_time_order=False):
            assert schema.encoding == 'ros2msg' and channel.message_encoding == 'cdr'
            assert decoded is not None
            if schema.name == 'sensor_msgs/msg/JointState':
                assert len(decoded.name) == len(decoded.position)
            per_channel[channel.id] = per_channel.get(channel.id, 0) + 1
    stats = summary.statistics
    assert sum(per_channel.values()) == stats.message_count > 0
    assert per_channel == {k: v for k, v in stats.channel_message_counts.items() if v}
    info = yaml.safe_load((path.parent / 'metadata.yaml').read_text())
    info = info['rosbag2_bagfile_information']
    assert info['message_count'] == stats.message_count
    by_topic = {summary.channels[c].topic: n for c, n in per_channel.items()}
    assert by_topic == {t['topic_metadata']['name']: t['message_count']
                        for t in info['topics_with_message_count'] if t['message_count']}


def test_a_torn_bag_recovers_to_a_file_mcap_ros2_decodes(tmp_path):
    """Cut a shipped bag mid-file (a killed recorder): the recovered bag decodes whole."""
    import shutil

    from graspil_ros.bags.recover import recover

    source = SHIPPED[0].parent
    bag = tmp_path / source.name
    shutil.copytree(source, bag)
    (bag / 'metadata.yaml').unlink()
    storage = bag / SHIPPED[0].name
    size = storage.stat().st_size
    with open(storage, 'r+b') as f:
        f.truncate(size // 2)
    result = recover(bag)
    assert result.recovered and result.truncated_bytes > 0
    with open(storage, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        n = sum(1 for _ in reader.iter_decoded_messages())
        stats = reader.get_summary().statistics
    assert n == stats.message_count == result.message_count > 0
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == n and info['relative_file_paths'] == [storage.name]
    assert not (bag / '.recovering').exists()
