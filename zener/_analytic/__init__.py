"""Layer 1: the paper's closed forms (eqs. 5-48): linear isolator, single-harmonic balance,
its stability and the optimum, and the cubic they solve. NumPy only, no C core."""
