"""Recordings (no rclpy): ``reindex`` (rebuild a rosbag2 directory whose recorder died)."""
