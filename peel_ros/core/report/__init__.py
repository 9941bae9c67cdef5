"""What people read (no rclpy, no plotting): ``numbers``, the one formatter of numbers in reports, tables,
figure titles and the CLI's text."""
