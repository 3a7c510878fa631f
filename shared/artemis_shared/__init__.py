"""ARTEMIS shared contracts: the messages, triage schema and Zenoh keys every service uses."""

from typing import Final

SCHEMA_VERSION: Final = 1
