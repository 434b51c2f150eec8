"""``graspil experiment table1``: Table I rows, JSON and the Fig. 4 plot."""

import argparse
import json

import pytest

from graspil_ros.experiments import table1


def test_table1_experiment_writes_rows_json_and_plot(tmp_path, capsys):
    args = argparse.Namespace(json=str(tmp_path / 't1.json'), plot=str(tmp_path / 't1.png'),
                              rate=50.0, align='time_scale')
    assert table1.run(args) == 0
    out = capsys.readouterr().out
    assert 'paper / ours / relative difference' in out and 'RMS error (plain' in out
    data = json.loads((tmp_path / 't1.json').read_text())
    assert data['params']['n_states'] == 11 and data['params']['rate_hz'] == 50.0
    rows = data['rows']
    assert [r['smoothing'] for r in rows] == [0.5, 1.0, 2.0, 3.0]
    for key in ('rms', 'max_xdot', 'max_xddot'):
        assert all(r[key] > 0 for r in rows)
    # the paper's trend: smoother and slower with epsilon, at the price of precision
    assert all(a['max_xddot'] > b['max_xddot'] for a, b in zip(rows, rows[1:]))
    assert all(a['max_xdot'] > b['max_xdot'] for a, b in zip(rows, rows[1:]))
    assert rows[-1]['rms'] > rows[0]['rms']
    # at 50 Hz too, within a factor of two of Table I (the bounds at 100 Hz are in
    # test_table1_mechanism.py; docs/learning.md says how close and why)
    for r, p in zip(rows, data['paper']):
        assert r['max_xddot'] == pytest.approx(p['max_xddot'], rel=0.5)
        assert r['rms'] == pytest.approx(p['rms'], rel=0.5)
    assert (tmp_path / 't1.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
