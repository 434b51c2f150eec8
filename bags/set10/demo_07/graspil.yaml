name: demo_07
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:57:13.293+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:57:33.003+00:00'
message_count: 5258
duration: 19.480525
topics:
  /cyberglove/joint_states: 1224
  /hand_sim/joint_targets: 1226
  /hand_sim/palm_target: 1170
  /hand_sim/palm_pose: 273
  /hand_sim/joint_states: 273
  /hand_sim/contacts: 273
  /hand_sim/tension: 273
  /hand_sim/fingertip_forces: 273
  /hand_sim/object_pose: 273
metadata:
  operator: scripted-operator-2026106
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026106'
  plan.reach_s: '2.325658343103513'
  plan.grasp_s: '1.3278124074637356'
  plan.lift_s: '2.4662521998804263'
  plan.hold_s: '2.356281744955535'
  plan.start_position: '[-0.26347114882821987, 0.007698507520463464, 0.3095704318254814]'
  plan.aim_offset: '[-0.0025222239745463595, 0.0009777680266130932, -0.005713937938767008]'
  plan.lift_height: '0.06645876170643804'
  plan.closure: '1.0098943115669519'
  plan.finger_bias: '0.11099371147068496'
  plan.squeeze_n: '3.1770798329599064'
  plan.reaction_s: '0.2034492867524364'
  plan.tremor_rad: '0.0009986688613485017'
  plan.tremor_hz: '11.620602829756544'
  plan.palm_tremor_m: '0.0001355828396782009'
