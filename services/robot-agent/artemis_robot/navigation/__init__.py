"""navigation (issue #6)."""
