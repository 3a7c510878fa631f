"""Reporting to the hub: the on-disk outbox and the Zenoh link."""
