"""cybergrasp_driver over DDS: clamping to the device limit and the 100 ms watchdog."""

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from support.diagnostics import diag_values

from graspil_interfaces.msg import FingertipForceCommand
from graspil_ros.devices.emulators import EmulatorProcess
from graspil_ros.ros import qos

pytestmark = pytest.mark.ros


def test_forces_are_clamped_applied_and_zeroed_when_commands_stop(ros_graph, tmp_path):
    link = tmp_path / 'grasp.tty'
    emu = EmulatorProcess('cybergrasp', link)
    try:
        applied, diags = [], []
        node = ros_graph.node
        node.create_subscription(FingertipForceCommand, '/cybergrasp/applied_forces',
                                 applied.append, qos.SENSOR)
        node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, qos.RELIABLE)
        pub = node.create_publisher(FingertipForceCommand, '/cybergrasp/command', qos.SENSOR)
        ros_graph.start('cybergrasp_driver', params={'port': str(link),
                                                     'diagnostics_period': 0.2},
                        wait_topics=['/cybergrasp/applied_forces'])
        cmd = FingertipForceCommand(finger_names=['thumb', 'index'], forces=[4.0, 30.0])

        def pushed():
            pub.publish(cmd)
            return applied and list(applied[-1].forces) == pytest.approx([4, 12, 0, 0, 0],
                                                                         abs=1e-3)
        assert ros_graph.spin_until(pushed, 15), applied[-1:] or 'no applied forces'
        assert list(applied[-1].finger_names) == ['thumb', 'index', 'middle', 'ring', 'little']
        assert ros_graph.spin_until(lambda: (d := diag_values(diags, 'CyberGrasp'))
                                    and int(d[2]['clamped_commands']) > 0, 5)
        # commands stop: the watchdog zeroes the forces
        assert ros_graph.spin_until(lambda: not any(applied[-1].forces), 10)
        assert ros_graph.spin_until(
            lambda: (d := diag_values(diags, 'CyberGrasp')) and int(d[2]['watchdog_trips']) >= 1
            and d[2]['watchdog_active'] == 'True', 5)
        # and forces come back when commands resume
        assert ros_graph.spin_until(lambda: pushed(), 10)
    finally:
        emu.kill()
