"""QoS profiles used across the node graph, named by role."""

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    qos_profile_sensor_data,
    QoSProfile,
    ReliabilityPolicy,
)

#: Device drivers and the simulator's high-rate state: best effort, keep last 5.
SENSOR = qos_profile_sensor_data

#: Effort commands at 1 kHz: a late command is worthless, only the newest counts.
COMMANDS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)

#: Results a late joiner must still get (learned trajectories, robot description).
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: Low-rate reliable streams (diagnostics, tension, contact state for recording).
RELIABLE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
