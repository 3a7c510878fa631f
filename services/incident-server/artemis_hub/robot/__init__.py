"""robot domain."""
