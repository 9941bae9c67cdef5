"""The arm (no rclpy): ``kinematics`` (plate X, Theta <-> joints q1..q4), ``trajectory`` (plate motions as joint
samples in JointTrajectoryController chunks, ramps and limits), ``jtc`` (a JointTrajectoryController's
validation and following, as the simulated arm's controller)."""
