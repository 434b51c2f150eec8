"""Services whose callback blocks for seconds, beside a 1 kHz loop: their own node and thread.

A reproduction takes seconds. A service callback that blocks on the node's executor would
stop the 1 kHz loop, an ``async`` one is re-run before anything else by rclpy's
executors, and rclpy's MultiThreadedExecutor collapses next to 1 kHz subscriptions
(platform notes). So :class:`BlockingServices` puts such services and the clients they
call on a second node (no high-rate subscriptions) spun by a small MultiThreadedExecutor
in a daemon thread; the callback blocks in that thread while the main node's executor
keeps running the loop.
"""

import threading
import time

import rclpy
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor


def wait(condition, timeout, poll=0.002):
    """Block (this thread only) until ``condition()``; return False on timeout."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(poll)
    return True


class BlockingServices:
    """A node ``<owner>_services`` with its own executor thread; see the module docstring."""

    def __init__(self, owner, threads=3):
        self.node = rclpy.create_node(f'{owner.get_name()}_services', context=owner.context)
        self._owner = owner.get_fully_qualified_name().rstrip('/')
        self.group = ReentrantCallbackGroup()
        self.executor = MultiThreadedExecutor(num_threads=threads, context=owner.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True,
                                       name=f'{owner.get_name()}-services')

    def client(self, srv_type, name):
        """Create a client on the service node."""
        return self.node.create_client(srv_type, name, callback_group=self.group)

    def service(self, srv_type, name, callback):
        """Create a service on the service node (``callback`` may block).

        ``~/x`` names the owner's private namespace (``/controller/x``), not this node's.
        """
        if name.startswith('~/'):
            name = f'{self._owner}/{name[2:]}'
        return self.node.create_service(srv_type, name, callback, callback_group=self.group)

    def start(self):
        """Start spinning (after the services are created)."""
        self.thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # noqa: BLE001 - context shut down under us
            pass

    def call(self, client, request, timeout):
        """Call a service from a blocking callback; None if unavailable or on timeout."""
        if not wait(client.service_is_ready, timeout, 0.01):
            return None
        future = client.call_async(request)
        if not wait(future.done, timeout):
            client.remove_pending_request(future)
            return None
        return future.result()

    def stop(self):
        """Stop the executor thread and destroy the service node."""
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
