"""Figures and reports of ``graspil demo`` (matplotlib, Agg backend; no ROS)."""
