"""One module per ROS node executable (``ros2 run graspil_ros <module>``).

setup.py turns every public module here into a console script and a
``lib/graspil_ros/<module>`` executable; each module has a ``main(args=None)`` and a
``config/<module>.yaml`` whose keys the node declares.
"""
