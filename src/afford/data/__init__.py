"""afford.data."""
