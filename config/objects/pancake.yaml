# Small pancake of the paper's experiment (section III): 10 g, r = 42 mm, d = 1.0 mm.
# Its viscoelastic parameters are NOT in the paper. Our stated choice: the cheese's material,
# scaled as thin-plate theory scales a sheet's stiffness with thickness d:
#   bending ~ d^3 -> k_b = 2.72e-3 * (1.0/2.5)^3 = 1.741e-4 N mm/deg, c_b likewise = 2.707e-7
#   compression ~ d -> k_c = 0.79 * 0.4 = 0.316 N/mm, c_c = 4.9e-4 * 0.4 = 1.96e-4 N/(mm/s)
# Contact and friction as for the cheese.
name: pancake
radius_mm: 42.0
thickness_mm: 1.0
mass_g: 10.0
tile_mm: 10.0
k_b_nmm_per_deg: 1.741e-4
c_b_nmm_s_per_deg: 2.707e-7
k_c_n_per_mm: 0.316
c_c_n_s_per_mm: 1.96e-4
k_contact_n_per_mm_pow: 11.86
contact_exponent: 2.2
c_contact_n_s_per_mm: 7.65e-3
mu_s: 0.75
mu_k: 0.4
