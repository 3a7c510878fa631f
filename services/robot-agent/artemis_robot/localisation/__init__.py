"""localisation (issue #6)."""
