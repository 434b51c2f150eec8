"""A service client for command-line tools: wait for a service, call it, say what is missing.

One short-lived rclpy context on the caller's ROS_DOMAIN_ID (and discovery settings): wait
up to a timeout for the service, and when it does not appear name the node that serves it
and how to start it. Used by the ``graspil`` client commands (learn, reproduce, record,
calibrate), which import it only when they run.
"""

import os
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor

#: service -> (node that serves it, the graph that starts it)
PROVIDERS = {
    '/learner/learn': ('learner', 'reproduce'),
    '/controller/reproduce': ('controller', 'reproduce'),
    '/recorder/start': ('recorder', 'teleop'),
    '/recorder/stop': ('recorder', 'teleop'),
    '/recorder/split': ('recorder', 'teleop'),
}


#: requests sent at most by one ``Session.call`` with ``resend`` (then it only waits)
RESENDS = 5


class Requests:
    """The requests one call sent on ``client``: an answer to any of them ends the call.

    Resending a request that is safe to repeat recovers an answer rmw_fastrtps dropped (the
    server had not yet discovered the client's reply reader); a slow answer to an earlier
    request still counts. Used by :meth:`Session.call` and ``launch.Graph.call``.
    """

    def __init__(self, client, request):
        self.client, self.request = client, request
        self.futures = []
        self.sent = None

    def send(self):
        """Send the request (again); remember when."""
        self.futures.append(self.client.call_async(self.request))
        self.sent = time.monotonic()

    def answered(self):
        """Return whether one of the requests has its answer."""
        return any(f.done() for f in self.futures)

    def result(self):
        """Return the first answer that came."""
        return next(f for f in self.futures if f.done()).result()

    def forget(self):
        """Stop waiting for the answers still pending."""
        for f in self.futures:
            if not f.done():
                self.client.remove_pending_request(f)


class ClientError(RuntimeError):
    """The service is missing, went away, or the call was refused."""


def start_hint(service):
    """How to start the node that serves ``service``."""
    node, graph = PROVIDERS.get(service, (service.strip('/').split('/')[0], None))
    if node == 'hand_mapper':
        graph = 'teleop'
    how = [f'`graspil launch {graph}`' if graph else None,
           f'`ros2 launch graspil_ros {graph}.launch.py`' if graph else None,
           f'`ros2 run graspil_ros {node}` (venv: .venv/lib/graspil_ros/{node})']
    return f'start the {node} node: ' + ', or '.join(h for h in how if h)


class Session:
    """An rclpy context and node to call services and listen to topics from the CLI."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context)  # own context: no signal handlers; not argv
        self.node = rclpy.create_node(f'graspil_cli_{os.getpid()}', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate, timeout=None, period=0.05, tick=None):
        """Spin until ``predicate()``; return False after ``timeout`` s (None = never)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while not predicate():
            if deadline is not None and time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=period)
            if tick:
                tick()
        return True

    def call(self, srv_type, service, request, timeout, tick=None, resend=None):
        """Wait up to ``timeout`` s for ``service``, call it and return the response.

        Raise ClientError naming the node to start when the service does not appear, or
        when its server goes away before it answers. ``tick`` runs between spins (progress).
        ``resend`` (s), for a request that is safe to repeat: ask again when no answer came
        within that long, :data:`RESENDS` requests at most, and take the first answer to any
        (rmw_fastrtps drops the answer to a client whose reply reader the server has not
        yet discovered; see graspil_ros.ros.launch.Graph.call).
        """
        client = self.node.create_client(srv_type, service)
        try:
            if not self.spin_until(client.service_is_ready, timeout):
                raise ClientError(f'no service {service} after {timeout:g} s '
                                  f'(ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID", "0")}); '
                                  f'{start_hint(service)}')
            calls = Requests(client, request)
            calls.send()
            gone_since = None

            def done():
                nonlocal gone_since
                if calls.answered():
                    return True
                if (resend is not None and time.monotonic() - calls.sent > resend
                        and len(calls.futures) < RESENDS):
                    calls.send()
                if client.service_is_ready():
                    gone_since = None
                elif gone_since is None:
                    gone_since = time.monotonic()
                elif time.monotonic() - gone_since > 3.0:
                    raise ClientError(f'the server of {service} went away before it '
                                      'answered (see its log)')
                return False

            self.spin_until(done, None, tick=tick)
            return calls.result()
        finally:
            self.node.destroy_client(client)

    def follow_log(self, node_name, callback):
        """Call ``callback(text)`` with every /rosout line of ``node_name`` from now on."""
        from rcl_interfaces.msg import Log

        def on_log(msg):
            if msg.name == node_name:
                callback(msg.msg)
        self.node.create_subscription(Log, '/rosout', on_log, 100)

    def close(self):
        """Destroy the node and the context."""
        self.executor.shutdown()
        self.node.destroy_node()
        if self.context.ok():
            rclpy.shutdown(context=self.context)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
