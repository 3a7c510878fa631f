"""ARTEMIS incident server: the hub that the fleet reports to and responders read from."""
