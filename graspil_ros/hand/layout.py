"""Joint and actuator names of the hand, in the order every topic and array uses.

The hand has 20 joints (4 per finger) and 9 actuated degrees of freedom; every other joint
is coupled to one of them (the coupling ratios live in ``config/hand_kinematics.yaml``).
Effort commands on ``/hand_sim/commands`` are 9 values in :data:`ACTUATORS` order;
``/hand_sim/joint_states`` carries all 20 :data:`JOINTS`. An actuator's position is the
position of its *master* joint (:data:`MASTER_JOINT`).
"""

FINGERS = ('thumb', 'index', 'middle', 'ring', 'little')

#: All 20 joints, finger by finger, proximal to distal.
JOINTS = (
    'thumb_rotation', 'thumb_abduction', 'thumb_mcp', 'thumb_ip',
    'index_abduction', 'index_mcp', 'index_pip', 'index_dip',
    'middle_abduction', 'middle_mcp', 'middle_pip', 'middle_dip',
    'ring_abduction', 'ring_mcp', 'ring_pip', 'ring_dip',
    'little_abduction', 'little_mcp', 'little_pip', 'little_dip',
)

#: The 9 actuated degrees of freedom, in command-vector order.
ACTUATORS = (
    'thumb_rotation', 'thumb_abduction', 'thumb_flexion',
    'index_mcp', 'index_pip',
    'middle_mcp', 'middle_pip',
    'ring_flexion', 'little_flexion',
)

#: The joint whose position an actuator reports.
MASTER_JOINT = {
    'thumb_rotation': 'thumb_rotation',
    'thumb_abduction': 'thumb_abduction',
    'thumb_flexion': 'thumb_mcp',
    'index_mcp': 'index_mcp',
    'index_pip': 'index_pip',
    'middle_mcp': 'middle_mcp',
    'middle_pip': 'middle_pip',
    'ring_flexion': 'ring_mcp',
    'little_flexion': 'little_mcp',
}

#: The two fingers of the paper's precision grasp and the actuators that move them.
GRASP_FINGERS = ('thumb', 'index')
GRASP_ACTUATORS = ('thumb_rotation', 'thumb_abduction', 'thumb_flexion', 'index_mcp',
                   'index_pip')
