"""The hub's Zenoh settings from the environment keep its other defaults."""

import pytest
from helpers.hub import TOKENS

from artemis_hub.config import HubSettings


def test_setting_the_mode_alone_keeps_the_listen_endpoint(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ARTEMIS_ZENOH__MODE", "router")
    zenoh = HubSettings(tokens=TOKENS).zenoh
    assert zenoh.mode == "router"
    assert zenoh.listen == ["tcp/127.0.0.1:7447"]
