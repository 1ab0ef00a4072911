"""Layer 0: argument checks and the isolator's parameters (no physics beyond their ranges)."""
