"""web-ui settings, read from ARTEMIS_WEB_* environment variables (and .env)."""

from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

STATIC_DIR = Path(__file__).resolve().parent / "static"


class WebSettings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="ARTEMIS_WEB_", env_file=".env", extra="ignore")

    host: str = "127.0.0.1"
    port: int = 8080
    hub_url: str = Field(default="http://127.0.0.1:8000", description="incident server the API calls go to")
    static_dir: Path = STATIC_DIR
