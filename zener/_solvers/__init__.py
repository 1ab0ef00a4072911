"""Layer 2: the solvers on the C core: the binding, sweep and simulate, shooting,
multi-harmonic balance, ensembles of starts, and the result types they share."""
