"""Simulation helpers (PyBullet worlds and scenes); no rclpy."""
