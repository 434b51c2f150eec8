name: demo_07
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:52:43.963+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:52:55.641+00:00'
message_count: 2855
duration: 11.519365
topics:
  /cyberglove/joint_states: 1154
  /hand_sim/palm_pose: 283
  /hand_sim/joint_states: 283
  /hand_sim/contacts: 284
  /hand_sim/tension: 284
  /hand_sim/fingertip_forces: 284
  /hand_sim/object_pose: 283
metadata:
  operator: scripted-operator-2026106
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026106'
  plan.reach_s: '2.1971846422622803'
  plan.grasp_s: '1.6486255249563038'
  plan.lift_s: '2.7360830943705645'
  plan.hold_s: '2.348837157246145'
  plan.start_position: '[-0.26993058069206527, 0.018685972350194008, 0.291853888713928]'
  plan.aim_offset: '[0.0013070061436973885, 0.0013127592301651605, -0.00359779496097458]'
  plan.lift_height: '0.09918503395405975'
  plan.closure: '0.9550961705726004'
  plan.squeeze_n: '3.228308458674391'
  plan.reaction_s: '0.21610390343281444'
  plan.tremor_rad: '0.0005796293375756068'
  plan.tremor_hz: '10.651845351075396'
  plan.palm_tremor_m: '0.00016430310306164958'
