# Adaptive super-twisting with time-delay estimation (AST-TDE), paper Table 1, per axis
# (x, y, psi). k1 is adapted from k1_initial; k2 = 2 eps k1 (Eq. 11).
# adaptation: shtessel (default; Shtessel et al. 2010, with mu, k1_min, eta_m) or paper
# (Eq. 11 as printed: k1 grows whenever s != 0).
/**:
  ros__parameters:
    law: ast_tde
    lambda: [1.0, 1.0, 1.0]
    Mbar: [0.05, 0.09, 0.02]
    phi: [0.3, 0.3, 0.3]
    theta: [0.3, 0.3, 0.3]
    eps: [0.3, 0.3, 0.3]
    L: 0.001
    mbar_scaling: interval  # Mbar h_k / L at interval h_k (docs/decisions.md)
    adaptation: shtessel
    mu: [0.5, 0.5, 0.5]
    k1_min: [0.01, 0.01, 0.01]
    eta_m: [0.1, 0.1, 0.1]
    k1_initial: [0.0, 0.0, 0.0]
