# graspil launch replay bag:=BAG [rate:=1.0] [loop:=false] [-p node.key:=value ...]
# ros2 launch graspil_ros replay.launch.py bag:=BAG [rate:=...] [loop:=...]   (ROS install)
description: >-
  replay a recorded bag with its timing (bag_player, /clock from the bag) for RViz, a
  recorder or a test
arguments:
  bag:
    description: the bag directory to play
  rate:
    default: '1.0'
    description: playback speed factor
  loop:
    default: 'false'
    description: start over at the end of the bag
launch:
  - node: bag_player
    parameters: {bag: $(arg bag), rate: $(arg rate), loop: $(arg loop), clock: true}
    wait: {services: [/bag_player/pause]}
