"""Publish one diagnostic_msgs status (a node's health) on /diagnostics."""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue


def publish_status(node, publisher, name, hardware_id, warn, message, values):
    """Publish a DiagnosticArray with one status: WARN if ``warn`` else OK, ``values`` as text."""
    st = DiagnosticStatus(name=name, hardware_id=hardware_id, message=message,
                          level=DiagnosticStatus.WARN if warn else DiagnosticStatus.OK,
                          values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    msg = DiagnosticArray(status=[st])
    msg.header.stamp = node.get_clock().now().to_msg()
    publisher.publish(msg)
