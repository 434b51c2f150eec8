"""Emulators on real pseudo-terminals: the scripted motion, Flock formats, CyberGrasp rules."""

import time

import numpy as np
import pytest

from graspil_ros.devices import cyberglove, cybergrasp, fob
from graspil_ros.devices.emulators import FobEmulator, GloveEmulator, GraspEmulator, PtyEndpoint
from graspil_ros.devices.link import DeviceLink
from graspil_ros.devices.transports import TransportConfig
from graspil_ros.mapping.palm import palm_pose, quaternion_from_fob_angles
from graspil_ros.operator.model import Operator


def _read(link, n, timeout=5.0):
    got = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and len(got) < n:
        got += link.read(0.02)
    return got


def test_stand_alone_operator_phases_and_grasp():
    m = Operator.stand_alone(cyberglove.SENSORS_22, loop=False)
    p = m.plan
    reach, grasp, lift = p.reach_s, p.reach_s + p.grasp_s, p.reach_s + p.grasp_s + p.lift_s
    assert m.phase(0.1)[0] == 'reach' and m.phase(reach + 0.5)[0] == 'grasp'
    assert m.phase(grasp + 0.5)[0] == 'lift' and m.phase(lift + 0.5)[0] == 'hold'
    i = cyberglove.SENSORS_22.index('index_mcp')
    assert m.glove_angles(0.0)[i] < 0.1 < 0.7 < m.glove_angles(grasp + 0.5)[i]
    assert m.palm_position(0.0) == pytest.approx(m.start_position)
    assert m.palm_position(reach + 0.5) == pytest.approx(m.grasp_position)
    # the reach comes down onto the grasp from above
    assert m.palm_position(0.7 * reach)[2] == pytest.approx(m.grasp_position[2] + 0.06)
    lifted = m.grasp_position + [0, 0, m.lift_height]
    assert m.palm_position(lift + 0.5) == pytest.approx(lifted)
    looping = Operator.stand_alone(cyberglove.SENSORS_22)
    assert looping.phase(p.duration + 0.5)[0] == 'release'
    assert looping.palm_position(looping.period + 0.0) == pytest.approx(m.start_position)
    assert looping.glove_angles(looping.period + 0.0)[i] == pytest.approx(
        m.glove_angles(0.0)[i])
    with pytest.raises(ValueError, match='open loop'):
        Operator.stand_alone(cyberglove.SENSORS_22, felt=lambda: (0.0, 0.0))


@pytest.mark.parametrize('fmt', ['position_angles', 'position_quaternion', 'position_matrix'])
def test_fob_emulator_formats_follow_the_palm(fmt):
    em = FobEmulator(PtyEndpoint()).start_thread()
    try:
        layout = fob.RecordLayout(fmt, button=True, group=True)
        link = DeviceLink('fob', TransportConfig(port=em.endpoint.path), fob_layout=layout)
        link.open()
        link.command(fob.cmd_format(fmt) + fob.cmd_button_mode(True)
                     + fob.cmd_change(0x23, b'\x01') + b'B')
        (rec,) = _read(link, 1)
        t = em.t
        assert rec.address == 1 and rec.button == 0
        if rec.angles_rad is not None:
            q = quaternion_from_fob_angles(*rec.angles_rad)
        elif rec.quaternion is not None:
            q = [rec.quaternion[1], rec.quaternion[2], rec.quaternion[3], rec.quaternion[0]]
        else:
            from scipy.spatial.transform import Rotation
            q = Rotation.from_matrix(np.reshape(rec.matrix, (3, 3))).as_quat()
        pos, _ = palm_pose(rec.position_m, q)
        # the palm moves < 0.3 m/s: a record read within 0.1 s is within 3 cm
        assert np.linalg.norm(pos - em.motion.palm_position(t)) < 0.03
        link.command(b'@')
        assert len(_read(link, 5)) >= 5
        link.command(b'B')
        link.close()
    finally:
        em.stop()


def test_grasp_emulator_clamps_obeys_enable_and_has_its_own_watchdog():
    proto = cybergrasp.DEFAULT.configured(device_watchdog_s=0.2)
    em = GraspEmulator(PtyEndpoint(), proto=proto).start_thread()
    try:
        link = DeviceLink('cybergrasp', TransportConfig(port=em.endpoint.path), grasp=proto)
        link.open()
        payload = cybergrasp.encode_force(0, [3.0, 20.0, 0, 0, 0])[5:-2]
        link.send_grasp(proto.t_force, 1, payload)              # disabled: nothing applied
        s = _read(link, 2)
        assert s[-1].forces_n() == (0.0,) * 5 and not s[-1].enabled
        link.send_grasp(proto.t_enable, 2, b'\x01')
        link.send_grasp(proto.t_force, 3, payload)
        deadline = time.monotonic() + 3
        status = None
        while time.monotonic() < deadline:
            got = link.read(0.02)
            if got and got[-1].forces_n()[0] > 0:
                status = got[-1]
                break
        assert status.forces_n() == pytest.approx((3.0, 12.0, 0, 0, 0))
        assert 'over_force' in status.fault_names()
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline:          # no more FORCE frames: device times out
            got = link.read(0.02)
            if got and 'host_timeout' in got[-1].fault_names():
                break
        assert got[-1].forces_n() == (0.0,) * 5
        link.send_grasp(proto.t_clear_faults, 4)
        time.sleep(0.05)
        assert _read(link, 3)[-1].faults == 0
        link.close()
    finally:
        em.stop()


def test_glove_emulator_16bit_mode_and_unplugged_glove():
    em = GloveEmulator(PtyEndpoint()).start_thread()
    try:
        link = DeviceLink('cyberglove', TransportConfig(port=em.endpoint.path), glove_bits=16)
        link.open()
        assert link.request(b'1eu')[0] == b'1eu\x00'
        link.command(b'1S')
        recs = _read(link, 3)
        assert recs[0].bits == 16 and max(recs[0].raw) <= 4094
        assert recs[0].time_s is not None
        assert link.stats().resyncs == 0
        link.close()
    finally:
        em.stop()
    em = GloveEmulator(PtyEndpoint(), unplugged=True).start_thread()
    try:
        link = DeviceLink('cyberglove', TransportConfig(port=em.endpoint.path))
        link.open()
        link.command(b'G')
        (err,) = _read(link, 1)
        assert isinstance(err, cyberglove.GloveError) and err.code == 'g'
        assert link.stats().errors == 1
        link.close()
    finally:
        em.stop()
