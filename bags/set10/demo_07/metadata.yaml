rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    graspil.compression: zstd
    graspil.duration: '11.519365'
    graspil.graspil_ros_version: 0.1.0
    graspil.host: vm
    graspil.message_count: '2855'
    graspil.metadata.object_mass: '0.24'
    graspil.metadata.object_radius: '0.04'
    graspil.metadata.operator: scripted-operator-2026106
    graspil.metadata.operator_model: 
      graspil_ros.commands.record_demos.ScriptedOperator
    graspil.metadata.plan.aim_offset: '[0.0013070061436973885, 0.0013127592301651605,
      -0.00359779496097458]'
    graspil.metadata.plan.closure: '0.9550961705726004'
    graspil.metadata.plan.grasp_s: '1.6486255249563038'
    graspil.metadata.plan.hold_s: '2.348837157246145'
    graspil.metadata.plan.lift_height: '0.09918503395405975'
    graspil.metadata.plan.lift_s: '2.7360830943705645'
    graspil.metadata.plan.palm_tremor_m: '0.00016430310306164958'
    graspil.metadata.plan.reach_s: '2.1971846422622803'
    graspil.metadata.plan.reaction_s: '0.21610390343281444'
    graspil.metadata.plan.seed: '2026106'
    graspil.metadata.plan.squeeze_n: '3.228308458674391'
    graspil.metadata.plan.start_position: '[-0.26993058069206527, 0.018685972350194008,
      0.291853888713928]'
    graspil.metadata.plan.tremor_hz: '10.651845351075396'
    graspil.metadata.plan.tremor_rad: '0.0005796293375756068'
    graspil.metadata.set: set10
    graspil.metadata.synthetic: 'true'
    graspil.name: demo_07
    graspil.software.graspil_ros: 0.1.0
    graspil.software.python: 3.11.7
    graspil.software.rosbags: 0.11.9
    graspil.started: '2026-12-13T05:52:43.963+00:00'
    graspil.status: complete
    graspil.stopped: '2026-12-13T05:52:55.505+00:00'
    graspil.storage: mcap
    graspil.topics./cyberglove/joint_states: '1154'
    graspil.topics./hand_sim/contacts: '284'
    graspil.topics./hand_sim/fingertip_forces: '284'
    graspil.topics./hand_sim/joint_states: '283'
    graspil.topics./hand_sim/object_pose: '283'
    graspil.topics./hand_sim/palm_pose: '283'
    graspil.topics./hand_sim/tension: '284'
  duration:
    nanoseconds: 11519364899
  files:
  - duration:
      nanoseconds: 11519364899
    message_count: 2855
    path: demo_07.mcap
    starting_time:
      nanoseconds_since_epoch: 1797141163977622941
  message_count: 2855
  relative_file_paths:
  - demo_07.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797141163977622941
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 1154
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
  - message_count: 283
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
  - message_count: 283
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
  - message_count: 284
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
  - message_count: 284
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
  - message_count: 284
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
  - message_count: 283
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
