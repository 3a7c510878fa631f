"""ARTEMIS robot agent: one process per robot."""
