"""Registers the topic-level fixtures of test/ros_harness.py (rclpy is imported only by tests that use them)."""
pytest_plugins = ("ros_harness",)
