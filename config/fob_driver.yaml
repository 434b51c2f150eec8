# fob_driver: Flock of Birds driver: the palm's PoseStamped in the world, /diagnostics, reconnects.
# Every key is a declared parameter (see the node module for descriptions).
fob_driver:
  ros__parameters:
    transport: serial
    port: /dev/ttyUSB1
    baudrate: 38400
    stopbits: 2
    can: {interface: socketcan, channel: graspil, bitrate: 1000000}
    replay: {file: '', speed: 1.0, loop: false, delay: 0.0}
    reconnect_period: 1.0
    data_timeout: 1.0
    reader_priority: 0
    diagnostics_period: 1.0
    configure_device: true
    publish_in_reader_thread: true
    format: position_angles
    rate_hz: 100.0
    measurement_rate_hz: 100.0
    stream: true
    range_inches: 36.0
    hemisphere: ''
    button_mode: false
    group_mode: false
    address: 1
    frame_id: world
    tracker_frame_id: fob_transmitter
    tracker_to_world:
      translation: [0.0, 0.0, 0.0]
      rotation: [1.0, 0.0, 0.0, 0.0]
    sensor_to_palm:
      translation: [0.0, 0.0, 0.0]
      rotation: [0.0, 0.0, 0.0, 1.0]
