"""incident domain."""
