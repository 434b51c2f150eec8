"""The operator: the one model of a person demonstrating the pinch (plain numpy/scipy, no rclpy).

:mod:`.model` holds the phase timeline, the min-jerk profiles, the pinch posture, the
person's variability and the operator performing a plan; the device emulators, the
``operator_emulator`` node (``graspil record-demos``), the simulated demonstrations, the
synthetic profiles and the scripted grasp all use it.
"""
