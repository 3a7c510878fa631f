"""triage-api settings, read from ARTEMIS_TRIAGE_* environment variables (and .env)."""

from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

DEFAULT_MODEL_DIR = Path(__file__).resolve().parents[1] / "models"


class TriageSettings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="ARTEMIS_TRIAGE_", env_file=".env", extra="ignore")

    host: str = "127.0.0.1"
    port: int = Field(default=8001, ge=0, le=65535)
    model_dir: Path = Field(default=DEFAULT_MODEL_DIR, description="folder with model.onnx + model.json")
    access_log: bool = Field(default=True, description="one log line per request (uvicorn's access log)")
    max_body_bytes: int = Field(
        default=4 * 1024 * 1024, ge=1024, description="larger request bodies are refused with 413"
    )
