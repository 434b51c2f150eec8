# graspil launch reproduce [models:=DIR] [reproductions:=DIR] [-p node.key:=value ...]
# ros2 launch graspil_ros reproduce.launch.py [models:=...] [reproductions:=...]   (ROS install)
description: >-
  learning and reproduction: learner (graspil learn), hand_sim in lock-step with the
  controller (graspil reproduce)
arguments:
  models:
    default: models
    description: directory the learner saves models in and the controller loads them from
  reproductions:
    default: reproductions
    description: directory of the bag the controller writes of every reproduction
launch:
  - node: learner
    parameters: {model_directory: $(arg models)}
    wait: {services: [/learner/learn]}
  # lock-step: one physics step per effort command (HAND_SIM_LOCKSTEP of ros/params.py)
  - node: hand_sim
    parameters: {lockstep: true, command_timeout: 0.005, marker_rate: 0.0}
    wait: {services: [/hand_sim/reset, /hand_sim/set_object]}
  - node: controller
    parameters:
      model_directory: $(arg models)
      bag_directory: $(arg reproductions)
      lockstep: true
      diagnostics_period: 0.5         # progress of graspil reproduce
    wait: {services: [/controller/reproduce]}
