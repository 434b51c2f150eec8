controller:
  ros__parameters:
    rate: 1000.0                # Hz of effort commands (read-only)
    sim_namespace: /hand_sim    # simulator topics and services
    model_directory: models     # <dir>/<name>.npz, as the learner writes them
    bag_directory: reproductions
    record: true                # a bag of every reproduction
    kp: 3.0                     # N m/rad, thumb and index joints: the hand's servo (equation (4)),
    kd: 0.012                   # N m s/rad  the same gains as hand_sim's servo.* (control/servo.py)
    kp_rest: 1.5                # N m/rad, the other fingers' rest posture
    kd_rest: 0.012
    force_gain: 1.0             # proportional gain on the internal-force error (equation (5): 1)
    ki: 10.0                    # 1/s, integral gain of equation (5) (the paper gives no value)
    f_int: virtual linkage      # eq. (5)'s f_int,a: virtual linkage (paper) | per-finger (departure)
    integral_limit: 0.0         # N s, optional anti-windup clamp; 0 = none, as equation (5)
    torque_limits: [0.0]        # N m x 9 (ACTUATORS order); [0.0] = the hand model's limits
    watchdog_timeout: 0.05      # s: older joint state = hold / zero the hand
    watchdog_action: hold       # hold | zero
    abort_after: 1.0            # s of stale state before the reproduction fails
    approach_time: 0.5          # s from the reset posture to the skill's start
    hold_time: 1.5              # s of hold after the learned trajectory
    object_friction: -1.0       # < 0: keep the simulator's (hand_sim object.friction); >= 0: set it
    lift_height: 0.02           # m, success threshold
    hold_window: 0.5            # s, both fingers must hold the sphere at the end
    steady_window: 1.0          # s, mean sigma window
    service_timeout: 5.0        # s to wait for a simulator service
    diagnostics_period: 1.0     # s
    lockstep: false             # true (with hand_sim lockstep): one command per new state, at once
    resend_after: 0.1           # s, lockstep: unanswered (lost) command sent again
    thread_priority: 0          # SCHED_FIFO priority 1-99 of the node's threads (ros2_control's thread_priority);
                                # 0 = default scheduling. 50 keeps the free-running 1 kHz loop on a busy host
                                # (docs/control.md); the OS may refuse it (a warning; needs CAP_SYS_NICE / rtprio)
    cpu_affinity: [-1]          # CPUs every thread is pinned to (ros2_control's cpu_affinity); [-1] = no pinning
