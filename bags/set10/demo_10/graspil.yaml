name: demo_10
status: complete
graspil_ros_version: 0.1.0
started: '2026-12-17T03:58:41.137+00:00'
storage: mcap
compression: zstd
host: vm
software:
  graspil_ros: 0.1.0
  rosbags: 0.11.9
  python: 3.11.7
stopped: '2026-12-17T03:59:01.628+00:00'
message_count: 3844
duration: 20.100789
topics:
  /cyberglove/joint_states: 827
  /hand_sim/joint_targets: 826
  /hand_sim/palm_target: 702
  /hand_sim/palm_pose: 248
  /hand_sim/joint_states: 249
  /hand_sim/contacts: 248
  /hand_sim/tension: 248
  /hand_sim/fingertip_forces: 248
  /hand_sim/object_pose: 248
metadata:
  operator: scripted-operator-2026109
  object_radius: 0.04
  object_mass: 0.24
  synthetic: 'true'
  set: set10
  operator_model: graspil_ros.commands.record_demos.ScriptedOperator
  plan.seed: '2026109'
  plan.reach_s: '1.6156308525598262'
  plan.grasp_s: '1.3766855621094645'
  plan.lift_s: '2.832004108477379'
  plan.hold_s: '1.8646786921633565'
  plan.start_position: '[-0.2538859175556031, 0.016610897275655186, 0.3178473189008318]'
  plan.aim_offset: '[0.002961941120487873, -9.050857795720249e-05, -0.006447323779997972]'
  plan.lift_height: '0.06099694409740421'
  plan.closure: '0.9989313411116177'
  plan.finger_bias: '0.15341516356434348'
  plan.squeeze_n: '2.7177130799823446'
  plan.reaction_s: '0.15052908033368048'
  plan.tremor_rad: '0.0014919930979414978'
  plan.tremor_hz: '8.648914230082264'
  plan.palm_tremor_m: '0.0001220264237994832'
