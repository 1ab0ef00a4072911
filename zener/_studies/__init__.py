"""Layer 3: studies built on the solvers: Fig. 18's comparison, design maps, Dask grids."""
