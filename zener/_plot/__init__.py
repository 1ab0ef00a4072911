"""Layer 4: the figures (drawing only; every number comes from the layers below)."""
