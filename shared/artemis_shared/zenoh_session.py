"""Open a Zenoh session from plain settings (peer mode by default, as on one machine)."""

import json
from typing import Literal

import zenoh
from pydantic import BaseModel, Field


class ZenohSettings(BaseModel):
    mode: Literal["peer", "client", "router"] = "peer"
    listen: list[str] = Field(default_factory=list, description="e.g. tcp/127.0.0.1:7447")
    connect: list[str] = Field(default_factory=list, description="e.g. tcp/127.0.0.1:7447")
    multicast_scouting: bool = Field(
        default=False,
        description="UDP multicast discovery; off so processes only meet the endpoints named",
    )


def given_fields(value: object) -> object:
    """A service's ``zenoh`` field is typed with its own subclass, whose field defaults are the
    service's (so the environment can set one field and keep the rest). A plain ``ZenohSettings``
    given in code is taken field by field, every value as it holds it: use as a before-validator."""
    return value.model_dump() if isinstance(value, ZenohSettings) else value


def zenoh_config(settings: ZenohSettings) -> zenoh.Config:
    config = zenoh.Config()
    config.insert_json5("mode", json.dumps(settings.mode))
    config.insert_json5("listen/endpoints", json.dumps(settings.listen))
    config.insert_json5("connect/endpoints", json.dumps(settings.connect))
    config.insert_json5("scouting/multicast/enabled", json.dumps(settings.multicast_scouting))
    return config


def open_session(settings: ZenohSettings) -> zenoh.Session:
    return zenoh.open(zenoh_config(settings))


def close_session(session: zenoh.Session) -> None:
    session.close()  # type: ignore[no-untyped-call]  # zenoh's stubs leave close() untyped
