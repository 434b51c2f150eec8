"""Shared parts of the ``graspil`` client commands (the rclpy side is ros/client.py)."""

import sys


def add_timeout(parser, default=10.0):
    """Add the ``--timeout`` option every client command has."""
    parser.add_argument('--timeout', type=float, default=default,
                        help=f's to wait for the service to appear (default {default:g})')


def fail(text):
    """Print ``text`` on stderr; return exit code 1."""
    print(f'graspil: {text}', file=sys.stderr)
    return 1


def trigger(service, timeout, resend=None):
    """Call a std_srvs/Trigger service; print its message; return the exit code.

    ``resend`` (s) asks again after that long without an answer: only for a request that
    is safe to repeat.
    """
    from std_srvs.srv import Trigger

    from graspil_ros.ros.client import ClientError, Session
    try:
        with Session() as session:
            res = session.call(Trigger, service, Trigger.Request(), timeout, resend=resend)
    except ClientError as error:
        return fail(str(error))
    if not res.success:
        return fail(f'{service}: {res.message}')
    print(res.message)
    return 0
