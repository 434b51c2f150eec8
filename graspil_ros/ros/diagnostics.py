"""Publish one diagnostic_msgs status (a node's health) on /diagnostics."""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue


def publish_status(node, publisher, name, hardware_id, warn, message, values):
    """Publish a DiagnosticArray with one status: WARN if ``warn`` else OK, ``values`` as text.

    A node given its scheduling by ``ros/run.py`` (``node.scheduling``, the 1 kHz nodes'
    ``thread_priority``) also reports what its threads run with (``scheduling``, read back
    from ``/proc`` once, when it was set: reading ~20 threads' stat files costs ~0.9 ms,
    too much for a 1 kHz loop's thread every report) and what was asked
    (``thread_priority``); real-time scheduling asked for and not granted is a WARN.
    """
    sched = getattr(node, 'scheduling', None)
    if sched is not None:
        values = {**values, 'scheduling': sched.policy(), 'thread_priority': sched.requested}
        if sched.requested and not sched.granted:
            warn, message = True, f'{message}; real-time scheduling not granted'
    st = DiagnosticStatus(name=name, hardware_id=hardware_id, message=message,
                          level=DiagnosticStatus.WARN if warn else DiagnosticStatus.OK,
                          values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    msg = DiagnosticArray(status=[st])
    msg.header.stamp = node.get_clock().now().to_msg()
    publisher.publish(msg)
