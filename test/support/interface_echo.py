"""Test helper node: echoes graspil_interfaces types back to prove they cross processes.

Subscribes to ``tension_in`` (GraspTension) and republishes every message on
``tension_out`` with sigma doubled; serves ``echo_learn`` (Learn) answering with the
request's values folded into the response.
"""

import sys

import rclpy
from rclpy.node import Node

from graspil_interfaces.msg import GraspTension
from graspil_interfaces.srv import Learn


class InterfaceEcho(Node):

    def __init__(self):
        super().__init__('interface_echo')
        self.pub = self.create_publisher(GraspTension, 'tension_out', 10)
        self.create_subscription(GraspTension, 'tension_in', self.on_tension, 10)
        self.create_service(Learn, 'echo_learn', self.on_learn)

    def on_tension(self, msg):
        msg.sigma = [2.0 * s for s in msg.sigma]
        self.pub.publish(msg)

    def on_learn(self, request, response):
        response.success = request.mode == 'tension'
        response.message = f'{len(request.bags)} bags, mode {request.mode}'
        response.n_states = request.n_states + 1
        response.log_likelihood = request.smoothing * 10.0
        response.model_path = '|'.join(request.bags)
        return response


def main():
    rclpy.init(args=sys.argv)
    node = InterfaceEcho()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
