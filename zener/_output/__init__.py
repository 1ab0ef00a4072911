"""Layer 0: files written atomically, CSV tables, pandas and xarray views (no physics)."""
