# The SIMULATED arm of peel_ros (peel_ros.core.arm.kinematics.ArmConfig). A real arm's own values go in its
# own YAML (same keys), passed to the nodes with the parameter arm_config:=/path/to/real_arm.yaml.
#
# Geometry: base at the origin, z up. joint1, joint2: revolute about z (a horizontal planar 2-link arm
# on a base column of base_height_m). joint3: revolute about z at the wrist point; passive on the real
# robot (a linear guide keeps the bar parallel to world +x, so q3 = -(q1+q2)), still reported.
# joint4: revolute about the bar's long axis (world +x) = Theta. The bar runs bar_length_m from the
# wrist point along +x; the plate (plate_size_m square, plate_thickness_m thick) is fixed at its tip,
# centre on the bar axis, top surface containing the axis. Elbow-up = elbow on the +y side (q1 > 0, q2 < 0).
# X = x_wrist - wrist_x0_m, so the plate's top-surface centre is nominally at (0.95, 0, 0.30) m.
base_height_m: 0.30
link1_m: 0.30
link2_m: 0.30
bar_length_m: 0.50
plate_size_m: 0.10
plate_thickness_m: 0.005
wrist_x0_m: 0.45
# a commanded trajectory is refused if it comes closer than this fraction of any limit
limit_margin: 0.02
# keep |sin q2| above this (away from the stretched/folded singularities of the 2-link arm)
min_abs_sin_q2: 0.1
# Limits (rad, rad/s, rad/s^2, N m). Chosen so that the paper's motions fit: A_p up to 24 deg at
# omega_p = 24 pi rad/s (Theta velocity 31.6 rad/s, acceleration 2.4e3 rad/s^2), and omega_p up to
# 5 omega_n = 50 pi rad/s at A_p <= 12 deg (32.9 rad/s, 5.2e3 rad/s^2); B_p up to 3 mm at 50 pi rad/s
# (joint2 2.4 rad/s, 4e2 rad/s^2).
joints:
  - {name: joint1, lower_rad: -3.1, upper_rad: 3.1, velocity_rad_s: 3.0, acceleration_rad_s2: 600.0, effort_nm: 50.0}
  - {name: joint2, lower_rad: -2.9, upper_rad: 2.9, velocity_rad_s: 3.0, acceleration_rad_s2: 600.0, effort_nm: 30.0}
  - {name: joint3, lower_rad: -3.1, upper_rad: 3.1, velocity_rad_s: 3.0, acceleration_rad_s2: 600.0, effort_nm: 10.0}
  - {name: joint4, lower_rad: -1.5, upper_rad: 1.5, velocity_rad_s: 35.0, acceleration_rad_s2: 6000.0, effort_nm: 5.0}
