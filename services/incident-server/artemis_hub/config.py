"""Hub settings, read from ARTEMIS_* environment variables (and a .env file)."""

from datetime import timedelta
from pathlib import Path

from pydantic import AliasChoices, Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from artemis_hub.auth.models import Principal
from artemis_hub.auth.service import parse_tokens
from artemis_hub.ingest.service import MergePolicy
from artemis_shared.zenoh_session import ZenohSettings, given_fields

_ID = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"


class HubZenohSettings(ZenohSettings):
    """The hub's Zenoh defaults as field defaults, so that setting one field from the environment
    (``ARTEMIS_ZENOH__MODE``) keeps the others: robots connect to the hub's listen endpoint."""

    listen: list[str] = Field(default_factory=lambda: ["tcp/127.0.0.1:7447"])


class HubSettings(BaseSettings):
    model_config = SettingsConfigDict(
        env_prefix="ARTEMIS_", env_file=".env", env_nested_delimiter="__", extra="ignore"
    )

    host: str = "127.0.0.1"
    port: int = 8000
    incident_id: str = Field(default="demo", pattern=_ID)
    incident_name: str = Field(default="Demo incident", min_length=1, max_length=200)
    hub_id: str = Field(default="hub-1", pattern=_ID)
    database_url: str = Field(
        default="sqlite:///var/hub.db",
        validation_alias=AliasChoices("DATABASE_URL", "ARTEMIS_DATABASE_URL"),
        description="sqlite:///path or postgresql+psycopg://user@host/db",
    )
    tokens: SecretStr = Field(description="role:name:token entries, comma separated; required, no default")
    triage_url: str = "http://127.0.0.1:8001"
    triage_timeout_s: float = 2.0
    triage_retry_s: float = Field(
        default=5.0, gt=0, description="how often victims without an acuity are retried"
    )
    ingest_batch_max: int = Field(default=1000, ge=1, description="messages per database commit at most")
    ingest_batch_wait_s: float = Field(default=0.05, ge=0, description="how long a batch may gather")
    merge_radius_m: float = Field(
        default=2.0, ge=0, description="two robots' reports this close are one person"
    )
    merge_window_s: float = Field(
        default=900.0, ge=0, description="…if reported within this time of each other"
    )
    # A hint costs a responder a glance, a wrong merge hides a person: the hints reach further than
    # the automatic merge (the bench's two false reports lay 1.53 m and 2.1 m from the first ones).
    duplicate_hint_radius_m: float = Field(
        default=3.0, ge=0, description="reports this close are offered to a responder as maybe one person"
    )
    stream_poll_s: float = Field(default=0.5, gt=0, description="websocket poll for other hubs' events")
    zenoh: HubZenohSettings = Field(default_factory=HubZenohSettings)
    _zenoh_given = field_validator("zenoh", mode="before")(given_fields)

    @field_validator("tokens")
    @classmethod
    def _tokens_are_strong(cls, value: SecretStr) -> SecretStr:
        parse_tokens(value.get_secret_value())
        return value

    def principals(self) -> dict[str, Principal]:
        return parse_tokens(self.tokens.get_secret_value())

    def merge_policy(self) -> MergePolicy:
        return MergePolicy(radius_m=self.merge_radius_m, window=timedelta(seconds=self.merge_window_s))

    def sqlite_path(self) -> Path | None:
        prefix = "sqlite:///"
        return Path(self.database_url.removeprefix(prefix)) if self.database_url.startswith(prefix) else None
