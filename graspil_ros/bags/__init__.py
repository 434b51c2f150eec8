"""rosbag2 bags through ``rosbags`` (pure Python; rosbag2_py is not on PyPI)."""
