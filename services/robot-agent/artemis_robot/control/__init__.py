"""control (issue #6)."""
