"""A custom message and a custom service cross between two processes over real DDS."""

from geometry_msgs.msg import Vector3
import pytest

from graspil_interfaces.msg import GraspTension
from graspil_interfaces.srv import Learn

pytestmark = pytest.mark.ros


def test_message_and_service_cross_processes(ros_graph, support_script):
    echo = ros_graph.start(support_script('interface_echo.py'),
                           wait_topics=['/tension_out'], wait_services=['/echo_learn'])
    assert echo.alive()

    got = []
    ros_graph.node.create_subscription(GraspTension, '/tension_out', got.append, 10)
    pub = ros_graph.node.create_publisher(GraspTension, '/tension_in', 10)
    assert ros_graph.spin_until(lambda: pub.get_subscription_count() > 0, 10)

    msg = GraspTension()
    msg.header.frame_id = 'world'
    msg.link_a, msg.link_b = ['thumb'], ['index']
    msg.sigma = [1.6]
    msg.e12 = [Vector3(x=0.0, y=1.0, z=0.0)]

    def received():
        if not got:
            pub.publish(msg)  # until the echo's reply arrives (discovery is asynchronous)
        return bool(got)

    assert ros_graph.spin_until(received, 10), 'no GraspTension came back'
    back = got[0]
    assert back.header.frame_id == 'world'
    assert list(back.link_a) == ['thumb'] and list(back.link_b) == ['index']
    assert list(back.sigma) == pytest.approx([3.2])
    assert back.e12[0].y == 1.0

    req = Learn.Request(bags=['a.mcap', 'b'], mode='tension', n_states=3, smoothing=1.5)
    res = ros_graph.call(Learn, '/echo_learn', req)
    assert res.success
    assert res.n_states == 4
    assert res.log_likelihood == pytest.approx(15.0)
    assert res.model_path == 'a.mcap|b'
    bad = ros_graph.call(Learn, '/echo_learn', Learn.Request(mode='nonsense'))
    assert not bad.success and 'nonsense' in bad.message
