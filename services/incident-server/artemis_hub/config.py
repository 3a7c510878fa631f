"""Hub settings, read from ARTEMIS_* environment variables (and a .env file)."""

from pathlib import Path

from pydantic import AliasChoices, Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from artemis_shared.zenoh_session import ZenohSettings


class HubSettings(BaseSettings):
    model_config = SettingsConfigDict(
        env_prefix="ARTEMIS_", env_file=".env", env_nested_delimiter="__", extra="ignore"
    )

    host: str = "127.0.0.1"
    port: int = 8000
    incident_id: str = Field(default="demo", pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    hub_id: str = Field(default="hub-1", pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    database_url: str = Field(
        default="sqlite:///var/hub.db",
        validation_alias=AliasChoices("DATABASE_URL", "ARTEMIS_DATABASE_URL"),
        description="sqlite:///path or postgresql+psycopg://user@host/db",
    )
    triage_url: str = "http://127.0.0.1:8001"
    triage_timeout_s: float = 2.0
    triage_retry_s: float = Field(default=5.0, description="how often unassessed victims are retried")
    ingest_batch_max: int = Field(default=500, ge=1, description="messages per database commit at most")
    ingest_batch_wait_s: float = Field(default=0.05, ge=0, description="how long a batch may gather")
    zenoh: ZenohSettings = Field(default_factory=lambda: ZenohSettings(listen=["tcp/127.0.0.1:7447"]))

    def sqlite_path(self) -> Path | None:
        prefix = "sqlite:///"
        return Path(self.database_url.removeprefix(prefix)) if self.database_url.startswith(prefix) else None
