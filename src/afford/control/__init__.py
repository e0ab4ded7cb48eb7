"""afford.control."""
