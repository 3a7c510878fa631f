"""ARTEMIS web-ui: serves the responders' tablet app and relays its API calls to the hub."""
