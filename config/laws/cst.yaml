# Conventional super-twisting (CST), paper Table 1. Vectors are per axis (x, y, psi).
# L [s]: the sample interval assumed before the first sample (see docs/decisions.md).
/**:
  ros__parameters:
    law: cst
    lambda: [2.0, 2.0, 2.0]
    k1: [1.0, 1.0, 1.0]
    k2: [1.0, 0.5, 1.0]
    L: 0.001
