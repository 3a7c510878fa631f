"""triage-api settings, read from ARTEMIS_TRIAGE_* environment variables (and .env)."""

from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

DEFAULT_MODEL_DIR = Path(__file__).resolve().parents[1] / "models"


class TriageSettings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="ARTEMIS_TRIAGE_", env_file=".env", extra="ignore")

    host: str = "127.0.0.1"
    port: int = 8001
    model_dir: Path = Field(default=DEFAULT_MODEL_DIR, description="folder with model.onnx + model.json")
