# Parameter estimation (peel_ros.core.estimation.viscoelastic) and its simulated test rigs (peel_ros.sim.rigs). See docs/estimation.md.
estimation:
  confidence: 0.95
  min_samples: 50
  bending_sg_window_s: 0.011      # Savitzky-Golay window (cubic) for derivatives; ~1/4 of the 42 ms bending period
  compression_sg_window_s: 0.011
  sg_polyorder: 3
  bending_method: output_error    # refine the paper's eq. (5) by integrating the EOM; or least_squares
  phi1_input: auto               # fixed | measured | auto (fixed if phi1 only shows noise)
  max_rel_ci: 0.5
  max_dt_jitter: 0.05
  min_motion_deg: 0.5
  min_motion_mm: 0.005
  gravity_m_s2: 9.81
bending_rig:                      # paper's cheese link, released straight (phi2 = 0) from a horizontal clamp
  mass_g: 0.285
  link_mm: 10.0
  k_b_nmm_per_deg: 2.72e-3
  c_b_nmm_s_per_deg: 4.23e-6
  clamp_deg: 0.0
  compliant_clamp: false
  initial_phi2_deg: 0.0
  duration_s: 0.4
  sample_hz: 1000.0
  dt_s: 1.0e-5
  gravity_m_s2: 9.81
compression_rig:                  # load-controlled: F = 3 N (1 - cos 2 pi 20 t)/2 on a 10 g plate
  link_mm: 10.0
  thickness_mm: 2.5
  k_s_n_per_mm: 12.0
  c_s_n_s_per_mm: 7.9e-3
  plate_mass_g: 10.0
  load_n: 3.0
  load_hz: 20.0
  duration_s: 0.5
  sample_hz: 1000.0
  dt_s: 1.0e-5
  gravity_m_s2: 9.81
noise:                            # one-sigma white Gaussian sensor noise
  angle_deg: 0.2
  displacement_um: 5.0
  force_mn: 1.0
  seed: 0
