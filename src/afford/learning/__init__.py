"""afford.learning."""
