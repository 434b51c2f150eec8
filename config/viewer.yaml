viewer:
  ros__parameters:
    host: 127.0.0.1             # 0.0.0.0 to serve a Foxglove app on another machine
    port: 8765                  # ws://host:port (0: any free port, logged at start)
    simulator: hand_sim         # node name of the simulator whose topics are shown
    rate: 30.0                  # Hz of wall time the scene is sent at
    force_scale: 0.02           # m of arrow per N of contact force
    frame_id: world
