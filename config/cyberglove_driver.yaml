# cyberglove_driver: CyberGlove driver: raw and calibrated JointState, /diagnostics, reconnects by itself.
# Every key is a declared parameter (see the node module for descriptions).
cyberglove_driver:
  ros__parameters:
    transport: serial
    port: /dev/ttyUSB0
    baudrate: 115200
    stopbits: 1
    can: {interface: socketcan, channel: graspil, bitrate: 1000000}
    replay: {file: '', speed: 1.0, loop: false, delay: 0.0}
    reconnect_period: 1.0
    data_timeout: 1.0
    reader_priority: 0
    diagnostics_period: 1.0
    configure_device: true
    publish_in_reader_thread: true
    rate_hz: 100.0
    stream: true
    n_sensors: 22
    bits: 8
    status_byte: false
    timestamp: false
    ack_timeout: 0.3
    calibration_file: ~/.graspil/glove_calibration.yaml
    frame_id: cyberglove
    joint_prefix: ''
