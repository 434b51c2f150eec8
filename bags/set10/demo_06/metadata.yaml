rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    graspil.compression: zstd
    graspil.duration: '16.961597'
    graspil.graspil_ros_version: 0.1.0
    graspil.host: vm
    graspil.message_count: '4221'
    graspil.metadata.object_mass: '0.24'
    graspil.metadata.object_radius: '0.04'
    graspil.metadata.operator: scripted-operator-2026105
    graspil.metadata.operator_model: 
      graspil_ros.commands.record_demos.ScriptedOperator
    graspil.metadata.plan.aim_offset: '[-0.0002051248140277238, -0.0017528703505683976,
      -0.005659459849655619]'
    graspil.metadata.plan.closure: '1.0915683904517908'
    graspil.metadata.plan.finger_bias: '0.0743127624781519'
    graspil.metadata.plan.grasp_s: '1.4093162047393943'
    graspil.metadata.plan.hold_s: '2.1242046260629324'
    graspil.metadata.plan.lift_height: '0.08270260967733363'
    graspil.metadata.plan.lift_s: '2.4'
    graspil.metadata.plan.palm_tremor_m: '0.00015926944356963986'
    graspil.metadata.plan.reach_s: '1.643379651345093'
    graspil.metadata.plan.reaction_s: '0.2309307753137999'
    graspil.metadata.plan.seed: '2026105'
    graspil.metadata.plan.squeeze_n: '2.673895975845235'
    graspil.metadata.plan.start_position: '[-0.22207784380931922, -0.028172111512506297,
      0.28481876310495496]'
    graspil.metadata.plan.tremor_hz: '11.245731490012934'
    graspil.metadata.plan.tremor_rad: '0.0006678236551322452'
    graspil.metadata.set: set10
    graspil.metadata.synthetic: 'true'
    graspil.name: demo_06
    graspil.software.graspil_ros: 0.1.0
    graspil.software.python: 3.11.7
    graspil.software.rosbags: 0.11.9
    graspil.started: '2026-12-17T03:56:52.980+00:00'
    graspil.status: complete
    graspil.stopped: '2026-12-17T03:57:09.962+00:00'
    graspil.storage: mcap
    graspil.topics./cyberglove/joint_states: '967'
    graspil.topics./hand_sim/contacts: '237'
    graspil.topics./hand_sim/fingertip_forces: '237'
    graspil.topics./hand_sim/joint_states: '237'
    graspil.topics./hand_sim/joint_targets: '967'
    graspil.topics./hand_sim/object_pose: '237'
    graspil.topics./hand_sim/palm_pose: '237'
    graspil.topics./hand_sim/palm_target: '865'
    graspil.topics./hand_sim/tension: '237'
  duration:
    nanoseconds: 16961597258
  files:
  - duration:
      nanoseconds: 16961597258
    message_count: 4221
    path: demo_06.mcap
    starting_time:
      nanoseconds_since_epoch: 1797479812999393032
  message_count: 4221
  relative_file_paths:
  - demo_06.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797479812999393032
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 967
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
  - message_count: 967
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
  - message_count: 865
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
  - message_count: 237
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
  - message_count: 237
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
  - message_count: 237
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
  - message_count: 237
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
  - message_count: 237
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
  - message_count: 237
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
