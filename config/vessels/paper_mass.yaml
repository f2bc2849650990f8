# The MASS of the paper, Sec. 6 (Eq. 30 and the inertia matrix M).
# Inertia [kg, kg m, kg m^2]. Damping coefficients, per d_ij a list of three numbers:
#   d11: [a, b, c] -> d11 = a + b|u| + c u^2
#   d22, d23, d32, d33: [a, b, c] -> d_ij = a + b|v| + c|r|
# evaluated at the body velocities u, v [m/s], r [rad/s].
m11: 25.8
m22: 33.8
m23: 1.0115
m32: -0.4087
m33: 2.76
d11: [0.72, 1.33, 5.87]
d22: [0.8896, 36.5, 0.805]
d23: [7.25, 0.8451, 3.45]
d32: [0.0313, 3.96, 0.13]
d33: [1.9, -0.08, 0.75]
# Froude scale: the paper's vessel is CyberShip II's 1:70 model of a supply vessel
# (docs/decisions.md, "A second vessel"); the stochastic sea is scaled to it.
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
