"""route domain."""
