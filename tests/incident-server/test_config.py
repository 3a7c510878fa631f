"""The hub's settings: Zenoh defaults kept when one field is set, and the tokens it refuses."""

import pytest
from helpers.hub import TOKENS

from artemis_hub.config import HubSettings


def test_setting_the_mode_alone_keeps_the_listen_endpoint(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ARTEMIS_ZENOH__MODE", "router")
    zenoh = HubSettings(tokens=TOKENS).zenoh
    assert zenoh.mode == "router"
    assert zenoh.listen == ["tcp/127.0.0.1:7447"]


@pytest.mark.parametrize(
    ("tokens", "named"),
    [
        ("", "no tokens configured"),
        ("responder:medic-1:short", "too weak"),
        ("responder:medic-1:changeme", "too weak"),
        ("responder:medic-1:changemechangeme", "too weak"),  # placeholders padded to 16 characters
        ("responder:medic-1:Password12345678", "too weak"),
        ("responder:medic-1:secret-secret-secret", "too weak"),
        ("responder:medic-1:aaaaaaaaaaaaaaaaaaaa", "too weak"),
        ("medic:medic-1:responder-token-0123456789", "unknown role 'medic'"),
        ("responder:medic-1", "role:name:token"),
        ("responder::responder-token-0123456789", "1 to 100 characters"),
        ("responder:hub:responder-token-0123456789", "the hub's own"),
        (f"responder:{'m' * 101}:responder-token-0123456789", "1 to 100 characters"),
        ("responder:a:responder-token-0123456789,ems-read:b:responder-token-0123456789", "used twice"),
    ],
)
def test_the_hub_refuses_to_start_on_missing_weak_or_malformed_tokens(tokens: str, named: str) -> None:
    with pytest.raises(ValueError, match=named):
        HubSettings(tokens=tokens)


@pytest.mark.parametrize("token", ["x7Rk2pQ9vLm4sT8w", "0123456789abcdef", "c0ffee12c0ffee34"])
def test_a_random_looking_token_is_taken(token: str) -> None:
    assert [p.name for p in HubSettings(tokens=f"responder:medic-1:{token}").principals().values()] == [
        "medic-1"
    ]
