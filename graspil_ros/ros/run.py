"""``main()`` plumbing shared by every node: init, spin, clean shutdown, exit code."""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor


def run_node(factory, args=None):
    """Create the node with ``factory()`` and spin it until Ctrl-C or shutdown.

    A SingleThreadedExecutor is used on purpose: rclpy's MultiThreadedExecutor collapses
    to tens of Hz next to a ~1 kHz subscription (see the platform notes). A ValueError
    raised while the node is built (a bad parameter) is printed as one line and gives
    exit code 2, so ``ros2 run`` users see what to change.
    """
    rclpy.init(args=sys.argv if args is None else args)
    node = None
    code = 0
    try:
        node = factory()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as error:
        print(f'error: {error}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code
