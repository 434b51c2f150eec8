"""A graph across two hosts: two network namespaces joined by a veth pair.

Host A (operator station): emulated CyberGlove and Flock of Birds, their drivers,
hand_mapper and a sequence publisher. Host B (simulator): hand_sim and recorder.
Discovery crosses the link (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` and static peers);
each side is ``test/support/multihost.py`` run inside its namespace. Mid-demonstration the
link goes down for 2 s: the nodes recover by themselves, the recorder's diagnostics report
the gap, every sequence number is in the bag and the bag reads.

Needs root (network namespaces); skips with the reason otherwise. The addresses are a
private test range (10.213.13.0/30) that exists only inside the two namespaces.
"""

import json
import os
from pathlib import Path
import select
import subprocess
import sys
import time

import pytest

from graspil_ros.ros.launch import isolated_domain

pytestmark = pytest.mark.ros

HELPER = Path(__file__).parent / 'support' / 'multihost.py'
ADDR = {'a': '10.213.13.1', 'b': '10.213.13.2'}


def _ip(*args, check=True):
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check)


@pytest.fixture
def namespaces():
    """Two namespaces ``graspil_a_<pid>`` / ``graspil_b_<pid>`` joined by a veth pair."""
    tag = str(os.getpid())
    ns = {s: f'graspil_{s}_{tag}' for s in 'ab'}
    veth = {s: f'gv{s}{tag}'[:15] for s in 'ab'}
    try:
        for s in 'ab':
            _ip('netns', 'add', ns[s])
        _ip('link', 'add', veth['a'], 'type', 'veth', 'peer', 'name', veth['b'])
        for s in 'ab':
            _ip('link', 'set', veth[s], 'netns', ns[s])
            _ip('-n', ns[s], 'addr', 'add', f'{ADDR[s]}/30', 'dev', veth[s])
            _ip('-n', ns[s], 'link', 'set', 'lo', 'up')
            _ip('-n', ns[s], 'link', 'set', veth[s], 'up')
            # multicast (DDS discovery) leaves by the veth
            _ip('-n', ns[s], 'route', 'add', '224.0.0.0/4', 'dev', veth[s])
    except (OSError, subprocess.CalledProcessError) as error:
        for s in 'ab':
            _ip('netns', 'del', ns[s], check=False)
        detail = getattr(error, 'stderr', '') or error
        pytest.skip(f'network namespaces cannot be made here ({str(detail).strip()}); '
                    'the two-host test needs root and iproute2')
    yield ns, veth
    for s in 'ab':
        _ip('netns', 'del', ns[s], check=False)


def _side(ns, side, domain, tmp_path):
    peer = ADDR['b' if side == 'a' else 'a']
    return subprocess.Popen(
        ['ip', 'netns', 'exec', ns[side], sys.executable, str(HELPER), side, str(domain),
         peer, str(tmp_path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONUNBUFFERED='1'))


def _expect(proc, word, timeout):
    """Read lines until one starts with ``word``; return it (fail with what came)."""
    seen = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stdout], [], [], 1.0)
        if not ready:
            if proc.poll() is not None:
                break
            continue
        line = proc.stdout.readline()
        if not line:
            break
        seen.append(line)
        if line.startswith(word):
            return line
    pytest.fail(f'expected {word!r}; the side printed:\n{"".join(seen[-200:])}')


def test_multihost_demonstration_survives_a_link_outage(namespaces, tmp_path):
    ns, veth = namespaces
    lease = isolated_domain()
    procs = []
    try:
        b = _side(ns, 'b', lease.domain_id, tmp_path)
        procs.append(b)
        a = _side(ns, 'a', lease.domain_id, tmp_path)
        procs.append(a)
        _expect(a, 'A READY', 120)
        _expect(b, 'RECORDING', 180)
        # mid-demonstration: the link between the hosts goes down for 2 s
        _ip('-n', ns['a'], 'link', 'set', veth['a'], 'down')
        time.sleep(2.0)           # the outage itself, not a wait for a condition
        _ip('-n', ns['a'], 'link', 'set', veth['a'], 'up')
        b.stdin.write('UP\n')
        b.stdin.flush()
        result = json.loads(_expect(b, 'RESULT', 180).split(' ', 1)[1])
    finally:
        for p in procs:
            if p.poll() is None:
                p.stdin.close()
        for p in procs:
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
        lease.release()
    seqs = result['seqs']
    # every sequence number, in order, though the link was down (reliable QoS resends)
    assert len(seqs) > 150 and seqs == list(range(seqs[0], seqs[-1] + 1)), seqs[:20]
    # the recorder's diagnostics report the silence of the topics from the other host
    assert result['gaps']['/multihost/seq'] >= 1.5, result['gaps']
    assert result['gaps']['/cyberglove/joint_states'] >= 1.5, result['gaps']
    # the local topics kept flowing; the glove came back by itself
    assert result['gaps']['/hand_sim/joint_states'] < 1.0, result['gaps']
    assert result['counts']['/cyberglove/joint_states'] > 100
    assert result['counts']['/hand_sim/joint_states'] > 100
    from rosbags.highlevel import AnyReader

    with AnyReader([Path(result['bag'])]) as reader:        # the bag reads
        assert {c.topic for c in reader.connections} >= set(result['counts'])
