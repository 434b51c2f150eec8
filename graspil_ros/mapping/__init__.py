"""The paper's deterministic human-to-robot mapping (plain numpy, no rclpy).

* :mod:`.calibration`: per-user glove calibration (gain and offset per sensor, YAML) and the
  calibration procedure (flat hand, fist, thumb poses).
* :mod:`.hand`: calibrated glove joint angles -> the 9 actuated joints of the simulated hand.
* :mod:`.palm`: tracker pose -> palm pose (tracker-to-world and sensor-to-palm transforms,
  workspace scaling).
"""
