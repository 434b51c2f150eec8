"""CyberGrasp framing (ours): CRC, frames both ways, resync, force clamping."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from graspil_ros.devices import cybergrasp as c


def test_crc_is_ccitt_false():
    assert c.crc16(b'123456789') == 0x29B1
    assert c.crc16_fast(b'123456789') == 0x29B1


def test_frames_round_trip_both_directions():
    stream = (c.encode_force(1, [0.0, 1.5, 12.0, 3.25, 0.001]) + c.encode_enable(2, True)
              + c.encode_status_request(3) + c.encode_clear_faults(4)
              + c.encode_status(5, [1, 2, 3, 4, 5], True, 0x03))
    frames = c.StreamDecoder().feed(stream)
    assert [f.kind for f in frames] == ['force', 'enable', 'status_request', 'clear_faults',
                                        'status']
    assert frames[0].forces_n() == pytest.approx((0.0, 1.5, 12.0, 3.25, 0.001))
    assert frames[1].enabled
    status = frames[4]
    assert status.enabled and status.fault_names() == ['over_force', 'host_timeout']
    assert status.to_json() == {'type': 'status', 'seq': 5, 'forces_n': [1, 2, 3, 4, 5],
                                'enabled': True, 'faults': ['over_force', 'host_timeout']}


def test_bad_crc_unknown_type_and_sequence_gaps_are_counted():
    good = c.encode_force(1, [1] * 5)
    bad = bytearray(c.encode_force(2, [1] * 5))
    bad[7] ^= 0x01
    unknown = c.encode(0x55, 3, b'xy')
    gap = c.encode_force(9, [1] * 5)
    dec = c.StreamDecoder()
    frames = dec.feed(good + bytes(bad) + unknown + gap)
    assert [f.seq for f in frames] == [1, 9]
    assert dec.stats.errors == 1            # the unknown type (CRC fine)
    assert dec.stats.resyncs == 1           # the bad-CRC frame was skipped
    assert dec.stats.dropped_frames == 7    # sequence 2..8 never arrived as valid frames


def test_force_command_ordering_and_clamping():
    forces, problems = c.forces_from_command(['index', 'thumb', 'elbow'], [20.0, -1.0, 3.0])
    assert forces == [0.0, 12.0, 0.0, 0.0, 0.0]
    assert len(problems) == 3
    forces, problems = c.forces_from_command(['ring'], [math.nan])
    assert forces == [0.0] * 5 and 'non-finite' in problems[0]
    forces, problems = c.forces_from_command(['thumb'], [1.0, 2.0])
    assert 'finger names' in problems[0]
    with pytest.raises(ValueError):
        c.encode_force(0, [1.0] * 4)


@given(st.binary(max_size=400), st.integers(1, 64))
@settings(max_examples=150, deadline=None)
def test_random_bytes_never_raise(data, chunk):
    dec = c.StreamDecoder()
    for k in range(0, len(data), chunk):
        dec.feed(data[k:k + chunk])
    assert dec.stats.dropped_bytes <= len(data)


@given(st.lists(st.lists(st.floats(0, 12), min_size=5, max_size=5), min_size=1, max_size=6),
       st.lists(st.binary(max_size=20), min_size=7, max_size=7))
@settings(max_examples=100, deadline=None)
def test_garbage_between_frames_loses_no_frame(forces, junk):
    frames = [c.encode_force(i, f) for i, f in enumerate(forces)]
    stream = b''.join(junk[i] + f for i, f in enumerate(frames)) + junk[-1]
    got = [f for f in c.StreamDecoder().feed(stream) if f.kind == 'force']
    assert [f.seq for f in got][-len(forces):] == list(range(len(forces)))
