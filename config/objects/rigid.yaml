# Rigid disk of the paper's experiment (section III): the cheese's size and mass, bending rigid.
# "Rigid" = bending stiffness x 10^4 (omega_n 100x the cheese's, ~1000 pi rad/s), far above any plate
# frequency used; everything else as the cheese.
name: rigid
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
bending_stiffness_scale: 1.0e+4
