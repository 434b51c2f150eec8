"""``main()`` plumbing shared by every node: one executor choice, spin, clean shutdown.

Every node runs on the executor that :func:`make_executor` builds: rclpy's
``rclpy.experimental.EventsExecutor`` (the C++ events executor, in these Jazzy wheels) by
default, ``SingleThreadedExecutor`` as the fallback (``--ros-args -p executor:=single``,
or ``GRASPIL_EXECUTOR=single`` in the environment). ``bench/controller_bench.py`` measures
both on the nodes' own ping-pong pattern (two processes, JointState against
Float64MultiArray): the events executor answers more round trips per second. rclpy's
MultiThreadedExecutor is not offered: it collapses to tens of Hz next to a ~1 kHz
subscription (see the platform notes).

:func:`spin` always spins with a timeout: measured here, ``EventsExecutor.spin()`` (and
``spin_until_future_complete`` without a timeout) in a process that only answers
subscriptions never ran a callback, while the same executor spun in bounded slices did.

Limits of the EventsExecutor in these wheels (checked here): a subscription callback that
takes the MessageInfo (two arguments) raises ``SystemError``, and a node with a guard
condition raises ``RuntimeError: Guard conditions not supported``. The device drivers
hand records from their reader thread through a guard condition, so their class says
``EXECUTOR = 'single'``; the recorder takes its receive stamps itself.
"""

import faulthandler
import gc
import os
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.task import Future

#: executor names accepted by :func:`make_executor` (first = default)
EXECUTORS = ('events', 'single')

#: s per spin slice (the loop re-checks shutdown in between; callbacks run meanwhile)
SLICE = 0.5

#: the signal on which a node prints every thread's Python stack to stderr (its log) and
#: runs on: ``kill -USR1 <pid>``; ``graspil launch`` sends it to a node that outlives its
#: SIGINT, before it escalates
STACKS_SIGNAL = signal.SIGUSR1

#: s the clean-up after the spin may take before the node prints every thread's stack
#: (a clean-up that hangs says where; the node is not stopped by it)
CLEANUP_DUMP = 3.0


def executor_name(node=None):
    """Return the executor name (``executor`` parameter, class ``EXECUTOR``, environment).

    The ``executor`` parameter wins; its default is the node class's ``EXECUTOR``, else
    GRASPIL_EXECUTOR, else ``events``.

    Raises ValueError for an unknown name.
    """
    name = os.environ.get('GRASPIL_EXECUTOR', EXECUTORS[0])
    # a node whose entities the events executor cannot run says so (class attribute)
    name = getattr(node, 'EXECUTOR', None) or name
    if node is not None:
        from rcl_interfaces.msg import ParameterDescriptor

        if not node.has_parameter('executor'):
            node.declare_parameter('executor', name, ParameterDescriptor(
                description='executor of this node: events (rclpy.experimental.'
                'EventsExecutor) or single (SingleThreadedExecutor, the fallback)',
                read_only=True, additional_constraints='one of: ' + ', '.join(EXECUTORS)))
        name = node.get_parameter('executor').value
    if name not in EXECUTORS:
        raise ValueError(f'executor is {name!r}; use one of {list(EXECUTORS)}')
    return name


def make_executor(name=None, context=None):
    """Build the executor ``name`` (``events`` or ``single``; default from the environment)."""
    name = name or executor_name()
    if name == 'events':
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    if name == 'single':
        return SingleThreadedExecutor(context=context)
    raise ValueError(f'executor is {name!r}; use one of {list(EXECUTORS)}')


def spin(executor, context=None, until=None):
    """Spin ``executor`` in bounded slices until shutdown (or until ``until`` is done)."""
    done = until if until is not None else Future()
    while rclpy.ok(context=context) and not done.done():
        executor.spin_until_future_complete(done, timeout_sec=SLICE)


def _claim(node):
    """Claim the node's name on its domain (ros/registry.py); warn if another holds it."""
    from graspil_ros.ros import registry

    name, domain = node.get_fully_qualified_name(), node.context.get_domain_id()
    held = registry.claim(domain, name)
    if isinstance(held, registry.Holder):
        node.get_logger().warning(
            f'another process holds the node name {name} on ROS_DOMAIN_ID {domain}: '
            f'{held.describe()}; two nodes of one name confuse every client of them')
        return None
    return held


def _schedule(node):
    """Give the process the node's ``thread_priority`` and ``cpu_affinity``; log what ran.

    Every thread that exists now (the executor's, the DDS transport's, the node's own) is
    set, and threads started later inherit it (:mod:`graspil_ros.scheduling`); the log line
    and ``node.scheduling`` (for the node's diagnostics) are what the threads were read back
    to run with. A refusal is a warning: the node runs on with default scheduling.
    """
    from graspil_ros import scheduling

    if not node.has_parameter('thread_priority'):
        return
    cpus = [int(c) for c in node.get_parameter('cpu_affinity').value
            if int(c) >= 0] if node.has_parameter('cpu_affinity') else []
    result = scheduling.realtime_process(int(node.get_parameter('thread_priority').value),
                                         tuple(cpus))
    node.scheduling = result
    log = node.get_logger()
    (log.warning if result.requested and not result.granted else log.info)(result.describe())


def run_node(factory, args=None):
    """Create the node with ``factory()`` and spin it until SIGINT / SIGTERM or shutdown.

    A ValueError raised while the node is built (a bad parameter) is printed as one line
    and gives exit code 2, so ``ros2 run`` users see what to change.

    SIGINT (Ctrl-C) and SIGTERM end the spin loop through this function's own handlers
    (rclpy's are not installed): rclpy's handler shuts the context down at once, under a
    callback that may be running (a timer publishing, a reader thread logging), which then
    fails with "publisher's context is invalid" and a traceback. Here the loop ends
    between two slices, the node's ``close()`` runs while the context is still valid,
    then the node, the executor and the context are shut down in that order; the exit
    code is 0.

    A node that does not stop says where it is: SIGUSR1 (:data:`STACKS_SIGNAL`) prints every
    thread's Python stack to stderr at any time (:mod:`faulthandler`, from its C signal
    handler, so also while the main thread is inside the middleware), and a clean-up that
    takes longer than :data:`CLEANUP_DUMP` s prints them by itself.

    Once built, the node claims its name on its domain for this process
    (:mod:`graspil_ros.ros.registry`): ``graspil launch`` refuses to start a second one and
    knows its own nodes are up. A node with a ``thread_priority`` parameter (the two 1 kHz
    nodes) then gets its real-time scheduling (:func:`_schedule`), before it spins.
    """
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=sys.argv if args is None else args,
               signal_handler_options=SignalHandlerOptions.NO)
    stop = Future()

    def on_signal(signum, _frame):
        if not stop.done():
            stop.set_result(signum)

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    faulthandler.register(STACKS_SIGNAL, all_threads=True)
    node = None
    executor = None
    claim = None
    code = 0
    try:
        node = factory()
        claim = _claim(node)
        executor = make_executor(executor_name(node))
        executor.add_node(node)
        _schedule(node)
        # what start-up made (modules, compiled kernels, the node) stays alive: out of the
        # collector's generations, a full collection during a 1 kHz loop does not walk it
        gc.freeze()
        spin(executor, until=stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as error:
        print(f'error: {error}', file=sys.stderr)
        code = 2
    finally:
        for s in previous:                  # a second signal must not cut the clean-up
            signal.signal(s, signal.SIG_IGN)
        faulthandler.dump_traceback_later(CLEANUP_DUMP)
        if node is not None:
            close = getattr(node, 'close', None)
            if close:
                close()
            if executor is not None:
                executor.remove_node(node)
            node.destroy_node()
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown()
        if claim is not None:
            claim.release()
        faulthandler.cancel_dump_traceback_later()
        for s, handler in previous.items():
            signal.signal(s, handler)
    return code
