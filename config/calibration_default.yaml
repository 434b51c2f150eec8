# graspil_ros CyberGlove calibration: joint angle (rad) = gain * normalised sensor + offset,
# with the normalised sensor value in 0..1 ((v - 1) / 254 for the 8-bit glove).
# Nominal values for an average hand; run the hand_mapper calibration services
# (~/calibrate/flat_hand, ~/calibrate/fist, ~/calibrate/thumb, then ~/calibrate)
# to write a per-user file. `poses` are the reference joint angles (rad) the user holds.
format: graspil-glove-calibration-1
user: default
sensors:
  thumb_rotation: {gain: 1.5, offset: -0.45}
  thumb_mcp: {gain: 1.6, offset: -0.24}
  thumb_ip: {gain: 1.8, offset: -0.27}
  thumb_abduction: {gain: 1.4, offset: -0.35}
  index_mcp: {gain: 2.0, offset: -0.30}
  index_pip: {gain: 2.2, offset: -0.33}
  index_dip: {gain: 1.6, offset: -0.24}
  middle_mcp: {gain: 2.0, offset: -0.30}
  middle_pip: {gain: 2.2, offset: -0.33}
  middle_dip: {gain: 1.6, offset: -0.24}
  middle_index_abduction: {gain: 0.8, offset: -0.40}
  ring_mcp: {gain: 2.0, offset: -0.30}
  ring_pip: {gain: 2.2, offset: -0.33}
  ring_dip: {gain: 1.6, offset: -0.24}
  ring_middle_abduction: {gain: 0.8, offset: -0.40}
  little_mcp: {gain: 2.0, offset: -0.30}
  little_pip: {gain: 2.2, offset: -0.33}
  little_dip: {gain: 1.6, offset: -0.24}
  little_ring_abduction: {gain: 0.8, offset: -0.40}
  palm_arch: {gain: 1.0, offset: -0.30}
  wrist_pitch: {gain: 2.0, offset: -1.00}
  wrist_yaw: {gain: 1.2, offset: -0.60}
poses:
  # hand flat on a table, fingers together, thumb alongside the index
  flat_hand: {thumb_rotation: 0.0, thumb_mcp: 0.0, thumb_ip: 0.0, thumb_abduction: 0.0,
              index_mcp: 0.0, index_pip: 0.0, index_dip: 0.0, middle_mcp: 0.0,
              middle_pip: 0.0, middle_dip: 0.0, middle_index_abduction: 0.0, ring_mcp: 0.0,
              ring_pip: 0.0, ring_dip: 0.0, ring_middle_abduction: 0.0, little_mcp: 0.0,
              little_pip: 0.0, little_dip: 0.0, little_ring_abduction: 0.0, palm_arch: 0.0,
              wrist_pitch: 0.0, wrist_yaw: 0.0}
  # tight fist, thumb wrapped over the middle phalanges of index and middle finger
  fist: {thumb_mcp: 0.80, thumb_ip: 0.90, index_mcp: 1.45, index_pip: 1.65, index_dip: 1.00,
         middle_mcp: 1.45, middle_pip: 1.65, middle_dip: 1.00, ring_mcp: 1.45,
         ring_pip: 1.65, ring_dip: 1.00, little_mcp: 1.45, little_pip: 1.65,
         little_dip: 1.00}
  # fingers flat, thumb abducted and rotated to oppose the index fingertip
  thumb: {thumb_rotation: 1.10, thumb_abduction: 1.00, thumb_mcp: 0.30, thumb_ip: 0.20}
