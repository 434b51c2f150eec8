# cybergrasp_driver: CyberGrasp driver: fingertip force commands to the exoskeleton, with a 100 ms watchdog.
# Every key is a declared parameter (see the node module for descriptions).
cybergrasp_driver:
  ros__parameters:
    transport: serial
    port: /dev/ttyUSB2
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
    max_force_n: 12.0
    watchdog_timeout: 0.1
    send_rate_hz: 200.0
    enable_on_start: true
    frame_id: cybergrasp
