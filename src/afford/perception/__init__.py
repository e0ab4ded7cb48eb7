"""afford.perception."""
