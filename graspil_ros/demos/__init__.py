"""Demonstrations: the learned vector of section V, loading bags into arrays, export, learning.

* :mod:`.vector`: the learned vector's columns per mode; :mod:`.fields`: fast field readers;
* :mod:`.integrity`: counts and gaps of a bag before it is learned;
* :mod:`.loading`: demonstration bags -> time-aligned arrays;
* :mod:`.learn`: the learner node's work without ROS (bags -> saved SkillModel);
* :mod:`.export`: bags -> per-topic CSV or a LeRobot v3.0 dataset;
* :mod:`.synthetic`: analytic demonstration profiles.
"""
