"""afford.io."""
