# Super-twisting with time-delay estimation (ST-TDE), paper Table 1. Per axis (x, y, psi).
/**:
  ros__parameters:
    law: st_tde
    lambda: [0.3, 0.1, 0.3]
    k1: [1.0, 1.0, 1.0]
    k2: [1.0, 0.5, 1.0]
    Mbar: [0.07, 0.1, 0.06]
    L: 0.001
    mbar_scaling: interval  # Mbar h_k / L at interval h_k (docs/decisions.md)
