name: demo_03
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-13T05:51:18.385+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-13T05:51:34.502+00:00'
message_count: 2980
duration: 15.825245
topics:
  /cyberglove/joint_states: 1516
  /hand_sim/palm_pose: 244
  /hand_sim/joint_states: 244
  /hand_sim/contacts: 244
  /hand_sim/tension: 244
  /hand_sim/fingertip_forces: 244
  /hand_sim/object_pose: 244
metadata:
  operator: scripted-operator-2026102
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026102'
  plan.reach_s: '1.7342220737700944'
  plan.grasp_s: '1.2906327568152645'
  plan.lift_s: '2.4128316555931733'
  plan.hold_s: '1.992913938068932'
  plan.start_position: '[-0.26071973827278877, 0.00934776335531335, 0.29352611370944043]'
  plan.aim_offset: '[0.0010115567304605404, -0.002229933591347679, -0.0058800330232164294]'
  plan.lift_height: '0.061308735127876615'
  plan.closure: '0.9167818777925382'
  plan.squeeze_n: '3.1547696198165065'
  plan.reaction_s: '0.15012076878099995'
  plan.tremor_rad: '0.0010160825876377318'
  plan.tremor_hz: '10.638278132291365'
  plan.palm_tremor_m: '0.0002762372358699047'
