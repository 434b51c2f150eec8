rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    graspil.compression: zstd
    graspil.duration: '20.100789'
    graspil.graspil_ros_version: 0.1.0
    graspil.host: vm
    graspil.message_count: '3844'
    graspil.metadata.object_mass: '0.24'
    graspil.metadata.object_radius: '0.04'
    graspil.metadata.operator: scripted-operator-2026109
    graspil.metadata.operator_model: 
      graspil_ros.commands.record_demos.ScriptedOperator
    graspil.metadata.plan.aim_offset: '[0.002961941120487873, -9.050857795720249e-05,
      -0.006447323779997972]'
    graspil.metadata.plan.closure: '0.9989313411116177'
    graspil.metadata.plan.finger_bias: '0.15341516356434348'
    graspil.metadata.plan.grasp_s: '1.3766855621094645'
    graspil.metadata.plan.hold_s: '1.8646786921633565'
    graspil.metadata.plan.lift_height: '0.06099694409740421'
    graspil.metadata.plan.lift_s: '2.832004108477379'
    graspil.metadata.plan.palm_tremor_m: '0.0001220264237994832'
    graspil.metadata.plan.reach_s: '1.6156308525598262'
    graspil.metadata.plan.reaction_s: '0.15052908033368048'
    graspil.metadata.plan.seed: '2026109'
    graspil.metadata.plan.squeeze_n: '2.7177130799823446'
    graspil.metadata.plan.start_position: '[-0.2538859175556031, 0.016610897275655186,
      0.3178473189008318]'
    graspil.metadata.plan.tremor_hz: '8.648914230082264'
    graspil.metadata.plan.tremor_rad: '0.0014919930979414978'
    graspil.metadata.set: set10
    graspil.metadata.synthetic: 'true'
    graspil.name: demo_10
    graspil.software.graspil_ros: 0.1.0
    graspil.software.python: 3.11.7
    graspil.software.rosbags: 0.11.9
    graspil.started: '2026-12-17T03:58:41.137+00:00'
    graspil.status: complete
    graspil.stopped: '2026-12-17T03:59:01.269+00:00'
    graspil.storage: mcap
    graspil.topics./cyberglove/joint_states: '827'
    graspil.topics./hand_sim/contacts: '248'
    graspil.topics./hand_sim/fingertip_forces: '248'
    graspil.topics./hand_sim/joint_states: '249'
    graspil.topics./hand_sim/joint_targets: '826'
    graspil.topics./hand_sim/object_pose: '248'
    graspil.topics./hand_sim/palm_pose: '248'
    graspil.topics./hand_sim/palm_target: '702'
    graspil.topics./hand_sim/tension: '248'
  duration:
    nanoseconds: 20100789218
  files:
  - duration:
      nanoseconds: 20100789218
    message_count: 3844
    path: demo_10.mcap
    starting_time:
      nanoseconds_since_epoch: 1797479921162715705
  message_count: 3844
  relative_file_paths:
  - demo_10.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797479921162715705
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 827
    topic_metadata:
      name: /cyberglove/joint_states
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 826
    topic_metadata:
      name: /hand_sim/joint_targets
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 702
    topic_metadata:
      name: /hand_sim/palm_target
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 248
    topic_metadata:
      name: /hand_sim/palm_pose
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 249
    topic_metadata:
      name: /hand_sim/joint_states
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 248
    topic_metadata:
      name: /hand_sim/contacts
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: graspil_interfaces/msg/ContactState
      type_description_hash: 
        RIHS01_b27c302b434091f02a1364e44ea0b4f21db74ff6f10bb8e9e3eb4eca9733c1f1
  - message_count: 248
    topic_metadata:
      name: /hand_sim/tension
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: graspil_interfaces/msg/GraspTension
      type_description_hash: 
        RIHS01_eec8d40a6b4bf6f771134241f1b757040706c0356777883c8e38ab66c8de1450
  - message_count: 248
    topic_metadata:
      name: /hand_sim/fingertip_forces
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: graspil_interfaces/msg/FingertipForceCommand
      type_description_hash: 
        RIHS01_2d657ca8f3a5e9024cf39206472d075f525b93300f06cf47dd7769afdd0a9681
  - message_count: 248
    topic_metadata:
      name: /hand_sim/object_pose
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 0
        durability: volatile
        history: unknown
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: best_effort
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  version: 9
