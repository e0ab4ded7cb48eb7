"""afford.experiments."""
