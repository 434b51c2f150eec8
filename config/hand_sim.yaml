hand_sim:
  ros__parameters:
    physics_rate: 1000.0        # Hz of sim time (read-only)
    realtime: true              # false: as fast as possible (reproduction experiments)
    lockstep: false             # true: one physics step per effort command (controller-paced)
    lockstep_delay: 0           # lockstep: 0 strict, 1 pipelined (each command acts one period later)
    tick_period: 0.002          # s, stepping timer (realtime)
    max_catch_up: 50            # steps per tick before the sim falls behind
    fast_batch: 20              # steps per tick when not realtime
    state_rate: 250.0           # Hz of sim time for the state topics and /clock
    joint_rate: 0.0             # Hz of sim time for joints, tension, /clock alone between full states (0 = off)
    marker_rate: 20.0           # Hz of sim time for ~/markers (0 = off)
    diagnostics_period: 1.0     # s
    command_timeout: 0.5        # s an effort command stays valid
    step_count: 1               # steps per ~/step call
    start_paused: false
    frame_id: world
    gui: false                  # true: PyBullet's OpenGL viewer (needs a display; xvfb-run headless)
    gui_rate: 30.0              # Hz of wall time the viewer draws at
    feedback_gain: 1.0          # CyberGrasp force = gain * |rendered fingertip force|
    grasp: pinch                # ~/tension decomposes this grasp's contacts: pinch | tripod | five
    thread_priority: 0          # SCHED_FIFO priority 1-99 of the node's threads, 0 = default scheduling;
                                # only with realtime or lockstep (docs/control.md; needs CAP_SYS_NICE / rtprio)
    cpu_affinity: [-1]          # CPUs every thread is pinned to; [-1] = no pinning
    # The sphere, object.radius (m), object.mass (kg), object.stiffness (N/m, sphere-ground
    # c_s), object.damping (N s/m, d_s), object.friction (fingertip-sphere mu_s): not set
    # here, so the node's defaults apply, the paper's sphere, written in one place only
    # (ObjectParams in graspil_ros/sim/bounds.py; `ros2 param get /hand_sim object.mass`).
    # Another sphere: `object: {mass: 0.24}` here, or -p hand_sim.object.mass:=0.24.
    haptics:
      c_f: 2000.0               # N/m fingertip-proxy spring
      d_f: 3.0                  # N s/m fingertip-sphere damper
      sliding_ratio: 0.8        # mu_k / mu_s
      ground_damping: 40.0      # N s/m tangential sphere-ground
      mu_ground: 0.6
      max_penetration: 0.02     # m, deeper = blow-up (reported and reset)
    servo:                      # equation (4) for ~/joint_targets: the hand's one servo, the
      kp: 3.0                   # N m/rad   same gains as the controller's kp, kd, kp_rest,
      kd: 0.012                 # N m s/rad kd_rest (graspil_ros/control/servo.py)
      kp_rest: 1.5
      kd_rest: 0.012
    palm_start: [0.0]           # [x, y, z] m, or [0.0] = hover over the sphere
    posture_start: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]   # rad, ACTUATORS order
