# Numerics of the sheet integrator (peel_ros.core.physics.params.SimConfig).
dt_s: 2.0e-5
output_dt_s: 1.0e-3
duration_s: 3.0
settle_s: 1.0
gravity_m_s2: 9.81
plate_size_mm: 100.0
stick_velocity_m_s: 1.0e-4
# eq. (1) contact: node (paper, conservative) | corners | lowest_point (not conservative; docs/physics.md)
contact_point: node
# integrator of the sheet: kernel (compiled, fast) | bullet (each tile a PyBullet body, ~50-60x slower)
sheet_backend: kernel
failure_slip_mm: 10.0
stop_on_failure: true
perturb_position_mm: 0.5
perturb_yaw_deg: 2.0
seed: 0
