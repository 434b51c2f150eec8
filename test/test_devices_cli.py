"""`graspil decode` and `graspil capture` on real captures and a real pseudo-terminal."""

import json
import subprocess
import sys

import can
import pytest

from graspil_ros.cli import main
from graspil_ros.devices import canmap, cyberglove, cybergrasp, fob
from graspil_ros.devices.capture import read_capture, write_capture


def _decode(capsys, *argv):
    assert main(['decode', *map(str, argv)]) == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    return lines[:-1], lines[-1]


def test_decode_cyberglove_prints_raw_and_summary(tmp_path, capsys):
    frames = [cyberglove.encode_frame([i + 1] * 22) for i in range(3)]
    path = tmp_path / 'g.grcap'
    write_capture(path, [(0.0, b'\x07\x07' + frames[0]), (0.01, frames[1][:10]),
                         (0.02, frames[1][10:] + b'es\x00' + frames[2][:-1] + b'\x05')])
    records, summary = _decode(capsys, 'cyberglove', path)
    assert records[0] == {'raw': [1] * 22}
    assert records[1] == {'raw': [2] * 22}
    assert records[2]['error'] == 's'
    assert summary == {'summary': {'records': 2, 'resyncs': 2, 'errors': 1}}


def test_decode_fob_position_angles_in_si_and_range(tmp_path, capsys):
    layout = fob.RecordLayout('position_angles')
    words = fob.record_words('position_angles', (0.25, -0.5, 0.125), (0.4, -0.2, 1.0))
    path = tmp_path / 'f.bin'                       # a plain byte dump works too
    path.write_bytes(fob.encode_record(layout, words) * 2 + b'\x01')
    records, summary = _decode(capsys, 'fob', path)
    assert len(records) == 2 and set(records[0]) == {'position_m', 'angles_rad'}
    assert records[0]['position_m'] == pytest.approx([0.25, -0.5, 0.125], abs=1e-3)
    assert records[0]['angles_rad'] == pytest.approx([0.4, -0.2, 1.0], abs=1e-3)
    assert summary['summary'] == {'records': 2, 'resyncs': 1, 'errors': 0}
    records, _ = _decode(capsys, 'fob', path, '--range', 72)
    assert records[0]['position_m'] == pytest.approx([0.5, -1.0, 0.25], abs=2e-3)


def test_decode_cybergrasp_and_a_can_log(tmp_path, capsys):
    path = tmp_path / 'c.grcap'
    write_capture(path, [(0.0, cybergrasp.encode_force(1, [1, 2, 3, 4, 5])
                          + cybergrasp.encode_status(2, [1, 2, 3, 4, 5], True))])
    records, summary = _decode(capsys, 'cybergrasp', path)
    assert [r['type'] for r in records] == ['force', 'status']
    assert summary['summary']['records'] == 2
    log = tmp_path / 'glove.asc'
    writer = can.Logger(str(log))
    for m in canmap.encode_glove(0, [0.5] * 22) + canmap.encode_glove(1, [0.25] * 22):
        writer.on_message_received(m)
    writer.stop()
    records, summary = _decode(capsys, 'cyberglove', log)
    assert len(records) == 2 and records[1]['raw'][0] == round(0.25 * 65535)
    assert summary['summary'] == {'records': 2, 'resyncs': 0, 'errors': 0}


def test_decode_missing_file_fails_clearly(tmp_path, capsys):
    assert main(['decode', 'fob', str(tmp_path / 'nope.grcap')]) == 2
    assert 'no such capture file' in capsys.readouterr().err


def test_capture_from_an_emulated_glove_then_decode(tmp_path, capsys):
    link = tmp_path / 'glove.tty'
    emu = subprocess.Popen([sys.executable, '-m', 'graspil_ros.devices.emulators',
                            'cyberglove', '--pty', str(link)], stdout=subprocess.PIPE,
                           text=True)
    try:
        assert emu.stdout.readline().startswith('READY')
        out = tmp_path / 'cap.grcap'
        assert main(['capture', str(link), str(out), '--send', 'S', '--duration', '0.5',
                     '--device', 'cyberglove', '--quiet']) == 0
    finally:
        emu.terminate()
        emu.wait(10)
    header, chunks = read_capture(out)
    assert header['device'] == 'cyberglove' and header['source'] == str(link)
    assert chunks and all(b >= a for (a, _), (b, _) in zip(chunks, chunks[1:]))
    records, summary = _decode(capsys, 'cyberglove', out)
    assert summary['summary']['records'] == len(records) >= 10
    assert summary['summary']['errors'] == 0
    assert all(len(r['raw']) == 22 for r in records)
