"""ROS-free core: configuration, sheet physics, kinematics, trajectories, vision, analyses."""
