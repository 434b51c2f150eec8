"""Reproduction of a learned grasping skill (paper Fig. 2 step 3, sections V-C and VI).

Pure numpy/PyBullet, no rclpy: the controller node and the experiments share it.

* :mod:`.skill` - a generalised trajectory (GMR means over time) and its column layout;
* :mod:`.fingers` - fingertip points and Jacobians from the hand kinematics (numpy FK);
* :mod:`.controller` - :class:`GraspController`, PD (eq. 4) + PI tension (eq. 5) summed
  into the 9 motor torques (eq. 6), per control mode;
* :mod:`.runner` - :func:`reproduce`, a whole reproduction in an in-process sim World;
* :mod:`.metrics` - success, max / steady-state sigma, Delta T, saturation;
* :mod:`.demonstrate` - scripted position-controlled demonstrations in the simulator;
* :mod:`.pipeline` - demonstrations -> SkillModel -> trajectory for the experiments.
"""
