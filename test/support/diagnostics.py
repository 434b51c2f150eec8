"""Reading diagnostic_msgs/DiagnosticArray messages in tests."""


def diag_values(msgs, name_part):
    """Latest (level, message, {key: value}) of the status whose name contains name_part."""
    for msg in reversed(msgs):
        for status in msg.status:
            if name_part in status.name:
                return status.level, status.message, {kv.key: kv.value for kv in status.values}
    return None
