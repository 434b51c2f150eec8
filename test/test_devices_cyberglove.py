"""CyberGlove codec: every frame kind both ways, commands, and corrupt streams."""

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from graspil_ros.devices import cyberglove as g

VALUES = st.lists(st.integers(1, 254), min_size=22, max_size=22)


def test_8bit_frame_layout_and_normalisation():
    raw = list(range(1, 23))
    frame = g.encode_frame(raw)
    assert frame[0] == ord('S') and frame[-1] == 0 and len(frame) == 24
    (rec,) = g.StreamDecoder().feed(frame)
    assert list(rec.raw) == raw
    assert rec.normalised[0] == 0.0
    assert rec.normalised[21] == pytest.approx(21 / 254)
    assert rec.to_json() == {'raw': raw}


def test_status_timestamp_and_poll_frames():
    proto = g.DEFAULT.configured(status_byte=True, timestamp=True)
    raw = [100] * 22
    frame = g.encode_frame(raw, proto, status=0x06, timestamp=123456, polled=True)
    assert len(frame) == proto.frame_len == 1 + 22 + 5 + 1 + 1
    assert frame[0] == ord('G')
    (rec,) = g.StreamDecoder(proto).feed(frame)
    assert rec.polled and rec.status == 6 and rec.timestamp == 123456
    assert rec.wrist_button(proto) and rec.light(proto)
    zero_status = g.encode_frame(raw, proto, status=0, timestamp=1)
    (rec,) = g.StreamDecoder(proto).feed(zero_status)
    assert rec.status == 0 and not rec.wrist_button(proto)


def test_18_sensor_glove():
    proto = g.DEFAULT.configured(n_sensors=18)
    assert len(g.sensor_names(18)) == 18 and 'index_dip' not in g.sensor_names(18)
    (rec,) = g.StreamDecoder(proto).feed(g.encode_frame([7] * 18, proto))
    assert rec.raw == (7,) * 18


def test_16bit_frames_round_trip():
    raw = [1, 4094] + [2048] * 20
    frame = g.encode_frame16(raw, time_s=3723.25)
    assert frame.startswith(b'\r\n\x00') and frame[17] == ord('S')
    assert len(frame) == g.DEFAULT.frame16_len == 3 + 14 + 1 + 44
    dec = g.StreamDecoder(bits=16)
    recs = dec.feed(b'junk' + frame + frame[:30])
    recs += dec.feed(frame[30:])
    assert [r.raw for r in recs] == [tuple(raw)] * 2
    assert recs[0].time_s == pytest.approx(3723.25)
    assert recs[0].normalised[1] == pytest.approx(4093 / 4094)
    assert dec.stats.resyncs == 1 and dec.stats.dropped_bytes == 4
    with pytest.raises(ValueError):
        g.encode_frame16([0] * 22)


def test_error_replies_are_records_and_counted():
    dec = g.StreamDecoder()
    frame = g.encode_frame([50] * 22)
    recs = dec.feed(frame + b'eg\x00' + frame + b'es')
    recs += dec.feed(b'\x00')
    kinds = [type(r).__name__ for r in recs]
    assert kinds == ['GloveFrame', 'GloveError', 'GloveFrame', 'GloveError']
    assert recs[1].meaning == 'glove not plugged in'
    assert dec.stats.errors == 2 and dec.stats.records == 2 and dec.stats.resyncs == 0


def test_set_get_and_sample_period_commands():
    assert g.encode_set('U', b'\x01') == b'U\x01'
    assert g.encode_get('V') == b'?V'
    with pytest.raises(ValueError, match='takes 3'):
        g.encode_set('K', b'\x01')
    with pytest.raises(ValueError, match='unknown set command'):
        g.encode_set('Z', b'\x01')
    assert g.sample_period_command(100) == b't 1152 1\r'
    assert g.sample_period_command(10) == b't 11520 1\r'
    assert g.parse_sample_period(b't 2560 1\r') == pytest.approx(45.0)
    assert g.parse_sample_period(b'nonsense') is None
    assert g.parse_reply(b'?Vabc\x00') == ('V', b'abc')
    assert g.parse_reply(b'U\x01\x00') == ('U', b'\x01')
    with pytest.raises(ValueError, match='not plugged'):
        g.parse_reply(b'eg\x00')


def test_command_parser_splits_a_host_stream():
    parser = g.CommandParser()
    data = b'\x03U\x01?Vt 1152 1\r1eu1SSG\x12'
    cmds = []
    for i in range(len(data)):          # byte by byte: partial commands wait
        cmds += parser.feed(data[i:i + 1])
    kinds = [c.kind for c in cmds]
    assert kinds == ['stop', 'set', 'get', 'period', 'enable16', 'stream16', 'stream', 'poll',
                     'restart']
    assert cmds[1].command == 'U' and cmds[1].value == b'\x01'
    assert cmds[3].raw == b't 1152 1\r'


@given(st.binary(max_size=600))
@settings(max_examples=150, deadline=None)
def test_random_bytes_never_raise_and_are_accounted(data):
    for bits in (8, 16):
        dec = g.StreamDecoder(bits=bits)
        for k in range(0, len(data), 37):
            dec.feed(data[k:k + 37])
        s = dec.stats
        assert s.resyncs <= s.dropped_bytes <= len(data)


@given(st.lists(VALUES, min_size=1, max_size=8),
       st.lists(st.binary(max_size=30), min_size=9, max_size=9), st.integers(1, 50))
@settings(max_examples=100, deadline=None)
def test_garbage_between_frames_loses_no_frame(frames, junk, chunk):
    # garbage that itself holds no 0x00 cannot complete a fake frame, so every frame survives
    junk = [j.replace(b'\x00', b'') for j in junk]
    stream = b''.join(junk[i] + g.encode_frame(f) for i, f in enumerate(frames)) + junk[-1]
    dec = g.StreamDecoder()
    recs = []
    for k in range(0, len(stream), chunk):
        recs += dec.feed(stream[k:k + chunk])
    got = [list(r.raw) for r in recs if isinstance(r, g.GloveFrame)]
    assert got[-len(frames):] == frames
    if not any(junk):
        assert dec.stats.resyncs == 0 and dec.stats.dropped_bytes == 0


@given(st.lists(VALUES, min_size=3, max_size=6), st.data())
@settings(max_examples=100, deadline=None)
def test_truncated_and_bit_flipped_frames_resynchronise(frames, data):
    encoded = [g.encode_frame(f) for f in frames]
    victim = data.draw(st.integers(0, len(frames) - 2))
    how = data.draw(st.sampled_from(['truncate', 'flip']))
    bad = bytearray(encoded[victim])
    if how == 'truncate':
        bad = bad[:data.draw(st.integers(1, len(bad) - 1))]
    else:
        k = data.draw(st.integers(0, len(bad) - 1))
        bad[k] ^= 1 << data.draw(st.integers(0, 7))
    stream = b''.join(encoded[:victim]) + bytes(bad) + b''.join(encoded[victim + 1:])
    dec = g.StreamDecoder()
    got = [list(r.raw) for r in dec.feed(stream) if isinstance(r, g.GloveFrame)]
    # every frame after the damaged one is decoded (the damaged one may or may not be)
    assert got[-(len(frames) - victim - 1):] == frames[victim + 1:]
    assert got[:victim] == frames[:victim]
    assert len(got) <= len(frames)
