"""Controllers of the reproduction (paper section V-C), numpy only.

``pd`` is equation (4), ``tension`` equation (5), ``actuation`` the summation of the
20 joint torques into the 9 motor torques and equation (6), ``trajectory`` samples a
generalised GMR trajectory for the controllers.
"""
