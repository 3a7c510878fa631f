"""ARTEMIS simulation: seeded MCI scenes (and, with issue #6, the MuJoCo world)."""
