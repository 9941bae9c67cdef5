# Circular slice of cheese, paper section V-B and VI (the defaults of ObjectConfig).
name: cheese
radius_mm: 40.0
thickness_mm: 2.5
mass_g: 13.6
tile_mm: 10.0
k_b_nmm_per_deg: 2.72e-3
c_b_nmm_s_per_deg: 4.23e-6
k_c_n_per_mm: 0.79
c_c_n_s_per_mm: 4.9e-4
k_contact_n_per_mm_pow: 11.86
contact_exponent: 2.2
c_contact_n_s_per_mm: 7.65e-3
mu_s: 0.75
mu_k: 0.4
