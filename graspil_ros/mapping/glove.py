"""The CyberGlove's sensors: names in wire order (the input of the glove-to-hand mapping).

The codec (:mod:`graspil_ros.devices.cyberglove`) reads them off the wire in this order,
the calibration (:mod:`.calibration`) keeps one gain and offset per sensor, and the hand
mapping (:mod:`.hand`) maps them to the simulated hand's actuators.
"""

#: The glove's sensors in wire order (22-sensor glove; an 18-sensor glove drops the DIPs).
SENSORS_22 = (
    'thumb_rotation', 'thumb_mcp', 'thumb_ip', 'thumb_abduction',
    'index_mcp', 'index_pip', 'index_dip',
    'middle_mcp', 'middle_pip', 'middle_dip', 'middle_index_abduction',
    'ring_mcp', 'ring_pip', 'ring_dip', 'ring_middle_abduction',
    'little_mcp', 'little_pip', 'little_dip', 'little_ring_abduction',
    'palm_arch', 'wrist_pitch', 'wrist_yaw',
)
SENSORS_18 = tuple(s for s in SENSORS_22 if not s.endswith('_dip'))


def sensor_names(n_sensors: int) -> tuple[str, ...]:
    """Names of the sensors of an ``n_sensors`` glove (18 or 22), in wire order."""
    if n_sensors == 22:
        return SENSORS_22
    if n_sensors == 18:
        return SENSORS_18
    return tuple(f'sensor_{i}' for i in range(n_sensors))
