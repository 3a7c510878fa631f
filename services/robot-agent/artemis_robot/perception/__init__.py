"""perception (issue #6)."""
