"""afford.sim."""
