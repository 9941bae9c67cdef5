"""peel_ros: ROS 2 node suite and ROS-free core for the pizza-peel manipulator.

The science follows Ramirez-Alpizar et al., "Nonprehensile Dynamic Manipulation of a
Sheet-like Viscoelastic Object" (the seed paper). Everything under ``peel_ros.core`` and
``peel_ros.sim`` is plain Python (numpy, numba, pybullet) with no rclpy import; the
``peel_ros.nodes`` modules are thin ROS 2 shells around it.
"""
__version__ = "0.1.0"
