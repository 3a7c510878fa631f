"""search (issue #6)."""
