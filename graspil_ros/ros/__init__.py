"""Shared rclpy helpers of the node layer: parameters, QoS profiles, process launching."""
