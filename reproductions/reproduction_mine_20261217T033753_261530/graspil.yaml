name: reproduction_mine_20261217T033753_261530
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:37:53.262+00:00'
storage: mcap
compression: none
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:38:19.392+00:00'
message_count: 42686
duration: 25.913775
topics:
  /hand_sim/joint_states: 11329
  /hand_sim/palm_pose: 2839
  /hand_sim/object_pose: 2839
  /hand_sim/contacts: 2934
  /hand_sim/tension: 11424
  /hand_sim/commands: 11321
metadata:
  kind: reproduction
  model: models/mine.npz
  mode: tension
  object_radius: 0.04
  object_mass: 0.4
  object_friction: 1.5
