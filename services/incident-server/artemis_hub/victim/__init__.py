"""victim domain."""
