"""Vital signs beside the victim: the sensor interface, the simulator's sensor and its noise model."""
