"""Flock of Birds codec: 7-bit words, scaling, formats, group/button bytes, resync."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from graspil_ros.devices import fob

WORD = st.integers(-8192, 8191).map(lambda v: 4 * v)   # the low two bits never travel


@given(st.lists(WORD, min_size=1, max_size=12))
def test_words_round_trip_and_only_first_byte_has_the_phasing_bit(words):
    data = fob.pack_words(words)
    assert len(data) == 2 * len(words)
    assert data[0] & 0x80 and not any(b & 0x80 for b in data[1:])
    assert list(fob.unpack_words(data)) == words


def test_word_unpacking_matches_the_documented_formula():
    lsb, msb = 0x80 | 0x35, 0x51
    expected = (((msb << 8) | ((lsb & 0x7F) << 1)) << 1) & 0xFFFF
    expected -= 0x10000 if expected & 0x8000 else 0
    assert fob.unpack_words(bytes([lsb, msb])) == (expected,)


def test_position_and_angle_scaling():
    proto = fob.DEFAULT
    assert proto.position_scale == pytest.approx(36 * 0.0254 / 32768)
    words = fob.record_words('position_angles', (0.5, -0.25, 0.125), (math.pi / 2, -0.3, 3.0))
    rec = fob.decode_words(fob.RecordLayout('position_angles'), words)
    assert rec.position_m == pytest.approx((0.5, -0.25, 0.125), abs=4 * proto.position_scale)
    assert rec.angles_rad == pytest.approx((math.pi / 2, -0.3, 3.0), abs=4 * proto.angle_scale)
    extended = fob.DEFAULT.configured(range_inches=72.0)
    rec72 = fob.decode_words(fob.RecordLayout('position'), [16384, 0, 0], extended)
    assert rec72.position_m[0] == pytest.approx(36 * 0.0254)
    # positions beyond the range saturate instead of wrapping
    assert fob.record_words('position', (5.0, -5.0, 0.0), None)[:2] == [32764, -32768]


@pytest.mark.parametrize('fmt', sorted(fob.FORMATS))
def test_every_format_round_trips_with_button_and_group_bytes(fmt):
    layout = fob.RecordLayout(fmt, button=True, group=True)
    kwargs = {'position_m': (0.1, 0.2, -0.3), 'angles_rad': (0.1, 0.2, 0.3),
              'matrix': [0.5] * 9, 'quaternion': (1.0 - 1e-4, 0.0, 0.0, 0.0)}
    words = fob.record_words(fmt, **kwargs)
    assert len(words) == fob.FORMATS[fmt][1]
    data = fob.encode_record(layout, words, button=0x10, address=5)
    assert len(data) == layout.length == 2 * len(words) + 2
    (rec,) = fob.StreamDecoder(layout).feed(data)
    assert rec.button == 0x10 and rec.address == 5
    if fmt.startswith('position'):
        assert rec.position_m == pytest.approx((0.1, 0.2, -0.3), abs=1e-3)
    if fmt.endswith('matrix'):
        assert rec.matrix == pytest.approx([0.5] * 9, abs=1e-3)
    if fmt.endswith('quaternion'):
        assert rec.quaternion[0] == pytest.approx(1.0, abs=1e-3)
    out = rec.to_json()
    assert out['address'] == 5


def test_position_angles_json_is_si():
    words = fob.record_words('position_angles', (0.3, 0.0, -0.1), (0.5, 0.0, 0.0))
    (rec,) = fob.StreamDecoder().feed(fob.encode_record(fob.RecordLayout(), words))
    out = rec.to_json()
    assert set(out) == {'position_m', 'angles_rad'}
    assert out['position_m'] == pytest.approx([0.3, 0.0, -0.1], abs=1e-3)
    assert out['angles_rad'] == pytest.approx([0.5, 0.0, 0.0], abs=1e-3)


def test_commands():
    assert fob.cmd_format('position_angles') == b'Y'
    assert fob.cmd_format('position_quaternion') == b']'
    assert fob.cmd_report_rate(8) == b'S'
    assert fob.report_divisor_for(50.0, fob.DEFAULT.configured(measurement_rate_hz=100)) == 2
    assert fob.cmd_address(3) == b'\xf3'
    with pytest.raises(ValueError):
        fob.cmd_report_rate(3)
    assert fob.cmd_hemisphere('upper') == b'L\x0c\x01'
    with pytest.raises(ValueError, match='hemisphere'):
        fob.cmd_hemisphere('north')
    (cmd,) = fob.CommandParser().feed(fob.cmd_hemisphere('aft'))
    assert cmd.kind == 'hemisphere' and cmd.value == b'\x00\x01'
    parser = fob.CommandParser()
    data = b'\xf1YQM\x01P\x23\x01@O\x23\x11\x13B'
    cmds = []
    for i in range(len(data)):
        cmds += parser.feed(data[i:i + 1])
    assert [c.kind for c in cmds] == ['format', 'report_rate', 'button_mode', 'change',
                                      'stream', 'examine', 'xon', 'xoff', 'point']
    assert cmds[0].address == 1 and cmds[0].value == b'position_angles'
    assert cmds[3].value == b'\x23\x01'


def test_decoder_resynchronises_on_the_phasing_bit():
    layout = fob.RecordLayout('position_angles')
    rec = fob.encode_record(layout, fob.record_words('position_angles', (0.1, 0, 0), (0, 0, 0)))
    dec = fob.StreamDecoder(layout)
    stream = b'\x01\x02' + rec + rec[:5] + rec + b'\x85\x01' + rec
    got = dec.feed(stream)
    assert len(got) == 3
    assert dec.stats.resyncs == 3
    assert dec.stats.dropped_bytes == 2 + 5 + 2


@given(st.binary(max_size=500), st.integers(1, 40))
@settings(max_examples=150, deadline=None)
def test_random_bytes_never_raise(data, chunk):
    dec = fob.StreamDecoder(fob.RecordLayout('position_matrix', button=True, group=True))
    for k in range(0, len(data), chunk):
        for rec in dec.feed(data[k:k + chunk]):
            assert len(rec.words) == 12
    assert dec.stats.dropped_bytes <= len(data)


@given(st.lists(st.lists(WORD, min_size=6, max_size=6), min_size=2, max_size=6), st.data())
@settings(max_examples=100, deadline=None)
def test_lost_and_flipped_bytes_cost_at_most_the_damaged_record(records, data):
    layout = fob.RecordLayout('position_angles')
    enc = [fob.encode_record(layout, r) for r in records]
    victim = data.draw(st.integers(0, len(records) - 2))
    bad = bytearray(enc[victim])
    if data.draw(st.booleans()):
        del bad[data.draw(st.integers(0, len(bad) - 1))]
    else:
        k = data.draw(st.integers(0, len(bad) - 1))
        bad[k] ^= 0x80          # a phasing-bit error
    stream = b''.join(enc[:victim]) + bytes(bad) + b''.join(enc[victim + 1:])
    got = [list(r.words) for r in fob.StreamDecoder(layout).feed(stream)]
    assert got[:victim] == records[:victim]
    assert got[-(len(records) - victim - 1):] == records[victim + 1:]
