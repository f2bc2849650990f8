# CyberShip II, the 1:70 model of a supply vessel (L = 1.255 m, B = 0.29 m, m = 23.8 kg,
# x_g = 0.046 m, I_z = 1.76 kg m^2), from Skjetne, Smogeli and Fossen, "Modeling,
# identification, and adaptive maneuvering of CyberShip II: a complete design with
# experiments", IFAC CAMS 2004: added mass X_udot = -2.0, Y_vdot = -10.0, Y_rdot = 0,
# N_vdot = 0, N_rdot = -1.0 kg (m^2), and the identified damping derivatives below.
# Same format as paper_mass.yaml:
#   m11 = m - X_udot, m22 = m - Y_vdot, m23 = m x_g - Y_rdot, m32 = m x_g - N_vdot,
#   m33 = I_z - N_rdot;
#   d11 = -X_u - X_|u|u |u| - X_uuu u^2, d22 = -Y_v - Y_|v|v |v| - Y_|r|v |r|,
#   d23 = -Y_r - Y_|v|r |v| - Y_|r|r |r|, d32 = -N_v - N_|v|v |v| - N_|r|v |r|,
#   d33 = -N_r - N_|v|r |v| - N_|r|r |r|.
# Where the paper's printed values differ from these (m23, m32, the sign of d32):
# docs/decisions.md, "A second vessel".
m11: 25.8
m22: 33.8
m23: 1.0948
m32: 1.0948
m33: 2.76
d11: [0.72253, 1.32742, 5.86643]
d22: [0.88965, 36.47287, 0.805]
d23: [7.25, 0.845, 3.45]
d32: [-0.0313, -3.95645, -0.13]
d33: [1.9, -0.08, 0.75]
# Froude scale: the 1:70 model of a supply vessel.
scale: 70.0
# The hull, for the environmental loads (mass_sim/environment/loads/hull_description.py),
# at this file's (model) scale. Main dimensions: CyberShip II (Skjetne, Smogeli and Fossen 2004).
hull:
  length_m: 1.255
  beam_m: 0.29
# Windage: no measured areas exist for this model; those of an illustrative 88 m offshore
# supply vessel (A_F 300 m^2, A_L 1200 m^2, s_L 8 m forward of midships) at 1:70
# (areas / 70^2, lengths / 70), with Blendermann's (1994) coefficients for the type.
windage:
  vessel_type: offshore_supply_vessel
  frontal_area_m2: 0.06122
  lateral_area_m2: 0.2449
  length_overall_m: 1.255
  lateral_centroid_m: 0.1143
# First-order force RAOs and mean drift coefficients computed with capytaine for a hull of
# these dimensions (tools/compute_raos.py; docs/environment.md).
wave_tables:
  force_rao: paper_mass_force_rao.csv
  drift: paper_mass_wave_drift.csv
